// SPDX-License-Identifier: Apache-2.0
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
      StatusOr<VisibleTarget> visible = DesignVisibleTarget(design, i);
      StatusOr<Budget> budget =
          visible.ok() ? ComputeBudget(estimator, design.camera, visible->target, nominal, design.errors)
                       : StatusOr<Budget>(visible.status());
      if (budget.ok()) {
        budget->point_ids = visible->point_ids;
        budget->target_points = design.target.size();
      } else {
        return Status::Error("attitude " + std::to_string(i + 1) + " of " + std::to_string(design.attitudes.size()) +
                             " (" + EstimatorName(estimator) + "): " + budget.status().message());
      }
      budgets.push_back(std::move(*budget));
    }
  }
  return budgets;
}

}  // namespace

StatusOr<VisibleTarget> DesignVisibleTarget(const SystemDesign& design, size_t index) {
  return VisibleTargetAt(design.visibility, design.camera, design.target,
                         Pose::FromAttitude(design.attitudes.at(index), design.translation_mm));
}

StatusOr<std::vector<Budget>> ComputeDesignBudgets(const SystemDesign& design) {
  return NoThrow("budget", [&]() -> StatusOr<std::vector<Budget>> {
    return ComputeDesignBudgetsOrThrow(design);
  });
}

Status ApplyCalibratedCamera(const Intrinsics& calibrated, const IntrinsicsCovariance& covariance, SystemDesign* design) {
  const Intrinsics& d = design->camera;
  if (calibrated.width_px > 0 && calibrated.height_px > 0 &&
      (calibrated.width_px != d.width_px || calibrated.height_px != d.height_px)) {
    return Status::Error("a " + std::to_string(calibrated.width_px) + " x " + std::to_string(calibrated.height_px) +
                         " px camera, the design's is " + std::to_string(d.width_px) + " x " + std::to_string(d.height_px) +
                         " px: its standard deviations (px) are not the design camera's (calibrate that camera, or "
                         "give the design its size)");
  }
  SetIntrinsicErrorsFromCovariance(calibrated, covariance, &design->errors);
  return Status::Ok();
}

}  // namespace p4pcal
