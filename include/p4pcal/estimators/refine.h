// SPDX-License-Identifier: Apache-2.0
// Ceres refinement of camera_from_target over n >= 4 coplanar points.
//
// Minimises  sum_i rho(|(pixel(R, t; X_i) - x_i) / sigma_i|^2)  over the rotation, as an
// OpenCV Rodrigues vector (angle-axis, 3 parameters; smooth everywhere below 180 deg), and the
// translation t (mm): residuals are reprojection errors in pixels through the full camera
// model, distortion included, each divided by its point's sigma (1 px when none is given).
// Initialised by the caller (EstimatePose(kRefined) uses `closed_form`). Plain least squares:
// the Levenberg-Marquardt iteration of ceres::TinySolver (its damping and stopping rules) on
// 6 x 6 normal equations accumulated point by point, with the Jacobian analytic (tested against
// Ceres Jets and finite differences); a robust loss: a ceres::Problem with one residual block
// and loss per point.
//
// A planar target admits a second, mirror pose (the two-fold ambiguity of planar pose; see
// IPPE, Collins & Bartoli 2014): the target's normal reflected about the line of sight. It is
// refined as well, when its start is a contender (RefineOptions::mirror_contender_chi2); the
// better of the two is returned as the pose and the other as the mirror. When the mirror start
// falls back into the same minimum there is no second solution (has_mirror = false). The pose is flagged ambiguous when a distinct mirror's chi-square
// difference is below 9 (3 sigma).
#pragma once

#include <string>
#include <vector>

#include <Eigen/Core>

#include "p4pcal/base/error.h"
#include "p4pcal/base/pose.h"

namespace p4pcal {

struct Intrinsics;
struct PlanarTarget;

enum class RobustLoss { kNone, kHuber, kCauchy };
const char* RobustLossName(RobustLoss loss);
StatusOr<RobustLoss> ParseRobustLoss(const std::string& name);  // none, huber, cauchy

// The image noise p4pcal accepts, px: below 1e-6 px no detector measures, above 1e3 px no image
// holds a target (and a covariance scaled by sigma^2 underflows to 0 or overflows to infinity).
inline constexpr double kMinPixelSigmaPx = 1e-6;
inline constexpr double kMaxPixelSigmaPx = 1e3;
// Ok for a sigma in [kMinPixelSigmaPx, kMaxPixelSigmaPx], or 0 (estimate) when `zero_estimates`;
// else an error naming `what` ("pixel sigma", "sigma of point 3") and the range.
Status CheckPixelSigma(double sigma_px, const std::string& what, bool zero_estimates = true);

struct RefineOptions {
  int max_iterations = 100;
  // Far below any noise (a relative step of 1e-12 is 2e-9 mm at 2 m), far above rounding.
  double function_tolerance = 1e-12;
  double gradient_tolerance = 1e-14;
  double parameter_tolerance = 1e-12;
  RobustLoss loss = RobustLoss::kNone;
  double loss_scale_px = 1.0;  // Huber / Cauchy scale, px
  // Image noise, px: fixed when > 0; when 0 it is estimated a posteriori from the residuals
  // (sigma_hat^2 = SSR / (2n - 6)). Used for the ambiguity test and the covariance.
  double pixel_sigma_px = 0.0;
  bool refine_mirror = true;
  double ambiguity_chi2 = 9.0;  // chi-square difference below which the pose is ambiguous
  // The mirror is refined only when its start (MirrorPose of the pose) is within this
  // chi-square of the pose: 100 x ambiguity_chi2. Refinement lowers a mirror start's chi-square
  // difference, but in 19 000 simulated views (4-54 points, 0.5-20 m, +-60 deg) never from more
  // than 46 to below 9, nor by more than 28x when it ended in [1, 100).
  double mirror_contender_chi2 = 900.0;

  Status Validate() const;  // names the offending field
};

// How a refinement ended: kConvergence at a tolerance, kNoConvergence at the iteration limit,
// kFailure when it could not be evaluated (a point behind the camera at the start) or Ceres
// failed.
enum class RefineTermination { kConvergence, kNoConvergence, kFailure };

struct RefineSummary {
  double initial_cost = 0.0;  // Ceres cost 1/2 sum r^2 (r in sigma units)
  double final_cost = 0.0;
  int iterations = 0;
  RefineTermination termination = RefineTermination::kFailure;
  bool converged = false;  // termination == kConvergence
  double rms_px = 0.0;  // RMS reprojection error, px
  std::string message;
};

struct RefinedPose {
  Pose camera_from_target;
  RefineSummary summary;
  bool has_mirror = false;  // a second, distinct local minimum was found (and refined)
  // The mirror start's chi-square above the pose (units as chi2_difference): when it is at or
  // above mirror_contender_chi2 the mirror is not refined and has_mirror is false.
  double mirror_start_chi2 = 0.0;
  Pose mirror;                 // the other planar solution, refined
  double mirror_cost = 0.0;    // its final Ceres cost
  double mirror_rms_px = 0.0;
  double chi2_difference = 0.0;  // (SSR_mirror - SSR) / sigma^2
  bool ambiguous = false;
  bool started_on_mirror = false;  // the start converged to the worse solution
  double sigma_px = 0.0;           // sigma used for chi2 (given, or estimated)
};

// The mirror start: the target normal reflected about the line of sight to the target origin.
Pose MirrorPose(const Pose& camera_from_target);

// Refines `initial` against `pixels` (one per target point). `sigmas_px`, when given, weights
// each point (one sigma per point, px); otherwise every point has options.pixel_sigma_px, or 1.
StatusOr<RefinedPose> RefinePose(const Intrinsics& camera, const PlanarTarget& target,
                                 const std::vector<Eigen::Vector2d>& pixels, const Pose& initial,
                                 const RefineOptions& options = {},
                                 const std::vector<double>* sigmas_px = nullptr);

}  // namespace p4pcal
