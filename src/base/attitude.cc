// SPDX-License-Identifier: Apache-2.0
#include "p4pcal/base/attitude.h"

#include <cmath>

namespace p4pcal {

Eigen::Matrix3d RotationFromAttitude(const Attitude& attitude) {
  return RotationFromAttitude(attitude.azimuth_rad, attitude.pitch_rad, attitude.roll_rad);
}

Attitude AttitudeFromRotation(const Eigen::Matrix3d& rotation, bool* near_gimbal_limit,
                              double gimbal_tolerance) {
  const Eigen::Vector3d angles = AttitudeAnglesFromRotation(rotation);
  if (near_gimbal_limit != nullptr) {
    // cos(pitch) = |(r3, r4)| for an orthonormal R.
    *near_gimbal_limit = std::hypot(rotation(1, 0), rotation(1, 1)) < gimbal_tolerance;
  }
  return {angles(0), angles(1), angles(2)};
}

Eigen::Vector3d RvecFromRotation(const Eigen::Matrix3d& rotation) {
  const Eigen::AngleAxisd angle_axis(rotation);
  return angle_axis.angle() * angle_axis.axis();
}

Eigen::Matrix3d RotationFromRvec(const Eigen::Vector3d& rvec) {
  const double angle = rvec.norm();
  if (angle == 0.0) return Eigen::Matrix3d::Identity();
  return Eigen::AngleAxisd(angle, rvec / angle).toRotationMatrix();
}

Eigen::Quaterniond QuaternionFromRotation(const Eigen::Matrix3d& rotation) {
  Eigen::Quaterniond q(rotation);
  q.normalize();
  if (q.w() < 0) q.coeffs() *= -1.0;  // canonical sign: w >= 0
  return q;
}

Eigen::Matrix3d RotationFromQuaternion(const Eigen::Quaterniond& quaternion) {
  return quaternion.normalized().toRotationMatrix();
}

}  // namespace p4pcal
