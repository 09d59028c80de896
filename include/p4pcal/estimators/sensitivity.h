// SPDX-License-Identifier: Apache-2.0
// How an estimated pose responds, to first order, to its inputs: the observed pixels, the target
// points and the intrinsics, for every estimator. The budget (seed eq. 12-22), the closed
// forms' covariance S Sigma S^T and the intrinsics' share of a pose's covariance all use it.
// Every function here costs O(n) in the number of points n.
//
//  - Closed forms: the 8 unknowns g of seed eq. 8 solve the normal equations N g = A^T b, so by
//    the implicit-function theorem dg/dk = -N^-1 d(A^T (A g - b))/dk, one 8-vector per
//    coordinate, and dq/dk = dPhi/dg dg/dk with Phi the map from g to q (scale, eq. 10, nearest
//    rotation, attitude extraction) differentiated by Jets.
//  - Refined: the optimum of the reprojection error, with J = d residual / d(rvec, t) and
//    G = (J^T J)^-1 J^T, moves by dq = A G dx for a change dx of the observations, by
//    dq = -A G J_X dX for target points and dq = -A G J_I dI for intrinsics (A = dq / d(rvec, t)).
#pragma once

#include <vector>

#include <Eigen/Core>

#include "p4pcal/base/camera.h"
#include "p4pcal/base/error.h"
#include "p4pcal/base/pose.h"
#include "p4pcal/base/target.h"
#include "p4pcal/estimators/closed_form.h"

namespace p4pcal {

// The closed form's d(azimuth, pitch, roll, tx, ty, tz) / d(x_1, y_1, x_2, y_2, ...) of the
// observed pixels, through the undistortion (dk/dx = (dx/dk)^-1 per point): 6 x 2n. Of the
// estimate EstimatePose makes: in its frame (a fisheye's points as bearings in a virtual pinhole
// looking along their mean direction, estimator.h). The estimator-level dispatch over both kinds
// is PoseSensitivity (estimator.h).
StatusOr<Matrix6Xd> ClosedFormPixelSensitivity(ClosedFormVariant variant, const Intrinsics& camera,
                                               const PlanarTarget& target,
                                               const std::vector<Eigen::Vector2d>& pixels);

// The linearisation of the refined estimator at `optimum`.
struct RefinedSensitivity {
  Matrix6Xd pixels;         // dq / d(x1, y1, ..., xn, yn)
  Matrix6Xd target_points;  // dq / d(X1, Y1, ..., Xn, Yn)  (exact)
  Eigen::Matrix<double, 6, kNumIntrinsicParameters> intrinsics;  // dq / d(intrinsics, camera.h order)
  Eigen::MatrixXd jacobian;     // d(residual) / d(rvec, t), 2n x 6
  Matrix6d attitude_jacobian;   // A = dq / d(rvec, t)
};
StatusOr<RefinedSensitivity> LinearizeRefinedPose(const Intrinsics& camera, const PlanarTarget& target,
                                                  const Pose& optimum);

}  // namespace p4pcal
