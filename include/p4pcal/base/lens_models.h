// SPDX-License-Identifier: Apache-2.0
// Wide-angle and fisheye lens models (issue 20), from a point in the camera frame to a pixel and
// from a pixel back to a bearing, each with its valid region:
//
//   kb4  Kannala-Brandt as OpenCV's cv::fisheye defines it, parameters (fx fy cx cy k1 k2 k3 k4):
//          theta = atan2(sqrt(X^2 + Y^2), Z)                 the angle off the optical axis
//          theta_d = theta (1 + k1 theta^2 + k2 theta^4 + k3 theta^6 + k4 theta^8)
//          pixel = (fx theta_d X / rho + cx, fy theta_d Y / rho + cy),  rho = sqrt(X^2 + Y^2)
//        Valid where theta_d grows with theta (from 0 up to the first turning point, at most pi):
//        beyond it two angles share a radius. OpenCV computes theta as atan(rho / Z), the same
//        for Z > 0; atan2 carries the model past 90 deg.
//   ds   double sphere (Usenko, Demmel and Cremers, 3DV 2018), parameters (fx fy cx cy xi alpha):
//          d1 = |x|, d2 = sqrt(X^2 + Y^2 + (xi d1 + Z)^2)
//          pixel = (fx X, fy Y) / (alpha d2 + (1 - alpha) (xi d1 + Z)) + (cx, cy)
//        Valid projection (the paper's eq. 43): Z > -w2 d1 with w1 = alpha / (1 - alpha) if
//        alpha <= 0.5 else (1 - alpha) / alpha, w2 = (w1 + xi) / sqrt(2 w1 xi + xi^2 + 1);
//        valid unprojection (eq. 46): r^2 <= 1 / (2 alpha - 1) when alpha > 0.5.
//
// Pixels follow camera.h's convention (integer coordinates are pixel centres, origin top-left).
// The projections are templated so that Ceres Jets pass through (points, parameters or both).
#pragma once

#include <cmath>

#include <Eigen/Core>

namespace p4pcal {

inline constexpr int kKb4Parameters = 8;  // fx fy cx cy k1 k2 k3 k4
inline constexpr int kDsParameters = 6;   // fx fy cx cy xi alpha

namespace internal {

// theta_d(theta) of kb4 and its derivative.
template <typename T, typename P>
T Kb4Radius(const P* p, const T& theta, T* derivative = nullptr) {
  const T t2 = theta * theta;
  const T poly = T(1.0) + t2 * (p[4] + t2 * (p[5] + t2 * (p[6] + t2 * p[7])));
  if (derivative) {
    *derivative = T(1.0) + t2 * (T(3.0) * p[4] + t2 * (T(5.0) * p[5] + t2 * (T(7.0) * p[6] + t2 * T(9.0) * p[7])));
  }
  return theta * poly;
}

}  // namespace internal

// The largest angle off the axis (rad) where kb4's theta_d still grows: the model's valid field
// is twice it. At most pi.
double Kb4MaxTheta(const double* parameters);

// kb4: false (pixel untouched) where the point is more than `max_theta` off the axis: the valid
// field, Kb4MaxTheta(p), computed once per set of parameters (it costs a scan; a projection, 40 ns).
template <typename T, typename P = T>
bool ProjectKb4(const P* p, const Eigen::Matrix<T, 3, 1>& x, double max_theta, Eigen::Matrix<T, 2, 1>* pixel) {
  using std::atan2;
  using std::sqrt;
  const T r2 = x(0) * x(0) + x(1) * x(1);
  // On the axis theta_d / rho -> 1 / Z (Z > 0): the limit keeps the derivatives finite there.
  if (r2 < T(1e-24) * (x(2) * x(2))) {
    if (!(x(2) > T(0.0))) return false;
    *pixel << p[0] * x(0) / x(2) + p[2], p[1] * x(1) / x(2) + p[3];
    return true;
  }
  const T rho = sqrt(r2);
  const T theta = atan2(rho, x(2));
  if (!(theta <= T(max_theta))) return false;
  const T scale = internal::Kb4Radius(p, theta) / rho;
  *pixel << p[0] * scale * x(0) + p[2], p[1] * scale * x(1) + p[3];
  return true;
}

// The unit bearing of `pixel` under kb4 (Newton on theta_d(theta), as OpenCV's undistortPoints);
// false where no angle within `max_theta` (Kb4MaxTheta(p): the valid field) gives its radius.
bool UnprojectKb4(const double* parameters, const Eigen::Vector2d& pixel, double max_theta, Eigen::Vector3d* bearing);

// ds: false (pixel untouched) outside the valid projection region.
template <typename T, typename P = T>
bool ProjectDs(const P* p, const Eigen::Matrix<T, 3, 1>& x, Eigen::Matrix<T, 2, 1>* pixel) {
  using std::sqrt;
  const P& xi = p[4];
  const P& alpha = p[5];
  const T d1 = sqrt(x.squaredNorm());
  const T zeta = xi * d1 + x(2);
  const T d2 = sqrt(x(0) * x(0) + x(1) * x(1) + zeta * zeta);
  const T w1 = alpha <= P(0.5) ? T(alpha / (P(1.0) - alpha)) : T((P(1.0) - alpha) / alpha);
  const T w2 = (w1 + xi) / sqrt(T(2.0) * w1 * xi + xi * xi + T(1.0));
  if (!(x(2) > -w2 * d1)) return false;
  const T denominator = alpha * d2 + (T(1.0) - alpha) * zeta;
  if (!(denominator > T(0.0))) return false;
  *pixel << p[0] * x(0) / denominator + p[2], p[1] * x(1) / denominator + p[3];
  return true;
}

// The unit bearing of `pixel` under ds (the paper's closed form, eq. 44-46); false outside the
// valid unprojection region.
bool UnprojectDs(const double* parameters, const Eigen::Vector2d& pixel, Eigen::Vector3d* bearing);

}  // namespace p4pcal
