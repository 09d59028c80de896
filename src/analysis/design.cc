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

}  // namespace p4pcal
