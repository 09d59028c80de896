// SPDX-License-Identifier: Apache-2.0
#include "estimators/closed_form_frame.h"

#include <cmath>
#include <string>
#include <utility>

#include <ceres/jet.h>
#include <Eigen/Geometry>

namespace p4pcal::internal {

StatusOr<ClosedFormFrame> ClosedFormFrameOf(const Intrinsics& camera, const std::vector<Eigen::Vector2d>& pixels) {
  ClosedFormFrame frame;
  if (camera.lens == LensModel::kBrownConrady) {
    StatusOr<std::vector<Eigen::Vector2d>> normalized = NormalizedFromPixels(camera, pixels);
    if (!normalized.ok()) return normalized.status();
    frame.normalized = std::move(*normalized);
    return frame;
  }
  std::vector<Eigen::Vector3d> bearings;
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();
  const CameraProjection projection(camera);
  for (size_t i = 0; i < pixels.size(); ++i) {
    StatusOr<Eigen::Vector3d> b = projection.Bearing(pixels[i]);
    if (!b.ok()) return b.status().WithContext("image point " + std::to_string(i + 1));
    bearings.push_back(*b);
    mean += *b;
  }
  if (!(mean.norm() > 1e-9)) return Status::Error("the image points' bearings cancel: no pose");
  // frame_from_camera takes the mean bearing to the virtual camera's axis.
  const Eigen::Matrix3d frame_from_camera =
      Eigen::Quaterniond::FromTwoVectors(mean.normalized(), Eigen::Vector3d::UnitZ()).toRotationMatrix();
  for (size_t i = 0; i < bearings.size(); ++i) {
    const Eigen::Vector3d v = frame_from_camera * bearings[i];
    if (!(v(2) > 1e-6)) {
      return Status::Error("image point " + std::to_string(i + 1) +
                           " is 90 deg or more from the points' mean direction: the target spans too wide a field");
    }
    frame.normalized.emplace_back(v(0) / v(2), v(1) / v(2));
  }
  frame.camera_from_frame = frame_from_camera.transpose();
  frame.turned = true;
  return frame;
}

StatusOr<ClosedFormSolution> SolveClosedFormInFrame(ClosedFormVariant variant, const PlanarTarget& target,
                                                    const ClosedFormFrame& frame, const ClosedFormOptions& options) {
  StatusOr<ClosedFormSolution> solution = SolveClosedForm(variant, target, frame.normalized, options);
  if (!solution.ok() || !frame.turned) return solution;  // a pinhole's pose as solved (the per-trial path)
  Pose& pose = solution->camera_from_target;
  pose = {frame.camera_from_frame * pose.rotation, frame.camera_from_frame * pose.translation_mm};
  return solution;
}

StatusOr<Matrix6Xd> ClosedFormPixelSensitivityInFrame(ClosedFormVariant variant, const Intrinsics& camera,
                                                      const PlanarTarget& target, const ClosedFormFrame& frame) {
  const Matrix6Xd d_quantities_d_k = ClosedFormSensitivity(variant, target, frame.normalized, frame.camera_from_frame);
  using Jet = ceres::Jet<double, 2>;
  const IntrinsicParameters p = camera.Parameters();
  const Eigen::Matrix<Jet, 3, 3> turn = frame.camera_from_frame.cast<Jet>();
  Matrix6Xd sensitivity(6, 2 * target.size());
  for (int i = 0; i < target.size(); ++i) {
    const Eigen::Vector2d& k = frame.normalized[i];
    const Eigen::Matrix<Jet, 3, 1> x = turn * Eigen::Matrix<Jet, 3, 1>(Jet(k(0), 0), Jet(k(1), 1), Jet(1.0));
    Eigen::Matrix<Jet, 2, 1> pixel;
    Eigen::Matrix2d d_pixel_d_k = Eigen::Matrix2d::Zero();
    if (PixelFromCamera<Jet, double>(p.data(), x, camera.lens, &pixel, M_PI, camera.spline.get())) {
      d_pixel_d_k << pixel(0).v.transpose(), pixel(1).v.transpose();
    }
    const double det = d_pixel_d_k.determinant();
    if (!(std::abs(det) > 1e-12 * d_pixel_d_k.squaredNorm())) {
      return Status::Error("image point " + std::to_string(i + 1) +
                           ": the lens does not image its neighbourhood one to one (no sensitivity there)");
    }
    sensitivity.middleCols<2>(2 * i) = d_quantities_d_k.middleCols<2>(2 * i) * d_pixel_d_k.inverse();
  }
  return sensitivity;
}

}  // namespace p4pcal::internal
