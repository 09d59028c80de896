// SPDX-License-Identifier: Apache-2.0
#include "p4pcal/estimators/sensitivity.h"
#include "p4pcal/base/camera.h"
#include "p4pcal/base/pose.h"
#include "p4pcal/base/target.h"

#include <string>

#include <ceres/ceres.h>
#include <Eigen/Dense>

#include "base/projection.h"
#include "estimators/closed_form_frame.h"

namespace p4pcal {

using internal::kNumPoseParameters;

StatusOr<RefinedSensitivity> LinearizeRefinedPose(const Intrinsics& camera,
                                                  const PlanarTarget& target,
                                                  const Pose& optimum) {
  // One Jet over (pose 6, intrinsics 12, target point 2) per point (a splined lens's knots are
  // constants here: their share is not among the intrinsics').
  constexpr int kPose = kNumPoseParameters, kIntr = kNumIntrinsicParameters;
  using Jet = ceres::Jet<double, kPose + kIntr + 2>;
  const int n = target.size();
  const std::array<double, kPose> x = internal::PoseParameters(optimum);
  const IntrinsicParameters intrinsics = camera.Parameters();
  Jet pose[kPose], k[kIntr];
  for (int i = 0; i < kPose; ++i) pose[i] = Jet(x[i], i);
  for (int i = 0; i < kIntr; ++i) k[i] = Jet(intrinsics[i], kPose + i);
  Eigen::MatrixXd j_pose(2 * n, kPose), j_intrinsics(2 * n, kIntr);
  std::vector<Eigen::Matrix2d> j_target(n);  // block-diagonal: point i's pixel on its own X_i
  for (int i = 0; i < n; ++i) {
    const Jet xy[2] = {Jet(target.points_mm[i](0), kPose + kIntr),
                       Jet(target.points_mm[i](1), kPose + kIntr + 1)};
    Jet pixel[2];
    if (!internal::ProjectTargetPoint(pose, k, camera.lens, xy, pixel, camera.spline.get())) {
      return Status::Error("target point " + std::to_string(i + 1) + " is behind the camera");
    }
    for (int axis = 0; axis < 2; ++axis) {
      j_pose.row(2 * i + axis) = pixel[axis].v.head<kPose>().transpose();
      j_intrinsics.row(2 * i + axis) = pixel[axis].v.segment<kIntr>(kPose).transpose();
      j_target[i].row(axis) = pixel[axis].v.tail<2>().transpose();
    }
  }
  const Matrix6d normal = j_pose.transpose() * j_pose;
  const Eigen::SelfAdjointEigenSolver<Matrix6d> eigen(normal);
  const double condition = eigen.eigenvalues()(5) / eigen.eigenvalues()(0);
  if (!(eigen.eigenvalues()(0) > 0) || !(condition < 1e14)) {
    return Status::Error(internal::DegenerateMessage(eigen.eigenvalues()(0), condition));
  }
  RefinedSensitivity s;
  s.jacobian = j_pose;
  s.attitude_jacobian = PoseQuantitiesJacobian(optimum);
  // G = (J^T J)^-1 J^T by a solve, not an explicit inverse.
  const Eigen::MatrixXd g = normal.ldlt().solve(j_pose.transpose());
  s.pixels = s.attitude_jacobian * g;
  s.target_points.resize(6, 2 * n);
  for (int i = 0; i < n; ++i) s.target_points.middleCols<2>(2 * i) = -s.pixels.middleCols<2>(2 * i) * j_target[i];
  s.intrinsics = -s.pixels * j_intrinsics;
  return s;
}

StatusOr<Matrix6Xd> ClosedFormPixelSensitivity(ClosedFormVariant variant, const Intrinsics& camera,
                                               const PlanarTarget& target,
                                               const std::vector<Eigen::Vector2d>& pixels) {
  if (Status s = CheckImagePointCount(target, pixels.size()); !s.ok()) return s;
  StatusOr<internal::ClosedFormFrame> frame = internal::ClosedFormFrameOf(camera, pixels);
  if (!frame.ok()) return frame.status();
  // Validates the geometry before differentiating.
  if (StatusOr<ClosedFormSolution> s = internal::SolveClosedFormInFrame(variant, target, *frame, {}); !s.ok()) {
    return s.status();
  }
  return internal::ClosedFormPixelSensitivityInFrame(variant, camera, target, *frame);
}

}  // namespace p4pcal
