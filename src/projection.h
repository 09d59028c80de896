// Private: the projection of one target point at a pose parameterised as (rvec, t), for
// scalars and Ceres Jets. The one place the refinement, its covariance and its sensitivities
// evaluate the camera model.
#pragma once

#include <ceres/rotation.h>
#include <Eigen/Core>

#include "p4pcal/camera.h"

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

}  // namespace p4pcal::internal
