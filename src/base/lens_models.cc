// SPDX-License-Identifier: Apache-2.0
#include "p4pcal/base/lens_models.h"

#include <algorithm>
#include <cmath>

#include "p4pcal/base/attitude.h"  // kPi

namespace p4pcal {

double Kb4MaxTheta(const double* p) {
  // The first turning point of theta_d: scanned in 2048 steps over (0, pi], then bisected.
  constexpr int kSteps = 2048;
  double previous = 0.0;
  for (int i = 1; i <= kSteps; ++i) {
    const double theta = kPi * i / kSteps;
    double slope = 0.0;
    internal::Kb4Radius(p, theta, &slope);
    if (!(slope > 0.0)) {
      double lo = previous, hi = theta;
      for (int k = 0; k < 60; ++k) {
        const double mid = 0.5 * (lo + hi);
        internal::Kb4Radius(p, mid, &slope);
        (slope > 0.0 ? lo : hi) = mid;
      }
      return lo;
    }
    previous = theta;
  }
  return kPi;
}

bool UnprojectKb4(const double* p, const Eigen::Vector2d& pixel, double max_theta, Eigen::Vector3d* bearing) {
  const Eigen::Vector2d m((pixel(0) - p[2]) / p[0], (pixel(1) - p[3]) / p[1]);
  const double theta_d = m.norm();
  if (!std::isfinite(theta_d)) return false;
  if (theta_d < 1e-15) {
    *bearing = Eigen::Vector3d(m(0), m(1), 1.0).normalized();
    return true;
  }
  if (theta_d > internal::Kb4Radius(p, max_theta)) return false;  // beyond the valid field's rim
  // Newton from theta = theta_d (no distortion); theta_d is increasing on [0, max_theta], so the
  // root is unique there. 1e-15 rad is far below any pixel (1e-12 px at f = 1000 px).
  double theta = std::min(theta_d, max_theta);
  for (int i = 0; i < 50; ++i) {
    double slope = 0.0;
    const double step = (internal::Kb4Radius(p, theta, &slope) - theta_d) / slope;
    theta = std::clamp(theta - step, 0.0, max_theta);
    if (std::abs(step) < 1e-15) break;
  }
  if (!(std::abs(internal::Kb4Radius(p, theta) - theta_d) <= 1e-12 * (1.0 + theta_d))) return false;
  const double s = std::sin(theta) / theta_d;
  *bearing = Eigen::Vector3d(s * m(0), s * m(1), std::cos(theta));
  return true;
}

bool UnprojectDs(const double* p, const Eigen::Vector2d& pixel, Eigen::Vector3d* bearing) {
  const double xi = p[4], alpha = p[5];
  const double mx = (pixel(0) - p[2]) / p[0], my = (pixel(1) - p[3]) / p[1];
  const double r2 = mx * mx + my * my;
  if (!std::isfinite(r2)) return false;
  if (alpha > 0.5 && r2 > 1.0 / (2.0 * alpha - 1.0)) return false;  // eq. 46
  const double root = 1.0 - (2.0 * alpha - 1.0) * r2;
  if (!(root >= 0.0)) return false;
  const double mz = (1.0 - alpha * alpha * r2) / (alpha * std::sqrt(root) + 1.0 - alpha);  // eq. 45
  const double under = mz * mz + (1.0 - xi * xi) * r2;
  if (!(under >= 0.0) || !(mz * mz + r2 > 0.0)) return false;
  const double k = (mz * xi + std::sqrt(under)) / (mz * mz + r2);  // eq. 44
  const Eigen::Vector3d b(k * mx, k * my, k * mz - xi);
  if (!b.allFinite() || b.norm() == 0.0) return false;
  *bearing = b.normalized();
  return true;
}

}  // namespace p4pcal
