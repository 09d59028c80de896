// SPDX-License-Identifier: Apache-2.0
// The least-squares refinement's solver (refine.cc, no robust loss).
#pragma once

#include <limits>

#include "p4pcal/base/pose.h"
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

// When to stop (Ceres's names and rules): after max_iterations, when max |gradient| falls below
// gradient_tolerance, a step below parameter_tolerance (|x| + parameter_tolerance), or a cost
// change below function_tolerance (absolute, in the cost's units). No defaults here: the caller's
// options hold them (refine.cc passes RefineOptions').
struct LmTolerances {
  int max_iterations = 0;
  double gradient_tolerance = 0.0, parameter_tolerance = 0.0, function_tolerance = 0.0;
};

// Minimises the whitened residuals' cost over x = (rvec, t) from its value.
LmSummary LevenbergMarquardt(const AllPointsResiduals& residuals, const LmTolerances& tolerances, Vector6d* x);

}  // namespace p4pcal::internal
