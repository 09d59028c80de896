// SPDX-License-Identifier: Apache-2.0
// The seed's attitude angles and every conversion between rotation representations. This is
// the one place rotations change representation (see docs/conventions.md).
//
// Seed eq. 3-4: x_camera = R x_target + t with R = R_Y(roll) R_X(pitch) R_Z(azimuth) and
//   R_X(a) = [1 0 0; 0 cos a  sin a; 0 -sin a cos a]
//   R_Y(a) = [cos a 0 sin a; 0 1 0; -sin a 0 cos a]
//   R_Z(a) = [cos a sin a 0; -sin a cos a 0; 0 0 1]
// (note the sign pattern: R_X and R_Z as printed, not the usual active rotations).
// With r0..r8 the elements of R in row-major order:
//   azimuth = atan2(-r3, r4), pitch = asin(r5), roll = atan2(r2, r8).
#pragma once

#include <type_traits>

#include <cmath>

#include <Eigen/Core>
#include <Eigen/Geometry>

namespace p4pcal {

constexpr double kPi = 3.14159265358979323846;
constexpr double DegFromRad(double rad) { return rad * (180.0 / kPi); }
constexpr double RadFromDeg(double deg) { return deg * (kPi / 180.0); }

// Angles in radians.
struct Attitude {
  double azimuth_rad = 0.0;  // A_Z, about the target's Z axis, applied first
  double pitch_rad = 0.0;    // A_X, about X, applied second
  double roll_rad = 0.0;     // A_Y, about Y, applied last

  static Attitude FromDegrees(double azimuth_deg, double pitch_deg, double roll_deg) {
    return {RadFromDeg(azimuth_deg), RadFromDeg(pitch_deg), RadFromDeg(roll_deg)};
  }
  // (azimuth, pitch, roll) in radians: the order of every attitude vector and covariance.
  Eigen::Vector3d Vector() const { return {azimuth_rad, pitch_rad, roll_rad}; }
};

// R = R_Y(roll) R_X(pitch) R_Z(azimuth), templated for automatic differentiation.
template <typename T>
Eigen::Matrix<T, 3, 3> RotationFromAttitude(const T& azimuth, const T& pitch, const T& roll) {
  using std::cos;
  using std::sin;
  const T cz = cos(azimuth), sz = sin(azimuth);
  const T cx = cos(pitch), sx = sin(pitch);
  const T cy = cos(roll), sy = sin(roll);
  Eigen::Matrix<T, 3, 3> r;
  r << cy * cz + sy * sx * sz, cy * sz - sy * sx * cz, sy * cx,  //
      -cx * sz, cx * cz, sx,                                      //
      -sy * cz + cy * sx * sz, -sy * sz - cy * sx * cz, cy * cx;
  return r;
}
Eigen::Matrix3d RotationFromAttitude(const Attitude& attitude);

// (azimuth, pitch, roll) of a rotation matrix, from its elements as above. For a matrix that
// is not exactly orthonormal (the seed's `paper` estimator) the same element formulas apply;
// r5 is clamped to [-1, 1].
template <typename T>
Eigen::Matrix<T, 3, 1> AttitudeAnglesFromRotation(const Eigen::Matrix<T, 3, 3>& r) {
  using std::asin;
  using std::atan2;
  T r5 = r(1, 2);
  if (r5 > T(1.0)) r5 = T(1.0);
  if (r5 < T(-1.0)) r5 = T(-1.0);
  return Eigen::Matrix<T, 3, 1>(atan2(-r(1, 0), r(1, 1)), asin(r5), atan2(r(0, 2), r(2, 2)));
}

// The attitude of `rotation`. Near the gimbal limit |pitch| -> 90 deg azimuth and roll are no
// longer separately defined; `near_gimbal_limit` (if given) is set when cos(pitch) is below
// `gimbal_tolerance` (default 1e-6, i.e. within about 0.2 arc-seconds of 90 deg).
Attitude AttitudeFromRotation(const Eigen::Matrix3d& rotation, bool* near_gimbal_limit = nullptr,
                              double gimbal_tolerance = 1e-6);

// OpenCV's Rodrigues vector: axis * angle (rad) of the same rotation matrix.
Eigen::Vector3d RvecFromRotation(const Eigen::Matrix3d& rotation);
Eigen::Matrix3d RotationFromRvec(const Eigen::Vector3d& rvec);

Eigen::Quaterniond QuaternionFromRotation(const Eigen::Matrix3d& rotation);
Eigen::Matrix3d RotationFromQuaternion(const Eigen::Quaterniond& quaternion);

// The double value of a scalar or of a Ceres Jet (used for convergence tests on Jets).
inline double ScalarPart(double x) { return x; }
template <typename Jet>
auto ScalarPart(const Jet& x) -> decltype(x.a) {
  return x.a;
}

// The rotation matrix nearest `m` in the Frobenius norm with det = +1 (polar factor), by
// Higham's Newton iteration X <- (X + X^-T) / 2 so that Ceres Jets pass through. `m` must have
// a positive determinant (the iteration then converges to U V^T of its SVD).
template <typename T>
Eigen::Matrix<T, 3, 3> NearestRotation(const Eigen::Matrix<T, 3, 3>& m) {
  Eigen::Matrix<T, 3, 3> x = m;
  int extra = 0;
  for (int iteration = 0; iteration < 60 && extra < 3; ++iteration) {
    // Inverse transpose through the cofactor matrix: X^-T = cof(X) / det(X).
    Eigen::Matrix<T, 3, 3> cofactor;
    cofactor.col(0) = x.col(1).cross(x.col(2));
    cofactor.col(1) = x.col(2).cross(x.col(0));
    cofactor.col(2) = x.col(0).cross(x.col(1));
    const T det = x.col(0).dot(cofactor.col(0));
    const Eigen::Matrix<T, 3, 3> next = T(0.5) * (x + cofactor / det);
    double change = 0.0;
    for (int i = 0; i < 9; ++i) {
      const double d = ScalarPart(next(i) - x(i));
      change += d * d;
    }
    x = next;
    // Quadratic convergence: once the value has converged, a few more steps converge the
    // derivative parts of a Jet as well (a double has none: the next step would repeat it).
    if (change < 1e-30) ++extra;
    if (extra > 0 && std::is_same_v<T, double>) break;
  }
  return x;
}

}  // namespace p4pcal
