#include "p4pcal/refine.h"

#include <cmath>
#include <memory>
#include <string>

#include <ceres/ceres.h>
#include <ceres/tiny_solver.h>

#include "p4pcal/attitude.h"
#include "projection.h"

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

const char* TinyStatusName(int status) {
  using Tiny = ceres::TinySolver<internal::TinyPoseFunction>;
  switch (status) {
    case Tiny::GRADIENT_TOO_SMALL: return "gradient tolerance reached";
    case Tiny::RELATIVE_STEP_SIZE_TOO_SMALL: return "parameter tolerance reached";
    case Tiny::COST_TOO_SMALL: return "cost below threshold";
    case Tiny::COST_CHANGE_TOO_SMALL: return "function tolerance reached";
    case Tiny::HIT_MAX_ITERATIONS: return "maximum number of iterations reached";
  }
  return "unknown";
}

// Least squares (no robust loss): ceres::TinySolver on all points at once, a few microseconds
// per solve. With a robust loss: a ceres::Problem with one residual block (and loss) per point.
Solved Solve(const Intrinsics& camera, const PlanarTarget& target,
             const std::vector<Eigen::Vector2d>& pixels, const std::vector<double>& sigmas,
             const Pose& start, const RefineOptions& options) {
  std::array<double, kNumPoseParameters> x = PoseParameters(start);
  const IntrinsicParameters intrinsics = camera.Parameters();
  std::vector<ReprojectionResidual> points;
  for (int i = 0; i < target.size(); ++i) {
    points.emplace_back(intrinsics, target.points_mm[i], pixels[i], sigmas[i]);
  }
  RefineSummary run;
  if (options.loss == RobustLoss::kNone) {
    const internal::AllPointsResiduals residuals(std::move(points));
    const internal::TinyPoseFunction function{&residuals};
    using Tiny = ceres::TinySolver<internal::TinyPoseFunction>;
    Tiny solver;
    solver.options.max_num_iterations = options.max_iterations;
    solver.options.gradient_tolerance = options.gradient_tolerance;
    solver.options.parameter_tolerance = options.parameter_tolerance;
    // TinySolver's function tolerance is absolute; the cost is ~n at the optimum in sigma units.
    solver.options.function_tolerance = options.function_tolerance * target.size();
    Tiny::Parameters parameters = Eigen::Map<const Tiny::Parameters>(x.data());
    const Tiny::Summary& summary = solver.Solve(function, &parameters);
    Eigen::Map<Tiny::Parameters>(x.data()) = parameters;
    run.initial_cost = summary.initial_cost;
    run.final_cost = summary.final_cost;
    run.iterations = summary.iterations;
    run.converged = summary.status != Tiny::HIT_MAX_ITERATIONS;
    run.termination = run.converged ? "CONVERGENCE" : "NO_CONVERGENCE";
    run.message = TinyStatusName(summary.status);
  } else {
    ceres::Problem problem;
    for (int i = 0; i < target.size(); ++i) {
      const double scale = options.loss_scale_px / sigmas[i];  // in whitened units
      ceres::LossFunction* loss = options.loss == RobustLoss::kHuber
                                      ? static_cast<ceres::LossFunction*>(new ceres::HuberLoss(scale))
                                      : new ceres::CauchyLoss(scale);
      problem.AddResidualBlock(
          new ceres::AutoDiffCostFunction<ReprojectionResidual, 2, kNumPoseParameters>(
              new ReprojectionResidual(points[i])),
          loss, x.data());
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
    run.initial_cost = summary.initial_cost;
    run.final_cost = summary.final_cost;
    run.iterations = static_cast<int>(summary.iterations.size());
    run.termination = ceres::TerminationTypeToString(summary.termination_type);
    run.converged = summary.termination_type == ceres::CONVERGENCE;
    run.message = summary.message;
  }

  Solved solved;
  solved.pose.rotation = RotationFromRvec(Eigen::Vector3d(x[0], x[1], x[2]));
  solved.pose.translation_mm = Eigen::Vector3d(x[3], x[4], x[5]);
  solved.summary = run;
  // Unweighted residuals for the RMS and sigma_hat.
  for (int i = 0; i < target.size(); ++i) {
    double projected[2];
    const double xy[2] = {target.points_mm[i](0), target.points_mm[i](1)};
    if (!internal::ProjectTargetPoint(x.data(), intrinsics.data(), xy, projected)) {
      solved.summary.converged = false;
      solved.summary.message = "target point " + std::to_string(i + 1) + " behind the camera";
      solved.ssr_px2 = std::numeric_limits<double>::infinity();
      break;
    }
    solved.ssr_px2 += std::pow(projected[0] - pixels[i](0), 2) + std::pow(projected[1] - pixels[i](1), 2);
  }
  solved.summary.rms_px = std::sqrt(solved.ssr_px2 / target.size());
  return solved;
}

// 1/2 sum |r_i / sigma_i|^2 at `pose` (least squares; the mirror test's start), inf when a point
// is not in front of the camera.
double WeightedCost(const Intrinsics& camera, const PlanarTarget& target, const std::vector<Eigen::Vector2d>& pixels,
                    const std::vector<double>& sigmas, const Pose& pose) {
  const std::array<double, kNumPoseParameters> x = PoseParameters(pose);
  const IntrinsicParameters intrinsics = camera.Parameters();
  double cost = 0;
  for (int i = 0; i < target.size(); ++i) {
    double projected[2];
    const double xy[2] = {target.points_mm[i](0), target.points_mm[i](1)};
    if (!internal::ProjectTargetPoint(x.data(), intrinsics.data(), xy, projected)) {
      return std::numeric_limits<double>::infinity();
    }
    cost += 0.5 * (std::pow(projected[0] - pixels[i](0), 2) + std::pow(projected[1] - pixels[i](1), 2)) /
            (sigmas[i] * sigmas[i]);
  }
  return cost;
}

}  // namespace

const char* RobustLossName(RobustLoss loss) {
  switch (loss) {
    case RobustLoss::kNone: return "none";
    case RobustLoss::kHuber: return "huber";
    case RobustLoss::kCauchy: return "cauchy";
  }
  return "none";
}

StatusOr<RobustLoss> ParseRobustLoss(const std::string& name) {
  for (RobustLoss l : {RobustLoss::kNone, RobustLoss::kHuber, RobustLoss::kCauchy}) {
    if (name == RobustLossName(l)) return l;
  }
  return Status::Error("unknown robust loss '" + name + "' (none, huber, cauchy)");
}

Status RefineOptions::Validate() const {
  if (max_iterations < 1) return Status::Error("max_iterations must be at least 1");
  if (!(function_tolerance >= 0) || !(gradient_tolerance >= 0) || !(parameter_tolerance >= 0)) {
    return Status::Error("tolerances must be non-negative");
  }
  if (!(loss_scale_px > 0) || !std::isfinite(loss_scale_px)) {
    return Status::Error("loss_scale_px must be positive");
  }
  if (!(pixel_sigma_px >= 0) || !std::isfinite(pixel_sigma_px)) {
    return Status::Error("pixel_sigma_px must be non-negative (0: estimate)");
  }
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

StatusOr<RefinedPose> RefinePose(const Intrinsics& camera, const PlanarTarget& target,
                                 const std::vector<Eigen::Vector2d>& pixels, const Pose& initial,
                                 const RefineOptions& options,
                                 const std::vector<double>* sigmas_px) {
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
  std::vector<double> sigmas(n, options.pixel_sigma_px > 0 ? options.pixel_sigma_px : 1.0);
  if (sigmas_px != nullptr) {
    if (static_cast<int>(sigmas_px->size()) != n) {
      return Status::Error("need one sigma per point: " + std::to_string(sigmas_px->size()) +
                           " given for " + std::to_string(n) + " points");
    }
    for (int i = 0; i < n; ++i) {
      if (!((*sigmas_px)[i] > 0) || !std::isfinite((*sigmas_px)[i])) {
        return Status::Error("sigma of point " + std::to_string(i + 1) + " must be positive");
      }
    }
    sigmas = *sigmas_px;
  }

  Solved main = Solve(camera, target, pixels, sigmas, initial, options);
  if (!std::isfinite(main.ssr_px2)) {
    return Status::Error("refinement failed: " + main.summary.message);
  }
  RefinedPose result;
  const int dof = 2 * n - 6;
  // chi2 in units of the weights when sigmas are known, else of sigma_hat.
  const bool known = options.pixel_sigma_px > 0 || sigmas_px != nullptr;
  const double sigma_hat_sq = dof > 0 ? main.ssr_px2 / dof : 0.0;
  auto chi2_above_main = [&](double cost) {
    const double weighted_difference = 2.0 * (cost - main.summary.final_cost);
    return known ? weighted_difference
                 : (sigma_hat_sq > 0 ? weighted_difference / sigma_hat_sq : std::numeric_limits<double>::infinity());
  };
  const Pose mirror_start = MirrorPose(main.pose);
  result.mirror_start_chi2 = chi2_above_main(WeightedCost(camera, target, pixels, sigmas, mirror_start));
  // (With a robust loss the start's least-squares cost does not compare with the optimum's.)
  if (options.refine_mirror &&
      (options.loss != RobustLoss::kNone || result.mirror_start_chi2 < options.mirror_contender_chi2)) {
    Solved mirror = Solve(camera, target, pixels, sigmas, mirror_start, options);
    // A mirror start that falls back into the same minimum means there is no second solution
    // (small tilts relative to the noise): same rotation to 1e-6 rad and translation to 1e-6
    // of the distance, far below any precision the data carry (>= 1e-5 rad at 0.01 px) and
    // far above the solver's convergence (~1e-9 rad at the default tolerances).
    const bool distinct =
        Eigen::AngleAxisd(main.pose.rotation.transpose() * mirror.pose.rotation).angle() > 1e-6 ||
        (main.pose.translation_mm - mirror.pose.translation_mm).norm() >
            1e-6 * main.pose.translation_mm.norm();
    if (std::isfinite(mirror.ssr_px2) && distinct) {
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
  result.summary = main.summary;
  // The given sigma; 0 for per-point sigmas (no single value); else the estimate.
  result.sigma_px = sigmas_px != nullptr ? 0.0 : known ? options.pixel_sigma_px : std::sqrt(sigma_hat_sq);
  if (result.has_mirror) {
    // With estimated sigma: (SSR_m - SSR) / sigma_hat^2 (weights were 1 px).
    result.chi2_difference = chi2_above_main(result.mirror_cost);
    result.ambiguous = result.chi2_difference < options.ambiguity_chi2;
  }
  return result;
}

}  // namespace p4pcal
