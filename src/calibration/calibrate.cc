// SPDX-License-Identifier: Apache-2.0
#include "p4pcal/calibration/calibrate.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <functional>
#include <memory>
#include <numeric>
#include <set>
#include <sstream>
#include <thread>

#include <ceres/ceres.h>
#include <ceres/rotation.h>
#include <Eigen/Dense>
#include <opencv2/calib3d.hpp>

#include "p4pcal/base/io.h"
#include "p4pcal/base/names.h"
#include "p4pcal/base/target.h"
#include "p4pcal/estimators/estimator.h"
#include "base/projection.h"
#include "base/statistics.h"
#include "calibration/calibrate_internal.h"
#include "calibration/residual_tests_internal.h"

namespace p4pcal {
using namespace internal;  // the steps of calibration/calibrate_internal.h

namespace {

// Per camera.h parameter: estimated (in the model, not held by a flag or by name).
std::vector<bool> FreeParameters(const CalibrateOptions& options) {
  std::vector<bool> free(kIntr, false);
  if (options.model == CameraModel::kSplined) return free;  // the core held at the lean fit's: the knots are free
  for (int i : ModelParameters(options.model)) free[i] = true;
  if (options.fix_aspect_ratio) free[1] = false;  // fy = aspect fx
  if (options.fix_principal_point) free[2] = free[3] = false;
  if (options.zero_tangent && LensOf(options.model) == LensModel::kBrownConrady) free[6] = free[7] = false;
  for (const std::string& name : options.fix) free[IntrinsicParameterIndex(name)] = false;
  return free;
}

}  // namespace



namespace {

Status CheckCalibrationInputs(const PlanarTarget& target, int width_px, int height_px,
                              const std::vector<CalibrationView>& views, const CalibrateOptions& options) {
  if (Status s = options.Validate(); !s.ok()) return s;
  if (Status s = CheckImageSize(width_px, height_px); !s.ok()) return s;
  if (Status s = CheckPointsInImage(views, width_px, height_px); !s.ok()) return s;
  if (target.size() < 4) return Status::Error("the target has fewer than 4 points");
  for (int i = 0; i < target.size(); ++i) {
    if (!target.points_mm[i].allFinite()) return Status::Error("target point " + std::to_string(i + 1) + " is not finite");
  }
  return Status::Ok();
}

// Fewer than 3 usable views: the error, with the first reason a view was not used.
Status TooFewViews(const std::vector<CalibratedView>& listed, int usable, size_t given) {
  std::string why;
  for (const CalibratedView& v : listed) {
    if (v.LeftOut()) {
      why = " (" + v.name + ": " + v.message + ")";
      break;
    }
  }
  return Status::Error("only " + std::to_string(usable) + " usable view" + (usable == 1 ? "" : "s") + " of " +
                       std::to_string(given) + ": calibration needs at least 3" + why);
}

// The solve from the start: the rational model in two stages, then the warp, then the outlier
// passes.
Status SolveFromStart(const CalibrateOptions& options, Problem* problem, Calibration* result) {
  auto solve = [&](const std::vector<bool>& free) -> Status {
    const SolveSummary s = Solve(problem, free, options.max_iterations, options.run.threads, options.run.cancel);
    result->iterations += s.iterations;
    if (options.run.cancelled()) return Status::Interrupted("calibration interrupted");
    if (!s.usable) return Status::Error("the solver failed: " + s.message);
    return Status::Ok();
  };
  if (options.model == CameraModel::kOpenCv8) {
    std::vector<bool> stage = problem->free;
    for (int i = 8; i < kIntr; ++i) stage[i] = false;
    if (Status s = solve(stage); !s.ok()) return s;
  }
  if (Status s = solve(problem->free); !s.ok()) return s;
  if (options.board_warp) {
    result->rms_without_warp_px = std::sqrt(SquaredSum(ResidualNorms(*problem)) / problem->NumPoints());
    problem->board_warp = true;
    if (Status s = solve(problem->free); !s.ok()) return s;
  }
  if (options.outlier_sigma <= 0) return Status::Ok();
  return RejectOutliers(options, problem->NumGlobal(), problem, result, [&] { return solve(problem->free); });
}

// The splined model from the lean fit in *problem (calibrate.h): its core held, the knots started
// on the lean model, then solved again (warp and outliers as for every model).
Status SplinedFromLean(const CalibrateOptions& options, int width_px, int height_px, Problem* problem,
                       Calibration* result) {
  result->spline_start = LeanFitOf(*problem, options.spline_start);
  if (Status s = ConvertToSplined(options.splined, width_px, height_px, problem); !s.ok()) return s;
  problem->free = FreeParameters(options);
  result->model = options.model;
  result->parameters = ModelParameters(options.model);
  return SolveFromStart(options, problem, result);
}

// The solve, for the double sphere from three starts along the valley its xi, focal lengths and
// alpha share (calibrate.h, `note`): xi = 0 at the start's focal length f0, and xi = -0.3, +0.3 at
// f0 (1 + xi) (the same focal length on the axis, where the lens images as f / (1 + xi)); the
// lowest cost is kept. From xi = 0 alone the solve takes either branch of the valley: on a
// synthetic lens of xi -0.18, alpha 0.59 it ended at xi +0.21, where the noise-free views fit to
// 0.032 px (the truth: 0).
Status SolveFromStarts(const CalibrateOptions& options, Problem* problem, Calibration* result) {
  if (problem->lens != LensModel::kDoubleSphere || !problem->free[4] || options.initial) {
    return SolveFromStart(options, problem, result);
  }
  Problem best;
  Calibration best_result;
  double best_ssr = std::numeric_limits<double>::infinity();
  Status last = Status::Ok();
  std::vector<std::pair<double, double>> ends;  // (SSR, xi) of every solve
  for (double xi : {0.0, -0.3, 0.3}) {
    Problem candidate = *problem;
    Calibration solved = *result;
    candidate.intrinsics[4] = xi;
    candidate.intrinsics[0] *= 1 + xi;
    candidate.intrinsics[1] *= 1 + xi;
    if (Status s = SolveFromStart(options, &candidate, &solved); !s.ok()) {
      last = s;
      continue;
    }
    const double ssr = SquaredSum(ResidualNorms(candidate));
    ends.emplace_back(ssr, candidate.intrinsics[4]);
    if (ssr < best_ssr) {
      best_ssr = ssr;
      best = std::move(candidate);
      best_result = std::move(solved);
    }
  }
  if (!std::isfinite(best_ssr)) return last;
  *problem = std::move(best);
  *result = std::move(best_result);
  // Another branch whose cost is within 9 sigma^2 of this one's (a likelihood ratio of e^4.5):
  // the data cannot tell the two apart, and the covariance describes this one only.
  const int dof = 2 * problem->NumPoints() - problem->FreeIntrinsics() - kPose * static_cast<int>(problem->points.size());
  const double sigma2 = dof > 0 ? best_ssr / dof : 0.0;
  for (const auto& [ssr, xi] : ends) {
    if (std::abs(xi - problem->intrinsics[4]) > 0.05 && ssr - best_ssr < 9 * sigma2) {
      result->note = "a second double sphere fit (xi " + FormatNumber(xi, 3) + ", RMS " +
                     FormatNumber(std::sqrt(ssr / problem->NumPoints()), 4) + " px) is within the noise of this one (xi " +
                     FormatNumber(problem->intrinsics[4], 3) +
                     "): the views cannot tell the two apart, and the standard deviations describe this one only; "
                     "views reaching nearer the image circle's rim separate them";
      break;
    }
  }
  return Status::Ok();
}

// The uncertainty at the solution: sigma (given or estimated), the intrinsics' and every view's
// covariance, the camera, and the projection-uncertainty grids at the range and at infinity; the
// normal equations they came from.
StatusOr<Normal> FillUncertainty(const CalibrateOptions& options, const Problem& problem, int width_px, int height_px,
                                 Calibration* result) {
  StatusOr<Normal> normal = BuildNormal(problem);
  if (!normal.ok()) return normal;
  const int n_global = static_cast<int>(std::lround(normal->effective_globals));
  result->n_points = problem.NumPoints();
  result->regularization_share = normal->regularization_ssr / (normal->ssr + normal->regularization_ssr);
  result->ssr = normal->ssr;
  result->n_parameters = n_global + kPose * static_cast<int>(problem.points.size());
  result->degrees_of_freedom = 2 * result->n_points - result->n_parameters;
  if (options.pixel_sigma_px > 0) {
    result->sigma_px = options.pixel_sigma_px;
  } else {
    if (result->degrees_of_freedom <= 0) {
      return Status::Error("cannot estimate the pixel sigma: " + std::to_string(result->degrees_of_freedom) +
                           " degrees of freedom (give a pixel sigma or more views)");
    }
    result->sigma_px = std::sqrt(normal->ssr / result->degrees_of_freedom);  // ssr whitened
    result->sigma_estimated = true;
  }
  const double s2 = result->sigma_px * result->sigma_px;
  FillCovariance(problem, *normal, s2, result);
  result->camera = problem.Camera(width_px, height_px);
  if (Status s = result->camera.Validate(); !s.ok()) {
    return Status::Error("the calibrated camera is not a camera: " + s.message() +
                         " (are the points in pixels, of images of this size?)");
  }
  result->board_warp_mm = Eigen::Vector2d(problem.warp[0], problem.warp[1]);
  FillViews(problem, *normal, s2, result);
  result->information_conditioning = normal->conditioning;
  result->weakest_parameters = normal->weakest;
  result->residual_tests = TestResiduals(problem, *normal, result->camera);
  std::vector<double> ranges;
  for (const CalibratedView& v : result->views) {
    if (v.used) ranges.push_back(v.camera_from_target.translation_mm.norm());
  }
  const double range = options.working_range_mm > 0 ? options.working_range_mm : Median(ranges);
  for (double r : {range, std::numeric_limits<double>::infinity()}) {
    result->projection_uncertainty.push_back(ProjectionUncertaintyGrid(
        problem, *normal, result->camera, result->sigma_px, r, options.uncertainty_grid_cols,
        options.uncertainty_grid_rows));
  }
  return normal;
}

// What the result keeps of its solve (Calibration::state).
std::shared_ptr<const CalibrationState> SolveState(const PlanarTarget& target, const CalibrateOptions& options,
                                                   Problem problem, Normal normal) {
  auto state = std::make_shared<CalibrationState>();
  state->target = target;
  state->options = options;
  state->options.run = {};  // the caller's, gone with the call
  state->problem = std::move(problem);
  state->normal = std::move(normal);
  return state;
}

StatusOr<Calibration> CalibrateOrThrow(const PlanarTarget& target, int width_px, int height_px,
                                const std::vector<CalibrationView>& views, const CalibrateOptions& options) {
  if (Status s = CheckCalibrationInputs(target, width_px, height_px, views, options); !s.ok()) return s;
  using Clock = std::chrono::steady_clock;
  const Clock::time_point started = Clock::now();
  auto seconds = [](Clock::time_point from) { return std::chrono::duration<double>(Clock::now() - from).count(); };
  // A splined model starts from its lean model's calibration (calibrate.h).
  CalibrateOptions first = options;
  if (options.model == CameraModel::kSplined) first.model = options.spline_start;
  Calibration result;
  result.model = first.model;
  result.parameters = ModelParameters(first.model);
  Problem problem;
  problem.free = FreeParameters(first);
  problem.lens = LensOf(first.model);
  problem.fix_aspect = options.fix_aspect_ratio;
  if (problem.FreeIntrinsics() == 0) {
    return Status::Error(std::string("every parameter of the ") + CameraModelName(first.model) +
                         " model is held fixed: nothing to calibrate");
  }
  const std::vector<Eigen::Matrix3d> homographies = CollectViews(target, views, options.keep_duplicates, &problem, &result.views);
  const int usable = static_cast<int>(problem.points.size());
  if (usable < 3) return TooFewViews(result.views, usable, views.size());
  problem.poses.resize(usable);
  if (Status s = ChooseStart(first, homographies, width_px, height_px, &problem, &result.start, &result.views);
      !s.ok()) {
    return s;
  }
  if (problem.points.size() < 3) return TooFewViews(result.views, static_cast<int>(problem.points.size()), views.size());
  const Problem started_problem = problem;
  const Calibration started_result = result;
  if (Status s = SolveFromStarts(first, &problem, &result); !s.ok()) return s;
  if (options.model == CameraModel::kSplined) {
    if (Status s = SplinedFromLean(options, width_px, height_px, &problem, &result); !s.ok()) return s;
  }
  result.solve_seconds = seconds(started);
  Clock::time_point uncertainty_started = Clock::now();
  StatusOr<Normal> uncertainty = FillUncertainty(options, problem, width_px, height_px, &result);
  if (uncertainty.status().kind() == StatusKind::kUndetermined && problem.lens == LensModel::kDoubleSphere && problem.free[4] &&
      std::abs(problem.intrinsics[4]) < 0.05) {
    // The double sphere's singular point (calibrate.h, `note`): the solve drifts to xi = 0 along
    // a valley whose bottom is flat to first order. Solved again from the start with xi at 0.
    const double xi = problem.intrinsics[4];
    problem = started_problem;
    problem.intrinsics[4] = 0.0;
    problem.free[4] = false;
    result = started_result;
    result.note = "xi held at 0: the fit went to xi = " + FormatNumber(xi, 3) +
                  ", where the double sphere's xi, focal lengths and alpha move together to first order (no "
                  "data can determine xi there)";
    if (Status s = SolveFromStart(options, &problem, &result); !s.ok()) return s;
    result.solve_seconds = seconds(started);
    uncertainty_started = Clock::now();
    uncertainty = FillUncertainty(options, problem, width_px, height_px, &result);
  }
  if (!uncertainty.ok()) return uncertainty.status();
  result.uncertainty_seconds = seconds(uncertainty_started);
  result.state = SolveState(target, options, std::move(problem), std::move(*uncertainty));
  return result;
}

}  // namespace

StatusOr<Calibration> Calibrate(const PlanarTarget& target, int width_px, int height_px,
                                const std::vector<CalibrationView>& views, const CalibrateOptions& options) {
  return NoThrow("calibration", [&]() -> StatusOr<Calibration> {
    return CalibrateOrThrow(target, width_px, height_px, views, options);
  });
}


}  // namespace p4pcal
