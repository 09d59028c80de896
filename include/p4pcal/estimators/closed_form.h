// SPDX-License-Identifier: Apache-2.0
// The seed's closed-form P4P (eq. 7-11), generalised to n >= 4 coplanar points.
//
// With target points (X_i, Y_i, 0) and normalized image coordinates k_i (seed eq. 2), the
// projection k = (R x + t) / (r6 X + r7 Y + Tz) is linear in
//   h = (r0, r1, r3, r4, r6, r7, Tx, Ty) / Tz                       (seed eq. 7-8):
//   X r0' + Y r1' - k_x X r6' - k_x Y r7' + Tx' = k_x
//   X r3' + Y r4' - k_y X r6' - k_y Y r7' + Ty' = k_y
// Solved by linear least squares after Hartley normalisation of both point sets (target
// points centred on their centroid and scaled to mean distance sqrt(2), likewise the k_i), so
// it stays well conditioned for thousands of points: the 8 x 8 normal equations, accumulated
// without allocation (column-pivoted QR of the 2n x 8 system when they are ill-conditioned);
// for 4 points it is the exact solution of eq. 8-9. The scale 1/Tz comes from the unit norm of the first two rotation columns (their
// geometric mean, so |r5| <= 1 always), the third column is their cross product (eq. 10).
//
//  - kPaper: R is that matrix as solved (not exactly orthonormal); azimuth from eq. 11.
//  - kNearestRotation (`closed_form`): R is the rotation nearest to it (polar factor).
#pragma once

#include <vector>

#include <Eigen/Core>

#include "p4pcal/base/error.h"
#include "p4pcal/base/pose.h"

namespace p4pcal {

struct PlanarTarget;

enum class ClosedFormVariant { kPaper, kNearestRotation };

struct ClosedFormOptions {
  // Largest accepted condition number of the normalised linear system; above it the geometry
  // is reported as degenerate (coincident or collinear image points, a target seen edge-on).
  double max_condition_number = 1e8;
  // Target points closer than this fraction of the target's extent count as duplicates, and a
  // target whose second principal extent is below it as collinear.
  double min_relative_separation = 1e-6;
  // The caller has checked the target with CheckTargetGeometry (at this min_relative_separation),
  // once for a batch over one target (Monte Carlo trials, many views): the per-call check of its
  // points is skipped. The image points are still checked.
  bool target_checked = false;

  Status Validate() const;
};

struct ClosedFormSolution {
  Pose camera_from_target;         // for kPaper the rotation is not exactly orthonormal (above)
  // cond(A) of the normalised 2n x 8 system of eq. 8, estimated from below: sqrt(max / min) of
  // the pivots of its normal equations' block LDL^T (about 0.4-0.6 of the SVD's value, which it
  // follows linearly into degeneracy), or |R_00 / R_77| of a pivoted QR above 1e4.
  double condition_number = 0.0;
};

// Solves camera_from_target from the undistorted normalized image coordinates of the target
// points (same order as target.points_mm). Errors name the problem: fewer than 4 points,
// counts that differ, non-finite values, duplicate or collinear target points, a degenerate
// system (with its condition number), a point behind the camera.
StatusOr<ClosedFormSolution> SolveClosedForm(ClosedFormVariant variant,
                                             const PlanarTarget& target,
                                             const std::vector<Eigen::Vector2d>& normalized,
                                             const ClosedFormOptions& options = {});

// The closed form's dq / d(k_x1, k_y1, k_x2, ...) of the undistorted normalized coordinates,
// q = (azimuth, pitch, roll, tx, ty, tz): 6 x 2n, by the implicit-function theorem on eq. 8
// (sensitivity.h). Inputs must be valid for SolveClosedForm. The coordinates may be of a frame
// turned from the camera's (a fisheye's virtual pinhole, estimator.cc): q is then of the pose
// camera_from_frame * (the solution), the camera's.
Matrix6Xd ClosedFormSensitivity(ClosedFormVariant variant, const PlanarTarget& target,
                                const std::vector<Eigen::Vector2d>& normalized,
                                const Eigen::Matrix3d& camera_from_frame = Eigen::Matrix3d::Identity());

}  // namespace p4pcal
