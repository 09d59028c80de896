// SPDX-License-Identifier: Apache-2.0
#include "p4pcal/estimators/estimator.h"

#include <algorithm>
#include <cmath>
#include <sstream>

#include <Eigen/Geometry>

#include "p4pcal/base/camera.h"
#include "p4pcal/base/io.h"
#include "p4pcal/base/pose.h"
#include "p4pcal/base/target.h"
#include "p4pcal/estimators/sensitivity.h"
#include "estimators/closed_form_frame.h"

namespace p4pcal {

Vector6d PoseEstimate::Quantities() const {
  Vector6d q;
  q << attitude.Vector(), camera_from_target.translation_mm;
  return q;
}

ClosedFormVariant ClosedFormVariantOf(Estimator estimator) {
  return estimator == Estimator::kPaper ? ClosedFormVariant::kPaper : ClosedFormVariant::kNearestRotation;
}

Status EstimatorOptions::Validate() const {
  if (Status s = closed_form.Validate(); !s.ok()) return s.WithContext("closed-form options");
  if (Status s = refine.Validate(); !s.ok()) return s.WithContext("refine options");
  if (!point_sigmas_px.empty() && refine.pixel_sigma_px > 0) {
    return Status::Error("give one pixel sigma or per-point sigmas, not both");
  }
  return Status::Ok();
}

namespace {

// The closed forms' covariance S Sigma S^T, Sigma the pixels' (one sigma, or one per point), S the
// sensitivity of the solution solved in `frame`.
StatusOr<Matrix6d> ClosedFormCovariance(Estimator estimator, const Intrinsics& camera, const PlanarTarget& target,
                                        const internal::ClosedFormFrame& frame,
                                        const std::vector<double>& point_sigmas_px, double sigma_px) {
  StatusOr<Matrix6Xd> s = internal::ClosedFormPixelSensitivityInFrame(ClosedFormVariantOf(estimator), camera, target, frame);
  if (!s.ok()) return s.status();
  Eigen::VectorXd variances(2 * target.size());
  for (int i = 0; i < target.size(); ++i) {
    const double sigma = point_sigmas_px.empty() ? sigma_px : point_sigmas_px[i];
    variances.segment<2>(2 * i).setConstant(sigma * sigma);
  }
  return Matrix6d(*s * variances.asDiagonal() * s->transpose());
}

}  // namespace

namespace {

// Image points on one line (their spread across it at most kCollinearRatio of the spread along
// it) are a target seen edge-on, whatever the target: no pose follows from them, though a closed
// form still returns numbers (54 collinear pixels gave pitch -89.3 deg). 1e-6 of a 1000 px board
// is 0.001 px, below any detector's noise, so a view that is merely steep passes by far (the
// seed's square at pitch 89.99 deg spreads 36 px across its 731 px, a ratio of 0.05).
constexpr double kCollinearRatio = 1e-6;

Status CheckNotCollinear(const std::vector<Eigen::Vector2d>& pixels) {
  Eigen::Vector2d mean = Eigen::Vector2d::Zero();
  for (const Eigen::Vector2d& x : pixels) mean += x;
  mean /= static_cast<double>(pixels.size());
  double sxx = 0, sxy = 0, syy = 0;  // the scatter matrix [sxx sxy; sxy syy]
  for (const Eigen::Vector2d& x : pixels) {
    const Eigen::Vector2d d = x - mean;
    sxx += d(0) * d(0);
    sxy += d(0) * d(1);
    syy += d(1) * d(1);
  }
  // Its eigenvalues in closed form, m -+ r, compared squared (no root on the path a Monte Carlo
  // trial takes; the values are sums of squared pixels, far from overflow).
  const double m = (sxx + syy) / 2, half = (sxx - syy) / 2, r = std::sqrt(half * half + sxy * sxy);
  if (!(m - r <= kCollinearRatio * kCollinearRatio * (m + r))) return Status::Ok();
  const double across = std::sqrt(std::max(0.0, m - r) / pixels.size());
  const double along = std::sqrt(std::max(0.0, m + r) / pixels.size());
  return Status::Error("the " + std::to_string(pixels.size()) + " image points lie on one line (RMS spread " +
                       FormatNumber(across, 3) + " px across it, " + FormatNumber(along, 4) +
                       " px along): the target is seen edge-on and the pose is not determined");
}

}  // namespace

namespace {

StatusOr<PoseEstimate> EstimatePoseOrThrow(const Intrinsics& camera, const PlanarTarget& target,
                                    const std::vector<Eigen::Vector2d>& pixels,
                                    const EstimatorOptions& options) {
  if (Status s = options.Validate(); !s.ok()) return s;
  if (Status s = CheckImagePointCount(target, pixels.size()); !s.ok()) return s;
  if (Status s = CheckNotCollinear(pixels); !s.ok()) return s;
  StatusOr<internal::ClosedFormFrame> frame = internal::ClosedFormFrameOf(camera, pixels);
  if (!frame.ok()) return frame.status();
  StatusOr<ClosedFormSolution> solution =
      internal::SolveClosedFormInFrame(ClosedFormVariantOf(options.estimator), target, *frame, options.closed_form);
  if (!solution.ok()) return solution.status();
  PoseEstimate estimate;
  estimate.estimator = options.estimator;
  estimate.camera_from_target = solution->camera_from_target;
  estimate.condition_number = solution->condition_number;
  const std::vector<double>* point_sigmas = options.point_sigmas_px.empty() ? nullptr : &options.point_sigmas_px;
  if (options.estimator == Estimator::kRefined || options.covariance) {
    // The closed form's rotation (nearest rotation already, but for `paper`) starts it.
    const Eigen::Matrix3d& start = solution->camera_from_target.rotation;
    StatusOr<RefinedPose> refined =
        RefinePose(camera, target, pixels,
                   {options.estimator == Estimator::kPaper ? NearestRotation(start) : start,
                    solution->camera_from_target.translation_mm},
                   options.refine, point_sigmas);
    if (!refined.ok()) return refined.status();
    if (options.estimator == Estimator::kRefined) estimate.camera_from_target = refined->camera_from_target;
    estimate.refined = std::move(*refined);
  }
  estimate.attitude = AttitudeFromRotation(estimate.camera_from_target.rotation);
  if (options.covariance) {
    StatusOr<PoseCovariance> covariance =
        ComputePoseCovariance(camera, target, pixels, estimate.refined->camera_from_target,
                              CovarianceOptionsFor(options.refine, point_sigmas));
    if (covariance.ok() && options.estimator != Estimator::kRefined) {
      StatusOr<Matrix6d> closed = ClosedFormCovariance(options.estimator, camera, target, *frame,
                                                       options.point_sigmas_px, covariance->sigma_px);
      if (closed.ok()) {
        covariance->quantities = *closed;
      } else {
        covariance = closed.status();
      }
    }
    if (covariance.ok()) {
      estimate.covariance = *covariance;
    } else {
      estimate.covariance_error = covariance.status().message();
    }
  }
  return estimate;
}

}  // namespace

StatusOr<PoseEstimate> EstimatePose(const Intrinsics& camera, const PlanarTarget& target,
                                    const std::vector<Eigen::Vector2d>& pixels,
                                    const EstimatorOptions& options) {
  return NoThrow("pose estimate", [&]() -> StatusOr<PoseEstimate> {
    return EstimatePoseOrThrow(camera, target, pixels, options);
  });
}

StatusOr<Matrix6Xd> PoseSensitivity(Estimator estimator, const Intrinsics& camera, const PlanarTarget& target,
                                    const std::vector<Eigen::Vector2d>& pixels) {
  if (estimator != Estimator::kRefined) {
    return ClosedFormPixelSensitivity(ClosedFormVariantOf(estimator), camera, target, pixels);
  }
  StatusOr<PoseEstimate> estimate = EstimatePose(camera, target, pixels);
  if (!estimate.ok()) return estimate.status();
  StatusOr<RefinedSensitivity> lin = LinearizeRefinedPose(camera, target, estimate->camera_from_target);
  if (!lin.ok()) return lin.status();
  return lin->pixels;
}

}  // namespace p4pcal
