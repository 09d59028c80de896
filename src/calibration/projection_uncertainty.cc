// The projection-uncertainty grid of a calibration (calibrate.h, ProjectionUncertainty).
#include "calibration/problem.h"

#include <algorithm>
#include <cmath>
#include <functional>
#include <memory>
#include <numeric>
#include <set>
#include <string>
#include <thread>
#include <vector>

#include <Eigen/Dense>

#include "p4pcal/base/camera.h"
#include "p4pcal/base/io.h"
#include "p4pcal/calibration/calibrate.h"

namespace p4pcal::internal {

namespace {

// dq / d(point) and dq / d(global parameters g) of the pixel of camera-frame point p.
void ProjectionJacobians(const Problem& problem, const Normal& normal, const IntrinsicParameters& intrinsics,
                         const Eigen::Vector3d& p, Eigen::Matrix<double, 2, 3>* dq_dp, Eigen::MatrixXd* a_g) {
  using Jet = ceres::Jet<double, 3 + kIntr>;
  Jet pj[3], kj[kIntr];
  for (int i = 0; i < 3; ++i) pj[i] = Jet(p(i), i);
  for (int i = 0; i < kIntr; ++i) kj[i] = Jet(intrinsics[i], 3 + i);
  if (problem.fix_aspect) kj[1] = kj[0] * problem.aspect;
  Eigen::Matrix<Jet, 2, 1> qj;
  PixelFromCamera<Jet, Jet>(kj, Eigen::Matrix<Jet, 3, 1>(pj[0], pj[1], pj[2]), problem.lens, &qj);  // the pixel's own bearing
  const int g = static_cast<int>(normal.columns.size());
  *a_g = Eigen::MatrixXd::Zero(2, g);
  for (int axis = 0; axis < 2; ++axis) {
    dq_dp->row(axis) = qj(axis).v.head<3>().transpose();
    for (int col = 0; col < g; ++col) {
      if (normal.columns[col] < kIntr) (*a_g)(axis, col) = qj(axis).v(3 + normal.columns[col]);
    }
  }
}

// d(camera-frame point) / d(pose_v) when the point is held in view v's frame: (d(R_v p_v) / d rvec_v, I)
// (the translation drops out at infinity).
Eigen::Matrix<double, 3, 6> PointPoseJacobian(const std::array<double, kPose>& x, const Eigen::Vector3d& p,
                                              bool infinite) {
  Eigen::Matrix3d rotation;
  ceres::AngleAxisToRotationMatrix(x.data(), ceres::ColumnMajorAdapter3x3(rotation.data()));
  const Eigen::Vector3d t(x[3], x[4], x[5]);
  const Eigen::Vector3d p_view = rotation.transpose() * (infinite ? p : Eigen::Vector3d(p - t));
  using Jet3 = ceres::Jet<double, 3>;
  const Jet3 rv[3] = {Jet3(x[0], 0), Jet3(x[1], 1), Jet3(x[2], 2)};
  const Jet3 pv[3] = {Jet3(p_view(0)), Jet3(p_view(1)), Jet3(p_view(2))};
  Jet3 rotated[3];
  ceres::AngleAxisRotatePoint(rv, pv, rotated);
  Eigen::Matrix<double, 3, 6> dp = Eigen::Matrix<double, 3, 6>::Zero();
  for (int i = 0; i < 3; ++i) dp.block<1, 3>(i, 0) = rotated[i].v.transpose();
  if (!infinite) dp.block<3, 3>(0, 3).setIdentity();
  return dp;
}

// The standard deviation (px, worst direction) of the pixel of camera-frame point p, held in the
// views' frames: the camera-frame point is the mean over views, dp / d(pose_i) / V. With
// a = (a_g, a_1 .. a_V), a^T Lambda^-1 a by the Schur blocks:
//   (a_g - sum W_i V_i^-1 a_i)^T S^-1 (...) + sum a_i^T V_i^-1 a_i.
double PointSigmaPx(const Problem& problem, const Normal& normal, const IntrinsicParameters& intrinsics,
                    const Eigen::Vector3d& p, bool infinite, double sigma) {
  Eigen::Matrix<double, 2, 3> dq_dp;
  Eigen::MatrixXd a_g;
  ProjectionJacobians(problem, normal, intrinsics, p, &dq_dp, &a_g);
  const int views = static_cast<int>(problem.poses.size());
  Eigen::MatrixXd reduced = a_g;
  Eigen::Matrix2d covariance = Eigen::Matrix2d::Zero();
  for (int v = 0; v < views; ++v) {
    const Eigen::Matrix<double, 2, 6> a_v = dq_dp * PointPoseJacobian(problem.poses[v], p, infinite) / views;
    const Eigen::Matrix<double, 6, 2> vi_a = normal.v_inverse[v] * a_v.transpose();
    reduced -= (normal.w[v] * vi_a).transpose();
    covariance += a_v * vi_a;
  }
  covariance += reduced * normal.schur_inverse * reduced.transpose();
  covariance *= sigma * sigma;
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d> eigen(covariance);
  return std::sqrt(std::max(0.0, eigen.eigenvalues()(1)));
}

}  // namespace

// mrcal-style projection uncertainty over a grid (see calibrate.h).
ProjectionUncertainty ProjectionUncertaintyGrid(const Problem& problem, const Normal& normal,
                                                const Intrinsics& camera, double sigma, double range_mm,
                                                int cols, int rows) {
  ProjectionUncertainty grid;
  grid.range_mm = range_mm;
  grid.cols = cols;
  grid.rows = rows;
  const bool infinite = !std::isfinite(range_mm);
  const IntrinsicParameters intrinsics = camera.Parameters();
  const CameraProjection projection(camera);
  for (int r = 0; r < rows; ++r) {
    for (int c = 0; c < cols; ++c) {
      const Eigen::Vector2d q((c + 0.5) * camera.width_px / cols - 0.5, (r + 0.5) * camera.height_px / rows - 0.5);
      grid.pixels_px.push_back(q);
      // A pixel outside the model's field (beyond a fisheye's image circle, or where the
      // distortion folds back) has no direction: NaN, not reported.
      StatusOr<Eigen::Vector3d> bearing = projection.Bearing(q);
      if (!bearing.ok()) {
        grid.sigma_px.push_back(std::numeric_limits<double>::quiet_NaN());
        continue;
      }
      const Eigen::Vector3d p = *bearing * (infinite ? 1.0 : range_mm);
      grid.sigma_px.push_back(PointSigmaPx(problem, normal, intrinsics, p, infinite, sigma));
    }
  }
  return grid;
}

}  // namespace p4pcal::internal

namespace p4pcal {

std::pair<double, double> ProjectionUncertainty::Range() const {
  double lo = std::numeric_limits<double>::infinity(), hi = 0;
  for (double v : sigma_px) {
    if (std::isfinite(v)) {
      lo = std::min(lo, v);
      hi = std::max(hi, v);
    }
  }
  return {lo, hi};
}

}  // namespace p4pcal
