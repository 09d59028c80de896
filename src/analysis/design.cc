#include "p4pcal/analysis/design.h"

#include <cmath>
#include <set>
#include <string>
#include <vector>

#include <yaml-cpp/yaml.h>

#include "p4pcal/base/io.h"
#include "p4pcal/base/pose.h"

namespace p4pcal {
namespace {

StatusOr<std::vector<Budget>> ComputeDesignBudgetsOrThrow(const SystemDesign& design) {
  std::vector<Budget> budgets;
  for (Estimator estimator : design.estimators) {
    for (size_t i = 0; i < design.attitudes.size(); ++i) {
      const Pose nominal = Pose::FromAttitude(design.attitudes[i], design.translation_mm);
      StatusOr<Budget> budget = ComputeBudget(estimator, design.camera, design.target, nominal, design.errors);
      if (!budget.ok()) {
        return Status::Error("attitude " + std::to_string(i + 1) + " of " + std::to_string(design.attitudes.size()) +
                             " (" + EstimatorName(estimator) + "): " + budget.status().message());
      }
      budgets.push_back(std::move(*budget));
    }
  }
  return budgets;
}

}  // namespace

StatusOr<std::vector<Budget>> ComputeDesignBudgets(const SystemDesign& design) {
  return NoThrow("budget", [&]() -> StatusOr<std::vector<Budget>> {
    return ComputeDesignBudgetsOrThrow(design);
  });
}

}  // namespace p4pcal
