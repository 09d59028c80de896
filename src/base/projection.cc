// SPDX-License-Identifier: Apache-2.0
// pose.h's functions that project a target through a camera, beside the projection they share
// (projection.h).
#include "base/projection.h"

#include <cmath>
#include <string>

#include "p4pcal/base/camera.h"
#include "p4pcal/base/io.h"
#include "p4pcal/base/pose.h"
#include "p4pcal/base/target.h"

namespace p4pcal {

namespace {

// The normalised image of every target point, each passed through `map` into one vector; the
// error names the first point not in front of the camera.
template <typename Map>
StatusOr<std::vector<Eigen::Vector2d>> MapTargetImage(const Pose& camera_from_target, const PlanarTarget& target,
                                                      Map map) {
  if (Status s = camera_from_target.Validate(); !s.ok()) return s;
  std::vector<Eigen::Vector2d> image;
  image.reserve(target.points_mm.size());
  for (int i = 0; i < target.size(); ++i) {
    const Eigen::Vector2d& p = target.points_mm[i];
    const Eigen::Vector3d x_camera = camera_from_target.Apply({p(0), p(1), 0.0});
    if (!(x_camera(2) > 0.0)) {
      return Status::Error("target point " + std::to_string(i + 1) +
                           " is not in front of the camera (Z_c = " + FormatNumber(x_camera(2), 6) +
                           " mm)");
    }
    image.push_back(map(Eigen::Vector2d(x_camera.head<2>() / x_camera(2))));
  }
  return image;
}

}  // namespace


StatusOr<std::vector<Eigen::Vector2d>> NormalizedTargetImage(const Pose& camera_from_target,
                                                            const PlanarTarget& target) {
  return MapTargetImage(camera_from_target, target, [](const Eigen::Vector2d& k) { return k; });
}

StatusOr<std::vector<Eigen::Vector2d>> ProjectTarget(const Intrinsics& camera,
                                                     const Pose& camera_from_target,
                                                     const PlanarTarget& target) {
  if (camera.lens != LensModel::kBrownConrady) {  // a fisheye images points 90 deg and more off the axis
    if (Status s = camera_from_target.Validate(); !s.ok()) return s;
    std::vector<Eigen::Vector2d> image(target.points_mm.size());
    const CameraProjection projection(camera);
    for (int i = 0; i < target.size(); ++i) {
      const Eigen::Vector3d x = camera_from_target.Apply({target.points_mm[i](0), target.points_mm[i](1), 0.0});
      if (!projection.Project(x, &image[i])) {
        const double theta = std::atan2(x.head<2>().norm(), x(2)) * 180 / M_PI;
        return Status::Error("target point " + std::to_string(i + 1) + " is outside the " + LensModelName(camera.lens) +
                             " model's field (" + FormatNumber(theta, 4) + " deg off the axis)");
      }
    }
    return image;
  }
  return MapTargetImage(camera_from_target, target,
                        [&camera](const Eigen::Vector2d& k) { return PixelFromNormalized(camera, k); });
}

StatusOr<std::vector<Eigen::Vector2d>> NormalizedFromPixels(
    const Intrinsics& camera, const std::vector<Eigen::Vector2d>& pixels) {
  std::vector<Eigen::Vector2d> normalized;
  normalized.reserve(pixels.size());
  for (size_t i = 0; i < pixels.size(); ++i) {
    StatusOr<Eigen::Vector2d> k = NormalizedFromPixel(camera, pixels[i]);
    if (!k.ok()) return k.status().WithContext("image point " + std::to_string(i + 1));
    normalized.push_back(*k);
  }
  return normalized;
}

Matrix6d PoseQuantitiesJacobian(const Pose& camera_from_target) {
  constexpr int kPose = internal::kNumPoseParameters;
  using Jet = ceres::Jet<double, kPose>;
  const std::array<double, kPose> x = internal::PoseParameters(camera_from_target);
  Jet rvec[3];
  for (int i = 0; i < 3; ++i) rvec[i] = Jet(x[i], i);
  Eigen::Matrix<Jet, 3, 3, Eigen::RowMajor> r;
  ceres::AngleAxisToRotationMatrix(rvec, ceres::RowMajorAdapter3x3(r.data()));
  const Eigen::Matrix<Jet, 3, 1> angles = AttitudeAnglesFromRotation(Eigen::Matrix<Jet, 3, 3>(r));
  Matrix6d a = Matrix6d::Zero();
  for (int q = 0; q < 3; ++q) a.row(q) = angles(q).v.transpose();
  a.block<3, 3>(3, 3).setIdentity();  // the translation is its own quantity
  return a;
}

}  // namespace p4pcal
