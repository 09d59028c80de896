// Private: the projection of one target point at a pose parameterised as (rvec, t), for
// scalars and Ceres Jets. The one place the refinement, its covariance and its sensitivities
// evaluate the camera model.
#pragma once

#include <array>
#include <string>
#include <utility>
#include <vector>

#include <ceres/ceres.h>
#include <ceres/rotation.h>
#include <Eigen/Core>

#include "p4pcal/attitude.h"
#include "p4pcal/camera.h"
#include "p4pcal/io.h"
#include "p4pcal/pose.h"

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
template <typename T, typename P = T>
bool ProjectWithRotation(const T* r, const T* t, const P* intrinsics, const T* target_xy, T* pixel) {
  T camera[3];
  for (int i = 0; i < 3; ++i) camera[i] = r[3 * i] * target_xy[0] + r[3 * i + 1] * target_xy[1] + t[i];
  if (!(camera[2] > T(0.0))) return false;
  const Eigen::Matrix<T, 2, 1> k(camera[0] / camera[2], camera[1] / camera[2]);
  const Eigen::Matrix<T, 2, 1> p = PixelFromNormalized<T, P>(intrinsics, k);
  pixel[0] = p(0);
  pixel[1] = p(1);
  return true;
}

// The rotation of a pose's rvec, row-major.
template <typename T>
void RotationOfPose(const T* pose, T* r) {
  ceres::AngleAxisToRotationMatrix(pose, ceres::RowMajorAdapter3x3(r));
}

// The intrinsics may be plain doubles (P = double) while the pose carries Jets.
template <typename T, typename P = T>
bool ProjectTargetPoint(const T* pose, const P* intrinsics, const T* target_xy, T* pixel) {
  T r[9];
  RotationOfPose(pose, r);
  return ProjectWithRotation<T, P>(r, pose + 3, intrinsics, target_xy, pixel);
}

// (rvec, t) of a pose.
inline std::array<double, kNumPoseParameters> PoseParameters(const Pose& pose) {
  const Eigen::Vector3d rvec = RvecFromRotation(pose.rotation);
  return {rvec(0), rvec(1), rvec(2), pose.translation_mm(0), pose.translation_mm(1),
          pose.translation_mm(2)};
}

// Whitened reprojection residual of one target point: (projection - pixel) / sigma.
struct ReprojectionResidual {
  ReprojectionResidual(const IntrinsicParameters& intrinsics, const Eigen::Vector2d& target_xy,
                       const Eigen::Vector2d& pixel, double sigma_px)
      : intrinsics(intrinsics), target_xy(target_xy), pixel(pixel), inverse_sigma(1.0 / sigma_px) {}

  template <typename T>
  bool operator()(const T* pose, T* residual) const {
    T r[9];
    RotationOfPose(pose, r);
    return WithRotation(r, pose + 3, residual);
  }

  // The same with the pose's rotation already computed (one rotation for many points).
  template <typename T>
  bool WithRotation(const T* r, const T* t, T* residual) const {
    const T xy[2] = {T(target_xy(0)), T(target_xy(1))};
    T projected[2];
    if (!ProjectWithRotation<T, double>(r, t, intrinsics.data(), xy, projected)) return false;
    residual[0] = (projected[0] - pixel(0)) * inverse_sigma;
    residual[1] = (projected[1] - pixel(1)) * inverse_sigma;
    return true;
  }

  IntrinsicParameters intrinsics;
  Eigen::Vector2d target_xy;
  Eigen::Vector2d pixel;
  double inverse_sigma;
};

// All points' residuals of one pose, with the per-point functors evaluated with Jets (one
// rotation matrix per evaluation). The Jacobian d residual / d(rvec, t) is written row-major
// (Ceres' CostFunction layout) or column-major (ceres::TinySolver's).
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
        for (int c = 0; c < kNumPoseParameters; ++c) {
          jacobian[row_major ? row * kNumPoseParameters + c : c * rows + row] = residual[axis].v(c);
        }
      }
    }
    return true;
  }

  std::vector<ReprojectionResidual>& points() { return points_; }

 private:
  std::vector<ReprojectionResidual> points_;
};

// The same as one Ceres residual block (for ceres::Problem and ceres::Covariance).
class AllPointsCost : public ceres::CostFunction {
 public:
  explicit AllPointsCost(AllPointsResiduals residuals) : residuals_(std::move(residuals)) {
    set_num_residuals(residuals_.size());
    mutable_parameter_block_sizes()->push_back(kNumPoseParameters);
  }
  bool Evaluate(double const* const* parameters, double* residuals,
                double** jacobians) const override {
    return residuals_.Evaluate(parameters[0], residuals,
                               jacobians == nullptr ? nullptr : jacobians[0], true);
  }

 private:
  AllPointsResiduals residuals_;
};

// The same for ceres::TinySolver, Ceres' dense Levenberg-Marquardt for small problems. A
// point behind the camera makes every residual huge, so the solver rejects that step.
struct TinyPoseFunction {
  using Scalar = double;
  enum { NUM_RESIDUALS = Eigen::Dynamic, NUM_PARAMETERS = kNumPoseParameters };
  const AllPointsResiduals* residuals;
  int NumResiduals() const { return residuals->size(); }
  bool operator()(const double* x, double* r, double* jacobian) const {
    if (residuals->Evaluate(x, r, jacobian, false)) return true;
    for (int i = 0; i < NumResiduals(); ++i) r[i] = 1e150;
    if (jacobian != nullptr) {
      for (int i = 0; i < NumResiduals() * kNumPoseParameters; ++i) jacobian[i] = 0.0;
    }
    return false;
  }
};

}  // namespace p4pcal::internal
