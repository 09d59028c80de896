// SPDX-License-Identifier: Apache-2.0
// The covariance of a refined pose from the problem Jacobian, and its transformation to the
// seed's attitude and translation.
//
// With J_i = d(residual_i)/d(rvec, t) at the optimum, residuals whitened by each point's sigma
// (z_i = r_i / sigma_i), and M_i the loss's weight of point i (the identity without a loss):
//   H = sum J_i^T M_i J_i,  B = sum J_i^T M_i^2 J_i,  Cov(rvec, t) = s^2 H^-1 B H^-1
// which is s^2 (J^T W J)^-1, W = diag(1 / sigma_i^2), without a robust loss. For a robust loss
// rho(|z|^2), M_i = rho' I + 2 rho'' z_i z_i^T: the first-order response of the M-estimator to
// Gaussian noise (the sandwich form; an outlier in Huber's linear range counts only across its
// residual, with weight k / |z|).  s = 1 when the sigmas are given; otherwise s is estimated:
// s^2 = SSR / (2n - 6) without a loss, and 1.4826 MAD(r) sqrt(2n / (2n - 6)) (a robust scale)
// with one.   Cov(q) = A Cov(rvec, t) A^T,  q = (azimuth, pitch, roll [rad], tx, ty, tz [mm]),
// A = dq/d(rvec, t) (the Jacobian of the attitude extraction).
#pragma once

#include <vector>

#include <Eigen/Core>

#include "p4pcal/base/camera.h"
#include "p4pcal/base/error.h"
#include "p4pcal/base/pose.h"
#include "p4pcal/base/target.h"
#include "p4pcal/estimators/refine.h"

namespace p4pcal {

// ceres::Covariance, or the explicit (J^T W J)^-1 (equal to 1e-9, covariance_test; the default,
// 10x faster). With a robust loss both give the sandwich, computed explicitly: ceres::Covariance
// has no sandwich form.
enum class CovarianceMethod { kCeres, kEigen };

struct CovarianceOptions {
  // Image noise, px: > 0 given; 0 estimated from the residuals (needs 2n - 6 > 0).
  double pixel_sigma_px = 0.0;
  // One known sigma per point, px (then pixel_sigma_px must be 0); empty: all points alike.
  std::vector<double> point_sigmas_px;
  RobustLoss loss = RobustLoss::kNone;  // the loss the pose was refined with (refine.h)
  double loss_scale_px = 1.0;
  CovarianceMethod method = CovarianceMethod::kEigen;

  Status Validate(int n_points) const;  // names the offending field or point
};

// The weighting of a refinement, for the covariance of its result.
CovarianceOptions CovarianceOptionsFor(const RefineOptions& refine,
                                       const std::vector<double>* point_sigmas_px = nullptr);

struct PoseCovariance {
  Matrix6d parameters = Matrix6d::Zero();  // (rvec, t) of camera_from_target
  Matrix6d quantities = Matrix6d::Zero();  // (azimuth, pitch, roll [rad], tx, ty, tz [mm])
  double sigma_px = 0.0;          // the one sigma (given or estimated); 0 for per-point sigmas
  bool sigma_estimated = false;  // estimated from the residuals, not given
  int degrees_of_freedom = 0;    // 2n - 6
  double condition_number = 0.0;  // of J^T J

  Vector6d Sigmas() const { return quantities.diagonal().cwiseSqrt(); }  // 1-sigma
  Matrix6d Correlation() const;
};

// Covariance at `optimum` (a refined pose for `pixels`). Errors: degenerate geometry
// (rank-deficient H, reported with its condition number), no degrees of freedom to estimate
// sigma, non-finite input (naming the point).
StatusOr<PoseCovariance> ComputePoseCovariance(const Intrinsics& camera, const PlanarTarget& target,
                                               const std::vector<Eigen::Vector2d>& pixels,
                                               const Pose& optimum, const CovarianceOptions& options);
// The same with one sigma for every point (0: estimated) and no loss.
StatusOr<PoseCovariance> ComputePoseCovariance(const Intrinsics& camera, const PlanarTarget& target,
                                               const std::vector<Eigen::Vector2d>& pixels,
                                               const Pose& optimum, double pixel_sigma_px,
                                               CovarianceMethod method = CovarianceMethod::kEigen);

// The pose covariance (q order) that an intrinsics covariance (12x12, order of camera.h)
// adds: S_I Cov_I S_I^T. Add it to PoseCovariance::quantities for the total.
StatusOr<Matrix6d> PropagateIntrinsicsCovariance(
    const Intrinsics& camera, const PlanarTarget& target, const Pose& optimum,
    const IntrinsicsCovariance& intrinsics_covariance);

}  // namespace p4pcal
