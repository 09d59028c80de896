// SPDX-License-Identifier: Apache-2.0
// A metrology program linking the installed p4pcal: the seed's zero-attitude budget, and the
// version it was built against.
#include <cstdio>
#include <cstring>

#include "p4pcal/analysis/budget.h"
#include "p4pcal/analysis/design.h"
#include "p4pcal/base/pose.h"
#include "p4pcal/base/version.h"
#include "p4pcal/formats/design_file.h"

int main() {
  const p4pcal::SystemDesign design = p4pcal::SeedDesign();
  const p4pcal::Pose nominal =
      p4pcal::Pose::FromAttitude(design.attitudes.front(), design.translation_mm);
  const p4pcal::StatusOr<p4pcal::Budget> budget = p4pcal::ComputeBudget(
      p4pcal::Estimator::kPaper, design.camera, design.target, nominal, design.errors);
  if (!budget.ok()) {
    std::fprintf(stderr, "%s\n", budget.status().message().c_str());
    return 1;
  }
  const double sigma_deg =
      p4pcal::DegFromRad(budget->term(p4pcal::BudgetSource::kImageNoise).first_order(0));
  std::printf("p4pcal %s: azimuth image-noise sigma %.5f deg\n", p4pcal::Version(), sigma_deg);
  return sigma_deg > 0 && std::strlen(p4pcal::Version()) > 0 ? 0 : 1;
}
