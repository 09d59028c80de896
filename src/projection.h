// Private: the projection of one target point at a pose parameterised as (rvec, t), for
// scalars and Ceres Jets. The one place the refinement, its covariance and its sensitivities
// evaluate the camera model.
#pragma once

#include <array>

#include <ceres/rotation.h>
#include <Eigen/Core>

#include "p4pcal/attitude.h"
#include "p4pcal/camera.h"
#include "p4pcal/pose.h"

namespace p4pcal::internal {

// Number of pose parameters: rvec (OpenCV Rodrigues vector of camera_from_target), t (mm).
inline constexpr int kNumPoseParameters = 6;

// Pixel of target point (X, Y, 0). Returns false when the point is not in front of the camera.
template <typename T>
bool ProjectTargetPoint(const T* pose, const T* intrinsics, const T* target_xy, T* pixel) {
  const T point[3] = {target_xy[0], target_xy[1], T(0.0)};
  T camera[3];
  ceres::AngleAxisRotatePoint(pose, point, camera);
  for (int i = 0; i < 3; ++i) camera[i] += pose[3 + i];
  if (!(camera[2] > T(0.0))) return false;
  const Eigen::Matrix<T, 2, 1> k(camera[0] / camera[2], camera[1] / camera[2]);
  const Eigen::Matrix<T, 2, 1> p = PixelFromNormalized(intrinsics, k);
  pixel[0] = p(0);
  pixel[1] = p(1);
  return true;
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
    T k[kNumIntrinsicParameters];
    for (int i = 0; i < kNumIntrinsicParameters; ++i) k[i] = T(intrinsics[i]);
    const T xy[2] = {T(target_xy(0)), T(target_xy(1))};
    T projected[2];
    if (!ProjectTargetPoint(pose, k, xy, projected)) return false;
    residual[0] = (projected[0] - pixel(0)) * inverse_sigma;
    residual[1] = (projected[1] - pixel(1)) * inverse_sigma;
    return true;
  }

  IntrinsicParameters intrinsics;
  Eigen::Vector2d target_xy;
  Eigen::Vector2d pixel;
  double inverse_sigma;
};

}  // namespace p4pcal::internal
