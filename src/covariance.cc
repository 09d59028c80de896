#include "p4pcal/covariance.h"

#include <cmath>
#include <string>

#include <ceres/ceres.h>
#include <Eigen/Dense>

#include "p4pcal/attitude.h"
#include "p4pcal/io.h"
#include "projection.h"

namespace p4pcal {
namespace {

using internal::kNumPoseParameters;
using internal::ReprojectionResidual;
constexpr auto Parameters = internal::PoseParameters;

// A = d(azimuth, pitch, roll, t) / d(rvec, t).
Matrix6d AttitudeJacobian(const std::array<double, kNumPoseParameters>& x) {
  using Jet = ceres::Jet<double, kNumPoseParameters>;
  Jet rvec[3];
  for (int i = 0; i < 3; ++i) rvec[i] = Jet(x[i], i);
  Eigen::Matrix<Jet, 3, 3, Eigen::RowMajor> r;
  ceres::AngleAxisToRotationMatrix(rvec, ceres::RowMajorAdapter3x3(r.data()));
  const Eigen::Matrix<Jet, 3, 1> angles = AttitudeAnglesFromRotation(Eigen::Matrix<Jet, 3, 3>(r));
  Matrix6d a = Matrix6d::Zero();
  for (int q = 0; q < 3; ++q) a.row(q) = angles(q).v.transpose();
  a.block<3, 3>(3, 3).setIdentity();
  return a;
}

// J^T J singular (a zero or, by rounding, negative smallest eigenvalue) or ill-conditioned.
std::string DegenerateMessage(double smallest_eigenvalue, double condition) {
  if (!(smallest_eigenvalue > 0)) return "degenerate geometry: J^T J is singular (the pose is not determined)";
  return "degenerate geometry: J^T J has condition number " + FormatNumber(condition, 6);
}

}  // namespace

Matrix6d PoseQuantitiesJacobian(const Pose& camera_from_target) {
  return AttitudeJacobian(Parameters(camera_from_target));
}

Matrix6d PoseCovariance::Correlation() const {
  const Vector6d s = Sigmas();
  Matrix6d c;
  for (int i = 0; i < 6; ++i) {
    for (int j = 0; j < 6; ++j) c(i, j) = quantities(i, j) / (s(i) * s(j));
  }
  return c;
}

StatusOr<RefinedSensitivity> LinearizeRefinedPose(const Intrinsics& camera,
                                                  const PlanarTarget& target,
                                                  const Pose& optimum) {
  // One Jet over (pose 6, intrinsics 9, target point 2) per point.
  constexpr int kPose = kNumPoseParameters, kIntr = kNumIntrinsicParameters;
  using Jet = ceres::Jet<double, kPose + kIntr + 2>;
  const int n = target.size();
  const std::array<double, kPose> x = Parameters(optimum);
  const IntrinsicParameters intrinsics = camera.Parameters();
  Jet pose[kPose], k[kIntr];
  for (int i = 0; i < kPose; ++i) pose[i] = Jet(x[i], i);
  for (int i = 0; i < kIntr; ++i) k[i] = Jet(intrinsics[i], kPose + i);
  Eigen::MatrixXd j_pose(2 * n, kPose), j_intrinsics(2 * n, kIntr);
  Eigen::MatrixXd j_target = Eigen::MatrixXd::Zero(2 * n, 2 * n);
  for (int i = 0; i < n; ++i) {
    const Jet xy[2] = {Jet(target.points_mm[i](0), kPose + kIntr),
                       Jet(target.points_mm[i](1), kPose + kIntr + 1)};
    Jet pixel[2];
    if (!internal::ProjectTargetPoint(pose, k, xy, pixel)) {
      return Status::Error("target point " + std::to_string(i + 1) + " is behind the camera");
    }
    for (int axis = 0; axis < 2; ++axis) {
      j_pose.row(2 * i + axis) = pixel[axis].v.head<kPose>().transpose();
      j_intrinsics.row(2 * i + axis) = pixel[axis].v.segment<kIntr>(kPose).transpose();
      j_target.block<1, 2>(2 * i + axis, 2 * i) = pixel[axis].v.tail<2>().transpose();
    }
  }
  const Matrix6d normal = j_pose.transpose() * j_pose;
  const Eigen::SelfAdjointEigenSolver<Matrix6d> eigen(normal);
  const double condition = eigen.eigenvalues()(5) / eigen.eigenvalues()(0);
  if (!(eigen.eigenvalues()(0) > 0) || !(condition < 1e14)) {
    return Status::Error(DegenerateMessage(eigen.eigenvalues()(0), condition));
  }
  RefinedSensitivity s;
  s.jacobian = j_pose;
  s.attitude_jacobian = AttitudeJacobian(x);
  // G = (J^T J)^-1 J^T by a solve, not an explicit inverse.
  const Eigen::MatrixXd g = normal.ldlt().solve(j_pose.transpose());
  s.pixels = s.attitude_jacobian * g;
  s.target_points = -s.pixels * j_target;
  s.intrinsics = -s.pixels * j_intrinsics;
  return s;
}

StatusOr<PoseCovariance> ComputePoseCovariance(const Intrinsics& camera, const PlanarTarget& target,
                                               const std::vector<Eigen::Vector2d>& pixels,
                                               const Pose& optimum, double pixel_sigma_px,
                                               CovarianceMethod method) {
  const int n = target.size();
  if (static_cast<int>(pixels.size()) != n) {
    return Status::Error("the target has " + std::to_string(n) + " points but " +
                         std::to_string(pixels.size()) + " image points were given");
  }
  if (!(pixel_sigma_px >= 0) || !std::isfinite(pixel_sigma_px)) {
    return Status::Error("pixel sigma must be non-negative (0: estimate)");
  }
  for (int i = 0; i < n; ++i) {
    if (!pixels[i].allFinite()) return Status::Error("image point " + std::to_string(i + 1) + " is not finite");
    if (!target.points_mm[i].allFinite()) return Status::Error("target point " + std::to_string(i + 1) + " is not finite");
  }
  if (!optimum.rotation.allFinite() || !optimum.translation_mm.allFinite()) return Status::Error("the pose is not finite");
  if (Status s = camera.Validate(); !s.ok()) return s;
  // Residuals (px) and J = d residual / d(rvec, t) at the optimum, from the cost the
  // refinement minimises.
  const IntrinsicParameters intrinsics = camera.Parameters();
  std::vector<ReprojectionResidual> points;
  for (int i = 0; i < n; ++i) points.emplace_back(intrinsics, target.points_mm[i], pixels[i], 1.0);
  std::array<double, kNumPoseParameters> x = Parameters(optimum);
  Eigen::VectorXd residuals(2 * n);
  Eigen::Matrix<double, Eigen::Dynamic, kNumPoseParameters, Eigen::RowMajor> jacobian(2 * n, kNumPoseParameters);
  internal::AllPointsResiduals all(std::move(points));
  if (!all.Evaluate(x.data(), residuals.data(), jacobian.data(), true)) {
    return Status::Error("a target point is behind the camera at the given pose");
  }
  PoseCovariance cov;
  cov.degrees_of_freedom = 2 * n - 6;
  if (pixel_sigma_px > 0) {
    cov.sigma_px = pixel_sigma_px;
  } else {
    if (cov.degrees_of_freedom <= 0) {
      return Status::Error("cannot estimate the pixel sigma with " +
                           std::to_string(cov.degrees_of_freedom) + " degrees of freedom");
    }
    cov.sigma_px = std::sqrt(residuals.squaredNorm() / cov.degrees_of_freedom);
    cov.sigma_estimated = true;
  }
  const Matrix6d normal = jacobian.transpose() * jacobian;
  const Eigen::SelfAdjointEigenSolver<Matrix6d> eigen(normal);
  cov.condition_number = eigen.eigenvalues()(5) / eigen.eigenvalues()(0);
  if (!(eigen.eigenvalues()(0) > 0) || !(cov.condition_number < 1e14)) {
    return Status::Error(DegenerateMessage(eigen.eigenvalues()(0), cov.condition_number));
  }

  if (method == CovarianceMethod::kEigen) {
    cov.parameters = cov.sigma_px * cov.sigma_px * normal.inverse();
  } else {
    // ceres::Covariance on the same cost with residuals whitened by sigma.
    for (auto& p : all.points()) p.inverse_sigma = 1.0 / cov.sigma_px;
    ceres::Problem problem;
    problem.AddResidualBlock(new internal::AllPointsCost(std::move(all)), nullptr, x.data());
    ceres::Covariance::Options options;
    options.algorithm_type = ceres::DENSE_SVD;
    options.null_space_rank = 0;
    options.min_reciprocal_condition_number = 1e-14;
    options.num_threads = 1;
    ceres::Covariance covariance(options);
    const std::vector<std::pair<const double*, const double*>> blocks = {{x.data(), x.data()}};
    if (!covariance.Compute(blocks, &problem)) {
      return Status::Error("degenerate geometry: covariance is rank-deficient (condition number " +
                           FormatNumber(cov.condition_number, 6) + ")");
    }
    Eigen::Matrix<double, 6, 6, Eigen::RowMajor> c;
    covariance.GetCovarianceBlock(x.data(), x.data(), c.data());
    cov.parameters = c;
  }
  const Matrix6d a = AttitudeJacobian(x);
  cov.quantities = a * cov.parameters * a.transpose();
  return cov;
}

StatusOr<Matrix6d> PropagateIntrinsicsCovariance(
    const Intrinsics& camera, const PlanarTarget& target, const Pose& optimum,
    const IntrinsicsCovariance& intrinsics_covariance) {
  if (!intrinsics_covariance.allFinite()) return Status::Error("intrinsics covariance is not finite");
  if (!optimum.rotation.allFinite() || !optimum.translation_mm.allFinite()) return Status::Error("the pose is not finite");
  for (int i = 0; i < target.size(); ++i) {
    if (!target.points_mm[i].allFinite()) return Status::Error("target point " + std::to_string(i + 1) + " is not finite");
  }
  StatusOr<RefinedSensitivity> lin = LinearizeRefinedPose(camera, target, optimum);
  if (!lin.ok()) return lin.status();
  return Matrix6d(lin->intrinsics * intrinsics_covariance * lin->intrinsics.transpose());
}

}  // namespace p4pcal
