// SPDX-License-Identifier: Apache-2.0
// The least-squares refinement's solver (refine.cc, no robust loss).
#pragma once

#include <limits>

#include "p4pcal/base/pose.h"
#include "p4pcal/estimators/refine.h"
#include "base/projection.h"

namespace p4pcal::internal {

// Levenberg-Marquardt as ceres::TinySolver (Ceres 2.1, tiny_solver.h) runs it: Jacobi scaling
// of the columns fixed at the start, damping u * clamp(diag J^T J), u from the gain ratio, and
// its stopping rules; here on normal equations accumulated point by point in fixed size
// (AllPointsResiduals::Accumulate, the Jacobian analytic), so nothing of size n is stored or
// allocated. A step that puts a point behind the camera is rejected.
enum class LmStatus { kGradientTooSmall, kStepTooSmall, kCostTooSmall, kCostChangeTooSmall, kMaxIterations, kNotEvaluated };
const char* LmStatusName(LmStatus status);

struct LmSummary {
  double initial_cost = std::numeric_limits<double>::infinity();
  double final_cost = std::numeric_limits<double>::infinity();
  double final_pixel_squared_error = std::numeric_limits<double>::infinity();  // px^2
  int iterations = 0;
  LmStatus status = LmStatus::kMaxIterations;
};

// Minimises the whitened residuals' cost over x = (rvec, t) from its value; stops when a cost
// change falls below function_tolerance (absolute), or by the options' other tolerances.
LmSummary LevenbergMarquardt(const AllPointsResiduals& residuals, const RefineOptions& options,
                             double function_tolerance, Vector6d* x);

}  // namespace p4pcal::internal
