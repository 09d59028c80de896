// SPDX-License-Identifier: Apache-2.0
// The pose of a target in the camera frame, `camera_from_target` (seed eq. 3):
//   x_camera = R * x_target + t      (t in the target's length unit, mm by convention)
#pragma once

#include <vector>

#include <Eigen/Core>

#include "p4pcal/base/attitude.h"
#include "p4pcal/base/error.h"

namespace p4pcal {

struct Intrinsics;
struct PlanarTarget;

// Pose quantities q = (azimuth, pitch, roll [rad], tx, ty, tz [mm]) and their matrices.
using Vector6d = Eigen::Matrix<double, 6, 1>;
using Matrix6d = Eigen::Matrix<double, 6, 6>;
using Matrix6Xd = Eigen::Matrix<double, 6, Eigen::Dynamic>;

struct Pose {
  Eigen::Matrix3d rotation = Eigen::Matrix3d::Identity();
  Eigen::Vector3d translation_mm = Eigen::Vector3d::Zero();

  static Pose FromAttitude(const Attitude& attitude, const Eigen::Vector3d& translation_mm) {
    return {RotationFromAttitude(attitude), translation_mm};
  }
  Eigen::Vector3d Apply(const Eigen::Vector3d& x_target) const {
    return rotation * x_target + translation_mm;
  }
  Attitude attitude() const { return AttitudeFromRotation(rotation); }

  // A rotation (finite, R^T R = I and det R = 1 within kRotationTolerance) and a finite
  // translation; the error says which fails. Every public function that takes a Pose checks it.
  Status Validate() const;
};
// How far R^T R may be from I (largest element) and det R from 1: a rotation written with 7
// significant digits passes, a scaled or sheared matrix does not.
inline constexpr double kRotationTolerance = 1e-6;

// The functions below project through a camera (src/base/projection.cc, beside the projection
// they share).

// Pixels of the target points seen at `camera_from_target` through the full camera model.
// Fails, naming the point, when a point is not in front of the camera.
StatusOr<std::vector<Eigen::Vector2d>> ProjectTarget(const Intrinsics& camera,
                                                     const Pose& camera_from_target,
                                                     const PlanarTarget& target);

// A = d(azimuth, pitch, roll, tx, ty, tz) / d(rvec, t) at a pose (rvec its angle-axis vector):
// Cov(q) = A Cov(rvec, t) A^T. Differentiated by Jets through the attitude extraction.
Matrix6d PoseQuantitiesJacobian(const Pose& camera_from_target);

// Normalized coordinates k (seed eq. 2) of the target points at `camera_from_target`.
StatusOr<std::vector<Eigen::Vector2d>> NormalizedTargetImage(const Pose& camera_from_target,
                                                            const PlanarTarget& target);

// Undistorted normalized coordinates of observed pixels; fails naming the point.
StatusOr<std::vector<Eigen::Vector2d>> NormalizedFromPixels(
    const Intrinsics& camera, const std::vector<Eigen::Vector2d>& pixels);

}  // namespace p4pcal
