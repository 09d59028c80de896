// SPDX-License-Identifier: Apache-2.0
// Private: the projection of one target point at a pose parameterised as (rvec, t), for
// scalars and Ceres Jets. The one place the refinement, its covariance and its sensitivities
// evaluate the camera model.
#pragma once

#include <array>
#include <cmath>
#include <limits>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include <ceres/ceres.h>
#include <ceres/rotation.h>
#include <Eigen/Core>

#include "p4pcal/base/attitude.h"
#include "p4pcal/base/camera.h"
#include "p4pcal/base/io.h"
#include "p4pcal/base/pose.h"

namespace p4pcal::internal {

// J^T J singular (a zero or, by rounding, negative smallest eigenvalue) or ill-conditioned.
inline std::string DegenerateMessage(double smallest_eigenvalue, double condition) {
  if (!(smallest_eigenvalue > 0)) return "degenerate geometry: J^T J is singular (the pose is not determined)";
  return "degenerate geometry: J^T J has condition number " + FormatNumber(condition, 6);
}

// Number of pose parameters: rvec (OpenCV Rodrigues vector of camera_from_target), t (mm).
inline constexpr int kNumPoseParameters = 6;

// Pixel of target point (X, Y, 0). Returns false when the point is not in front of the camera.
// Pixel of target point (X, Y, 0) seen with rotation `r` (row-major 3x3) and translation `t`.
// `spline`: a splined lens's knots (camera.h), else null.
template <typename T, typename P = T>
bool ProjectWithRotation(const T* r, const T* t, const P* intrinsics, LensModel lens, const T* target_xy, T* pixel,
                         const SplineSurface* spline = nullptr) {
  Eigen::Matrix<T, 3, 1> camera;
  for (int i = 0; i < 3; ++i) camera(i) = r[3 * i] * target_xy[0] + r[3 * i + 1] * target_xy[1] + t[i];
  Eigen::Matrix<T, 2, 1> p;
  if (!PixelFromCamera<T, P>(intrinsics, camera, lens, &p, M_PI, spline)) return false;
  pixel[0] = p(0);
  pixel[1] = p(1);
  return true;
}

// The rotation of a pose's rvec, row-major (for Jets: Ceres' Rodrigues formula).
template <typename T>
void RotationOfPose(const T* pose, T* r) {
  ceres::AngleAxisToRotationMatrix(pose, ceres::RowMajorAdapter3x3(r));
}

// With w = rvec, a = |w| and K = [w]x: exp(K) = I + (sin a / a) K + c1 K^2 and the left Jacobian
// of SO(3) J_l = I + c1 K + c2 K^2, c1 = (1 - cos a) / a^2, c2 = (a - sin a) / a^3, from one
// sine and cosine of a / 2 (1 - cos a = 2 sin^2(a / 2) without cancellation). Below a = 1e-2 the
// series to a^4 (the next terms are below 3e-18), where (a - sin a) / a^3 would lose digits.
struct RodriguesCoefficients {
  double sin_a_over_a, c1, c2;
};

inline RodriguesCoefficients RodriguesOf(const Eigen::Vector3d& w) {
  const double a2 = w.squaredNorm(), a = std::sqrt(a2);
  RodriguesCoefficients c;
  if (a < 1e-2) {
    c.c1 = 0.5 - a2 / 24.0 + a2 * a2 / 720.0;
    c.c2 = 1.0 / 6.0 - a2 / 120.0 + a2 * a2 / 5040.0;
    c.sin_a_over_a = 1.0 - a2 * c.c2;
  } else {
    const double half_sin = std::sin(0.5 * a), half_cos = std::cos(0.5 * a);
    const double sin_a = 2.0 * half_sin * half_cos;
    c.c1 = 2.0 * half_sin * half_sin / a2;
    c.c2 = (a - sin_a) / (a2 * a);
    c.sin_a_over_a = sin_a / a;
  }
  return c;
}

// exp([w]x) row-major from its coefficients: I + (sin a / a) K + c1 (w w^T - a^2 I).
inline void RotationFromRodrigues(const Eigen::Vector3d& w, const RodriguesCoefficients& c, double* r) {
  const double a2 = w.squaredNorm();
  const double s0 = c.sin_a_over_a * w(0), s1 = c.sin_a_over_a * w(1), s2 = c.sin_a_over_a * w(2);
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 3; ++j) r[3 * i + j] = c.c1 * w(i) * w(j) + (i == j ? 1.0 - c.c1 * a2 : 0.0);
  }
  r[1] -= s2, r[3] += s2;
  r[2] += s1, r[6] -= s1;
  r[5] -= s0, r[7] += s0;
}

// For doubles: RodriguesOf's, so that the rotation and its left Jacobian share one sincos and
// agree with each other to rounding.
inline void RotationOfPose(const double* pose, double* r) {
  const Eigen::Vector3d w(pose[0], pose[1], pose[2]);
  RotationFromRodrigues(w, RodriguesOf(w), r);
}

// The intrinsics may be plain doubles (P = double) while the pose carries Jets.
template <typename T, typename P = T>
bool ProjectTargetPoint(const T* pose, const P* intrinsics, LensModel lens, const T* target_xy, T* pixel,
                        const SplineSurface* spline = nullptr) {
  T r[9];
  RotationOfPose(pose, r);
  return ProjectWithRotation<T, P>(r, pose + 3, intrinsics, lens, target_xy, pixel, spline);
}

// The rotation of a pose's rvec with J_l, the left Jacobian of SO(3) at rvec:
// R(rvec + d) = exp([J_l d]x) R(rvec) to first order, so d(R X) / d rvec = -[R X]x J_l, with
// J_l = I + (1 - cos a) / a^2 [rvec]x + (a - sin a) / a^3 [rvec]x^2, a = |rvec|.
struct RotationWithJacobian {
  Eigen::Matrix3d rotation;       // R, as RotationOfPose gives it
  Eigen::Matrix3d left_jacobian;  // J_l
};

inline RotationWithJacobian RotationAndJacobianOfPose(const double* pose) {
  RotationWithJacobian r;
  const Eigen::Vector3d w(pose[0], pose[1], pose[2]);
  const RodriguesCoefficients c = RodriguesOf(w);
  double m[9];
  RotationFromRodrigues(w, c, m);
  r.rotation = Eigen::Map<const Eigen::Matrix<double, 3, 3, Eigen::RowMajor>>(m);
  Eigen::Matrix3d skew;
  skew << 0, -w(2), w(1), w(2), 0, -w(0), -w(1), w(0), 0;
  r.left_jacobian = Eigen::Matrix3d::Identity() + c.c1 * skew + c.c2 * skew * skew;
  return r;
}

// The normal equations of whitened residuals at a pose: J^T J, J^T r and r^T r / 2, J =
// d residual / d(rvec, t), accumulated point by point.
// Accumulate writes every field (left uninitialised here: the refinement's buffers are filled
// before they are read, and zeroing them was a twentieth of its loop).
struct NormalEquations {
  Matrix6d jtj;
  Vector6d jtr;
  double cost;
  double pixel_squared_error;  // sum |projection - pixel|^2, px^2 (not whitened)
};

// (rvec, t) of a pose.
inline std::array<double, kNumPoseParameters> PoseParameters(const Pose& pose) {
  const Eigen::Vector3d rvec = RvecFromRotation(pose.rotation);
  return {rvec(0), rvec(1), rvec(2), pose.translation_mm(0), pose.translation_mm(1),
          pose.translation_mm(2)};
}

// Whitened reprojection residual of one target point: (projection - pixel) / sigma.
struct ReprojectionResidual {
  ReprojectionResidual(const Intrinsics& camera, const Eigen::Vector2d& target_xy, const Eigen::Vector2d& pixel,
                       double sigma_px)
      : intrinsics(camera.Parameters()), lens(camera.lens), spline(camera.spline), target_xy(target_xy), pixel(pixel),
        inverse_sigma(1.0 / sigma_px) {}

  template <typename T>
  bool operator()(const T* pose, T* residual) const {
    T r[9];
    RotationOfPose(pose, r);
    return WithRotation(r, pose + 3, residual);
  }

  // The residual and its Jacobian with respect to (d, t) for a rotation perturbed on the left,
  // exp([d]x) R, at d = 0: analytic through the rotation and the perspective division, with the
  // lens model's 2 x 2 d pixel / d k by Ceres Jets on k alone. The Jacobian d residual / d(rvec, t)
  // is this one with its first three columns times J_l (WithJacobian).
  bool WithLocalJacobian(const Eigen::Matrix3d& rotation, const double* t, double* residual,
                         Eigen::Matrix<double, 2, kNumPoseParameters>* local) const {
    const Eigen::Vector3d rotated = rotation.col(0) * target_xy(0) + rotation.col(1) * target_xy(1);
    const Eigen::Vector3d camera = rotated + Eigen::Vector3d(t[0], t[1], t[2]);
    // a = d residual / d camera (2 x 3).
    Eigen::Matrix<double, 2, 3> a;
    Eigen::Vector2d projected;
    if (lens != LensModel::kBrownConrady) {
      // A fisheye lens sees points 90 deg and more off the axis: through the camera-frame point.
      using Jet3 = ceres::Jet<double, 3>;
      Eigen::Matrix<Jet3, 2, 1> p;
      if (!PixelFromCamera<Jet3, double>(intrinsics.data(),
                                         Eigen::Matrix<Jet3, 3, 1>(Jet3(camera(0), 0), Jet3(camera(1), 1), Jet3(camera(2), 2)),
                                         lens, &p, M_PI, spline.get())) {
        return false;
      }
      projected << p(0).a, p(1).a;
      a.row(0) = p(0).v.transpose() * inverse_sigma;
      a.row(1) = p(1).v.transpose() * inverse_sigma;
    } else {
      if (!(camera(2) > 0.0)) return false;
      const double inverse_z = 1.0 / camera(2);
      const Eigen::Vector2d k(camera(0) * inverse_z, camera(1) * inverse_z);
      Eigen::Matrix2d d_pixel_d_k;
      // All-zero coefficients are the pinhole.
      if (intrinsics[4] == 0.0 && intrinsics[5] == 0.0 && intrinsics[6] == 0.0 && intrinsics[7] == 0.0 &&
          intrinsics[8] == 0.0 && intrinsics[9] == 0.0 && intrinsics[10] == 0.0 && intrinsics[11] == 0.0) {
        projected << intrinsics[0] * k(0) + intrinsics[2], intrinsics[1] * k(1) + intrinsics[3];
        d_pixel_d_k << intrinsics[0], 0.0, 0.0, intrinsics[1];
      } else {
        using Jet2 = ceres::Jet<double, 2>;
        const Eigen::Matrix<Jet2, 2, 1> p = PixelFromNormalized<Jet2, double>(
            intrinsics.data(), Eigen::Matrix<Jet2, 2, 1>(Jet2(k(0), 0), Jet2(k(1), 1)), lens);
        projected << p(0).a, p(1).a;
        d_pixel_d_k.row(0) = p(0).v.transpose();
        d_pixel_d_k.row(1) = p(1).v.transpose();
      }
      // d k / d camera = [I_2 | -k] / z.
      a.leftCols<2>() = d_pixel_d_k * (inverse_z * inverse_sigma);
      a.col(2) = -a.leftCols<2>() * k;
    }
    residual[0] = (projected(0) - pixel(0)) * inverse_sigma;
    residual[1] = (projected(1) - pixel(1)) * inverse_sigma;
    // d camera / d t = I; d camera / d d = -[R X]x, so the rotation columns of each row are
    // -a_row [R X]x = (R X) x a_row.
    for (int row = 0; row < 2; ++row) {
      local->block<1, 3>(row, 0) = rotated.cross(a.row(row).transpose()).transpose();
    }
    local->rightCols<3>() = a;
    return true;
  }

  bool WithJacobian(const RotationWithJacobian& r, const double* t, double* residual,
                    Eigen::Matrix<double, 2, kNumPoseParameters>* jacobian) const {
    if (!WithLocalJacobian(r.rotation, t, residual, jacobian)) return false;
    jacobian->leftCols<3>() = jacobian->leftCols<3>() * r.left_jacobian;
    return true;
  }

  // The same with the pose's rotation already computed (one rotation for many points).
  template <typename T>
  bool WithRotation(const T* r, const T* t, T* residual) const {
    const T xy[2] = {T(target_xy(0)), T(target_xy(1))};
    T projected[2];
    if (!ProjectWithRotation<T, double>(r, t, intrinsics.data(), lens, xy, projected, spline.get())) return false;
    residual[0] = (projected[0] - pixel(0)) * inverse_sigma;
    residual[1] = (projected[1] - pixel(1)) * inverse_sigma;
    return true;
  }

  IntrinsicParameters intrinsics;
  LensModel lens;
  std::shared_ptr<const SplineSurface> spline;  // a splined lens's knots, else null
  Eigen::Vector2d target_xy;
  Eigen::Vector2d pixel;
  double inverse_sigma;
};

// All points' residuals of one pose (one rotation matrix per evaluation). The Jacobian
// d residual / d(rvec, t) is analytic (ReprojectionResidual::WithJacobian), or by Ceres Jets
// through the whole projection in EvaluateWithJets (the reference ceres::Covariance and the
// tests compare with). It is written row-major (Ceres' CostFunction layout) or column-major.
class AllPointsResiduals {
 public:
  explicit AllPointsResiduals(std::vector<ReprojectionResidual> points) : points_(std::move(points)) {}

  int size() const { return 2 * static_cast<int>(points_.size()); }

  // False when a point is not in front of the camera.
  bool Evaluate(const double* x, double* residuals, double* jacobian, bool row_major) const {
    if (jacobian == nullptr) {
      double r[9];
      RotationOfPose(x, r);
      for (size_t p = 0; p < points_.size(); ++p) {
        if (!points_[p].WithRotation(r, x + 3, residuals + 2 * p)) return false;
      }
      return true;
    }
    const RotationWithJacobian r = RotationAndJacobianOfPose(x);
    const int rows = size();
    Eigen::Matrix<double, 2, kNumPoseParameters> j;
    for (size_t p = 0; p < points_.size(); ++p) {
      if (!points_[p].WithJacobian(r, x + 3, residuals + 2 * p, &j)) return false;
      for (int axis = 0; axis < 2; ++axis) {
        const int row = 2 * static_cast<int>(p) + axis;
        for (int c = 0; c < kNumPoseParameters; ++c) {
          jacobian[row_major ? row * kNumPoseParameters + c : c * rows + row] = j(axis, c);
        }
      }
    }
    return true;
  }

  bool EvaluateWithJets(const double* x, double* residuals, double* jacobian, bool row_major) const {
    using Jet = ceres::Jet<double, kNumPoseParameters>;
    Jet pose[kNumPoseParameters];
    for (int i = 0; i < kNumPoseParameters; ++i) pose[i] = Jet(x[i], i);
    Jet r[9];
    RotationOfPose(pose, r);
    const int rows = size();
    for (size_t p = 0; p < points_.size(); ++p) {
      Jet residual[2];
      if (!points_[p].WithRotation(r, pose + 3, residual)) return false;
      for (int axis = 0; axis < 2; ++axis) {
        const int row = 2 * static_cast<int>(p) + axis;
        residuals[row] = residual[axis].a;
        if (jacobian == nullptr) continue;
        for (int c = 0; c < kNumPoseParameters; ++c) {
          jacobian[row_major ? row * kNumPoseParameters + c : c * rows + row] = residual[axis].v(c);
        }
      }
    }
    return true;
  }

  // J^T J, J^T r and the cost at x, without storing J; false when a point is not in front of
  // the camera. Accumulated for the left-perturbation Jacobian L (upper triangle, by hand: for
  // these fixed sizes Eigen's product kernels cost more than the arithmetic), then J = L D with
  // D = diag(J_l, I) applied once: J^T J = D^T (L^T L) D, J^T r = D^T L^T r.
  bool Accumulate(const double* x, NormalEquations* normal) const {
    const RotationWithJacobian r = RotationAndJacobianOfPose(x);
    Matrix6d m = Matrix6d::Zero();
    Vector6d v = Vector6d::Zero();
    double cost = 0.0, pixel_squared_error = 0.0;
    Eigen::Matrix<double, 2, kNumPoseParameters> l;
    double residual[2];
    for (const ReprojectionResidual& point : points_) {
      if (!point.WithLocalJacobian(r.rotation, x + 3, residual, &l)) return false;
      for (int j = 0; j < kNumPoseParameters; ++j) {
        for (int i = 0; i <= j; ++i) m(i, j) += l(0, i) * l(0, j) + l(1, i) * l(1, j);
        v(j) += l(0, j) * residual[0] + l(1, j) * residual[1];
      }
      const double whitened = residual[0] * residual[0] + residual[1] * residual[1];
      cost += 0.5 * whitened;
      pixel_squared_error += whitened / (point.inverse_sigma * point.inverse_sigma);
    }
    m.triangularView<Eigen::StrictlyLower>() = m.transpose();
    const Eigen::Matrix3d& jl = r.left_jacobian;
    normal->jtj.topLeftCorner<3, 3>() = jl.transpose() * m.topLeftCorner<3, 3>() * jl;
    normal->jtj.topRightCorner<3, 3>() = jl.transpose() * m.topRightCorner<3, 3>();
    normal->jtj.bottomLeftCorner<3, 3>() = normal->jtj.topRightCorner<3, 3>().transpose();
    normal->jtj.bottomRightCorner<3, 3>() = m.bottomRightCorner<3, 3>();
    normal->jtr.head<3>() = jl.transpose() * v.head<3>();
    normal->jtr.tail<3>() = v.tail<3>();
    normal->cost = cost;
    normal->pixel_squared_error = pixel_squared_error;
    return true;
  }

  // The cost at x; infinite when a point is not in front of the camera.
  double Cost(const double* x) const {
    double r[9];
    RotationOfPose(x, r);
    return CostWithRotation(r, x + 3);
  }

  // The same at rotation `r` (row-major) and translation `t`.
  double CostWithRotation(const double* r, const double* t) const {
    double cost = 0.0;
    for (const ReprojectionResidual& point : points_) {
      double residual[2];
      if (!point.WithRotation(r, t, residual)) return std::numeric_limits<double>::infinity();
      cost += 0.5 * (residual[0] * residual[0] + residual[1] * residual[1]);
    }
    return cost;
  }

  // sum |projection - pixel|^2 (px^2, not whitened) at x; infinite when a point is not in front of
  // the camera, with *behind (when not null) its index, else -1.
  double PixelSquaredError(const double* x, int* behind = nullptr) const {
    double r[9];
    RotationOfPose(x, r);
    double ssr = 0.0;
    if (behind != nullptr) *behind = -1;
    for (size_t p = 0; p < points_.size(); ++p) {
      double residual[2];
      if (!points_[p].WithRotation(r, x + 3, residual)) {
        if (behind != nullptr) *behind = static_cast<int>(p);
        return std::numeric_limits<double>::infinity();
      }
      const double sigma = 1.0 / points_[p].inverse_sigma;
      ssr += (residual[0] * residual[0] + residual[1] * residual[1]) * sigma * sigma;
    }
    return ssr;
  }

  std::vector<ReprojectionResidual>& points() { return points_; }
  const std::vector<ReprojectionResidual>& points() const { return points_; }

 private:
  std::vector<ReprojectionResidual> points_;
};

// The same as one Ceres residual block with the Jacobian by Jets (for ceres::Covariance, the
// reference the analytic covariance is tested against).
class AllPointsCost : public ceres::CostFunction {
 public:
  explicit AllPointsCost(AllPointsResiduals residuals) : residuals_(std::move(residuals)) {
    set_num_residuals(residuals_.size());
    mutable_parameter_block_sizes()->push_back(kNumPoseParameters);
  }
  bool Evaluate(double const* const* parameters, double* residuals,
                double** jacobians) const override {
    return residuals_.EvaluateWithJets(parameters[0], residuals,
                                       jacobians == nullptr ? nullptr : jacobians[0], true);
  }

 private:
  AllPointsResiduals residuals_;
};

}  // namespace p4pcal::internal
