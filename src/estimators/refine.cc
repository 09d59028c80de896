// SPDX-License-Identifier: Apache-2.0
#include "p4pcal/estimators/refine.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <memory>
#include <string>

#include <ceres/ceres.h>

#include "p4pcal/base/attitude.h"
#include "p4pcal/base/camera.h"
#include "p4pcal/base/io.h"
#include "p4pcal/base/names.h"
#include "p4pcal/base/pose.h"
#include "p4pcal/base/target.h"
#include "base/projection.h"
#include "estimators/levenberg_marquardt.h"

namespace p4pcal {
namespace {

using internal::kNumPoseParameters;
using internal::PoseParameters;
using internal::ReprojectionResidual;

struct Solved {
  Pose pose;
  RefineSummary summary;
  double ssr_px2 = 0.0;  // unweighted sum of squared residuals, px^2
};

// Least squares (no robust loss): LevenbergMarquardt (levenberg_marquardt.h) on all points at once, a few
// microseconds per solve. With a robust loss: a ceres::Problem with one residual block (and loss) per point.
// `residuals`: every point's, whitened by its sigma.
// LevenbergMarquardt from x; the unweighted squared residuals at the result in *pixel_squared_error.
RefineSummary SolveLeastSquares(const internal::AllPointsResiduals& residuals, const RefineOptions& options,
                                std::array<double, kNumPoseParameters>* x, double* pixel_squared_error) {
  // The cost is ~n at the optimum in sigma units: the function tolerance is relative to it
  // (TinySolver's, whose rules these are, is absolute).
  const int n = residuals.size() / 2;
  Vector6d parameters = Eigen::Map<const Vector6d>(x->data());
  const internal::LmTolerances tolerances{options.max_iterations, options.gradient_tolerance,
                                          options.parameter_tolerance, options.function_tolerance * n};
  const internal::LmSummary summary = LevenbergMarquardt(residuals, tolerances, &parameters);
  Eigen::Map<Vector6d>(x->data()) = parameters;
  RefineSummary run;
  run.initial_cost = summary.initial_cost;
  run.final_cost = summary.final_cost;
  run.iterations = summary.iterations;
  run.converged = summary.status != internal::LmStatus::kMaxIterations && summary.status != internal::LmStatus::kNotEvaluated;
  run.termination = summary.status == internal::LmStatus::kNotEvaluated ? RefineTermination::kFailure
                    : run.converged                                   ? RefineTermination::kConvergence
                                                                      : RefineTermination::kNoConvergence;
  run.message = internal::LmStatusName(summary.status);
  *pixel_squared_error = summary.final_pixel_squared_error;
  return run;
}

// A ceres::Problem with one residual block and loss per point, from x.
RefineSummary SolveRobust(const internal::AllPointsResiduals& residuals, const RefineOptions& options,
                          std::array<double, kNumPoseParameters>* x) {
  ceres::Problem problem;
  for (const ReprojectionResidual& point : residuals.points()) {
    const double scale = options.loss_scale_px * point.inverse_sigma;  // in whitened units
    ceres::LossFunction* loss = options.loss == RobustLoss::kHuber
                                    ? static_cast<ceres::LossFunction*>(new ceres::HuberLoss(scale))
                                    : new ceres::CauchyLoss(scale);
    problem.AddResidualBlock(
        new ceres::AutoDiffCostFunction<ReprojectionResidual, 2, kNumPoseParameters>(new ReprojectionResidual(point)),
        loss, x->data());
  }
  ceres::Solver::Options solver_options;
  solver_options.linear_solver_type = ceres::DENSE_QR;
  solver_options.max_num_iterations = options.max_iterations;
  solver_options.function_tolerance = options.function_tolerance;
  solver_options.gradient_tolerance = options.gradient_tolerance;
  solver_options.parameter_tolerance = options.parameter_tolerance;
  solver_options.num_threads = 1;
  solver_options.logging_type = ceres::SILENT;
  ceres::Solver::Summary summary;
  ceres::Solve(solver_options, &problem, &summary);
  RefineSummary run;
  run.initial_cost = summary.initial_cost;
  run.final_cost = summary.final_cost;
  run.iterations = static_cast<int>(summary.iterations.size());
  run.converged = summary.termination_type == ceres::CONVERGENCE;
  run.termination = run.converged ? RefineTermination::kConvergence
                    : summary.termination_type == ceres::NO_CONVERGENCE ? RefineTermination::kNoConvergence
                                                                        : RefineTermination::kFailure;
  run.message = summary.message;
  return run;
}

Solved Solve(const internal::AllPointsResiduals& residuals, const Pose& start, const RefineOptions& options) {
  std::array<double, kNumPoseParameters> x = PoseParameters(start);
  const int n = residuals.size() / 2;
  // Unweighted residuals for the RMS and sigma_hat: from the least-squares path's last
  // evaluation, at x (every point then in front of the camera), else evaluated below.
  double lm_pixel_squared_error = std::numeric_limits<double>::infinity();
  Solved solved;
  solved.summary = options.loss == RobustLoss::kNone ? SolveLeastSquares(residuals, options, &x, &lm_pixel_squared_error)
                                                     : SolveRobust(residuals, options, &x);
  solved.pose.rotation = RotationFromRvec(Eigen::Vector3d(x[0], x[1], x[2]));
  solved.pose.translation_mm = Eigen::Vector3d(x[3], x[4], x[5]);
  int behind = -1;
  solved.ssr_px2 = std::isfinite(lm_pixel_squared_error) ? lm_pixel_squared_error
                                                          : residuals.PixelSquaredError(x.data(), &behind);
  if (behind >= 0) {
    solved.summary.converged = false;
    solved.summary.termination = RefineTermination::kFailure;
    solved.summary.message = "target point " + std::to_string(behind + 1) + " behind the camera";
  }
  solved.summary.rms_px = std::sqrt(solved.ssr_px2 / n);
  return solved;
}

}  // namespace

constexpr NamedValue<RobustLoss> kRobustLossNames[] = {
    {RobustLoss::kNone, "none"},
    {RobustLoss::kHuber, "huber"},
    {RobustLoss::kCauchy, "cauchy"},
};

const char* RobustLossName(RobustLoss value) { return NameOf(kRobustLossNames, value); }

StatusOr<RobustLoss> ParseRobustLoss(const std::string& name) { return ParseName(kRobustLossNames, name, "robust loss"); }

Status CheckPixelSigma(double sigma_px, const std::string& what, bool zero_estimates) {
  if (zero_estimates && sigma_px == 0) return Status::Ok();
  if (sigma_px >= kMinPixelSigmaPx && sigma_px <= kMaxPixelSigmaPx) return Status::Ok();
  return Status::Error(what + " " + FormatNumber(sigma_px, 6) + " px is outside [" + FormatNumber(kMinPixelSigmaPx) + ", " +
                       FormatNumber(kMaxPixelSigmaPx) + "] px" + (zero_estimates ? " (0: estimate it)" : ""));
}

Status RefineOptions::Validate() const {
  if (max_iterations < 1) return Status::Error("max_iterations must be at least 1");
  if (!(function_tolerance >= 0) || !(gradient_tolerance >= 0) || !(parameter_tolerance >= 0)) {
    return Status::Error("tolerances must be non-negative");
  }
  if (!(loss_scale_px > 0) || !std::isfinite(loss_scale_px)) {
    return Status::Error("loss_scale_px must be positive");
  }
  if (Status s = CheckPixelSigma(pixel_sigma_px, "pixel_sigma_px"); !s.ok()) return s;
  if (!(ambiguity_chi2 > 0)) return Status::Error("ambiguity_chi2 must be positive");
  if (!(mirror_contender_chi2 >= ambiguity_chi2)) {
    return Status::Error("mirror_contender_chi2 must be at least ambiguity_chi2");
  }
  return Status::Ok();
}

Pose MirrorPose(const Pose& camera_from_target) {
  const Eigen::Vector3d sight = camera_from_target.translation_mm.normalized();
  const Eigen::Vector3d normal = camera_from_target.rotation.col(2);
  const Eigen::Vector3d mirrored = 2.0 * normal.dot(sight) * sight - normal;
  const Eigen::Quaterniond turn = Eigen::Quaterniond::FromTwoVectors(normal, mirrored);
  return {turn.toRotationMatrix() * camera_from_target.rotation, camera_from_target.translation_mm};
}

namespace {

Status CheckRefineInputs(const Intrinsics& camera, const PlanarTarget& target,
                         const std::vector<Eigen::Vector2d>& pixels, const Pose& initial,
                         const RefineOptions& options, const std::vector<double>* sigmas_px) {
  if (Status s = options.Validate(); !s.ok()) return s.WithContext("refine options");
  if (Status s = camera.Validate(); !s.ok()) return s.WithContext("camera");
  const int n = target.size();
  if (n < 4) return Status::Error("need at least 4 target points, got " + std::to_string(n));
  if (Status s = CheckImagePointCount(target, pixels.size()); !s.ok()) return s;
  for (int i = 0; i < n; ++i) {
    if (!pixels[i].allFinite()) return Status::Error("image point " + std::to_string(i + 1) + " is not finite");
  }
  if (!initial.rotation.allFinite() || !initial.translation_mm.allFinite()) {
    return Status::Error("initial pose is not finite");
  }
  if (sigmas_px != nullptr) {
    if (static_cast<int>(sigmas_px->size()) != n) {
      return Status::Error("need one sigma per point: " + std::to_string(sigmas_px->size()) +
                           " given for " + std::to_string(n) + " points");
    }
    for (int i = 0; i < n; ++i) {
      if (Status s = CheckPixelSigma((*sigmas_px)[i], "sigma of point " + std::to_string(i + 1), false); !s.ok()) {
        return s;
      }
    }
  }
  return Status::Ok();
}

// A mirror start that falls back into the same minimum means there is no second solution
// (small tilts relative to the noise): same rotation to 1e-6 rad and translation to 1e-6
// of the distance, far below any precision the data carry (>= 1e-5 rad at 0.01 px) and
// far above the solver's convergence (~1e-9 rad at the default tolerances).
bool DistinctPoses(const Pose& a, const Pose& b) {
  return Eigen::AngleAxisd(a.rotation.transpose() * b.rotation).angle() > 1e-6 ||
         (a.translation_mm - b.translation_mm).norm() > 1e-6 * a.translation_mm.norm();
}

// Every point's whitened reprojection residual: by its own sigma, else the given one, else 1 px.
internal::AllPointsResiduals PointResiduals(const Intrinsics& camera, const PlanarTarget& target,
                                            const std::vector<Eigen::Vector2d>& pixels, const RefineOptions& options,
                                            const std::vector<double>* sigmas_px) {
  const double uniform_sigma_px = options.pixel_sigma_px > 0 ? options.pixel_sigma_px : 1.0;
  std::vector<ReprojectionResidual> points;
  points.reserve(target.size());
  for (int i = 0; i < target.size(); ++i) {
    points.emplace_back(camera, target.points_mm[i], pixels[i],
                        sigmas_px != nullptr ? (*sigmas_px)[i] : uniform_sigma_px);
  }
  return internal::AllPointsResiduals(std::move(points));
}

}  // namespace

StatusOr<RefinedPose> RefinePose(const Intrinsics& camera, const PlanarTarget& target,
                                 const std::vector<Eigen::Vector2d>& pixels, const Pose& initial,
                                 const RefineOptions& options,
                                 const std::vector<double>* sigmas_px) {
  if (Status s = CheckRefineInputs(camera, target, pixels, initial, options, sigmas_px); !s.ok()) return s;
  const int n = target.size();
  const internal::AllPointsResiduals residuals = PointResiduals(camera, target, pixels, options, sigmas_px);
  Solved main = Solve(residuals, initial, options);
  if (!std::isfinite(main.ssr_px2)) {
    return Status::Error("refinement failed: " + main.summary.message);
  }
  RefinedPose result;
  const int dof = 2 * n - 6;
  // chi2 in units of the weights when sigmas are known, else of sigma_hat.
  const bool known = options.pixel_sigma_px > 0 || sigmas_px != nullptr;
  // Of the solution kept so far: when the mirror's solve wins, `main` becomes it, and so do sigma_hat
  // and the chi2 scale (they were the first solve's, the worse one's, which understated the chi-square
  // difference towards "ambiguous" and was reported as sigma_px).
  auto sigma_hat_sq = [&] { return dof > 0 ? main.ssr_px2 / dof : 0.0; };
  auto chi2_above_main = [&](double cost) {
    const double weighted_difference = 2.0 * (cost - main.summary.final_cost);
    return known ? weighted_difference
                 : (sigma_hat_sq() > 0 ? weighted_difference / sigma_hat_sq() : std::numeric_limits<double>::infinity());
  };
  const Pose mirror_start = MirrorPose(main.pose);
  // 1/2 sum |r_i / sigma_i|^2 at the mirror's start (least squares), inf when a point is behind.
  const Eigen::Matrix<double, 3, 3, Eigen::RowMajor> mirror_rotation = mirror_start.rotation;
  result.mirror_start_chi2 =
      chi2_above_main(residuals.CostWithRotation(mirror_rotation.data(), mirror_start.translation_mm.data()));
  // (With a robust loss the start's least-squares cost does not compare with the optimum's.)
  if (options.refine_mirror &&
      (options.loss != RobustLoss::kNone || result.mirror_start_chi2 < options.mirror_contender_chi2)) {
    Solved mirror = Solve(residuals, mirror_start, options);
    if (std::isfinite(mirror.ssr_px2) && DistinctPoses(main.pose, mirror.pose)) {
      if (mirror.summary.final_cost < main.summary.final_cost) {
        std::swap(main, mirror);
        result.started_on_mirror = true;
      }
      result.has_mirror = true;
      result.mirror = mirror.pose;
      result.mirror_cost = mirror.summary.final_cost;
      result.mirror_rms_px = mirror.summary.rms_px;
    }
  }
  result.camera_from_target = main.pose;
  // The given sigma; 0 for per-point sigmas (no single value); else the estimate.
  result.sigma_px = sigmas_px != nullptr ? 0.0 : known ? options.pixel_sigma_px : std::sqrt(sigma_hat_sq());
  if (result.has_mirror) {
    // With estimated sigma: (SSR_m - SSR) / sigma_hat^2 (weights were 1 px).
    result.chi2_difference = chi2_above_main(result.mirror_cost);
    result.ambiguous = result.chi2_difference < options.ambiguity_chi2;
  }
  result.summary = std::move(main.summary);
  return result;
}

}  // namespace p4pcal
