// The covariance of a refined pose from the problem Jacobian, its transformation to the
// seed's attitude and translation, and the first-order sensitivities of the refined estimator.
//
// With J = d(residual)/d(rvec, t) at the optimum (residuals in px):
//   Cov(rvec, t) = sigma^2 (J^T J)^-1,  sigma given, or sigma_hat^2 = SSR / (2n - 6)
//   Cov(q) = A Cov(rvec, t) A^T,  q = (azimuth, pitch, roll [rad], tx, ty, tz [mm]),
//   A = dq/d(rvec, t)   (the Jacobian of the attitude extraction).
// The refined estimate responds to a change dx of the observations by
//   dq = A G dx,  G = (J^T J)^-1 J^T,
// to target points by dq = -A G J_X dX and to intrinsics by dq = -A G J_I dI.
#pragma once

#include <vector>

#include <Eigen/Core>

#include "p4pcal/camera.h"
#include "p4pcal/error.h"
#include "p4pcal/estimator.h"
#include "p4pcal/pose.h"
#include "p4pcal/target.h"

namespace p4pcal {

using Matrix6d = Eigen::Matrix<double, 6, 6>;

enum class CovarianceMethod { kCeres, kEigen };  // ceres::Covariance, or explicit (J^T J)^-1

struct PoseCovariance {
  Matrix6d parameters = Matrix6d::Zero();  // (rvec, t) of camera_from_target
  Matrix6d quantities = Matrix6d::Zero();  // (azimuth, pitch, roll [rad], tx, ty, tz [mm])
  double sigma_px = 0.0;
  bool sigma_estimated = false;  // sigma_hat from the residuals, not given
  int degrees_of_freedom = 0;    // 2n - 6
  double condition_number = 0.0;  // of J^T J

  Vector6d Sigmas() const { return quantities.diagonal().cwiseSqrt(); }  // 1-sigma
  Matrix6d Correlation() const;
};

// A = d(azimuth, pitch, roll, tx, ty, tz) / d(rvec, t) at a pose: Cov(q) = A Cov(rvec, t) A^T.
Matrix6d PoseQuantitiesJacobian(const Pose& camera_from_target);

// Covariance at `optimum` (a refined pose for `pixels`). `pixel_sigma_px` > 0 fixes sigma;
// 0 estimates it a posteriori (needs 2n - 6 > 0). Errors: degenerate geometry (rank-deficient
// J, reported with its condition number), no degrees of freedom to estimate sigma.
StatusOr<PoseCovariance> ComputePoseCovariance(const Intrinsics& camera, const PlanarTarget& target,
                                               const std::vector<Eigen::Vector2d>& pixels,
                                               const Pose& optimum, double pixel_sigma_px,
                                               CovarianceMethod method = CovarianceMethod::kCeres);

// The linearisation of the refined estimator at `optimum`.
struct RefinedSensitivity {
  Matrix6Xd pixels;         // dq / d(x1, y1, ..., xn, yn)
  Matrix6Xd target_points;  // dq / d(X1, Y1, ..., Xn, Yn)  (exact)
  Eigen::Matrix<double, 6, kNumIntrinsicParameters> intrinsics;  // dq / d(fx, fy, cx, cy, k1..k6)
  Eigen::MatrixXd jacobian;  // d(residual) / d(rvec, t), 2n x 6
  Matrix6d attitude_jacobian;  // A = dq / d(rvec, t)
};
StatusOr<RefinedSensitivity> LinearizeRefinedPose(const Intrinsics& camera,
                                                  const PlanarTarget& target,
                                                  const Pose& optimum);

// The pose covariance (q order) that an intrinsics covariance (12x12, order of camera.h)
// adds: S_I Cov_I S_I^T. Add it to PoseCovariance::quantities for the total.
StatusOr<Matrix6d> PropagateIntrinsicsCovariance(
    const Intrinsics& camera, const PlanarTarget& target, const Pose& optimum,
    const IntrinsicsCovariance& intrinsics_covariance);

}  // namespace p4pcal
