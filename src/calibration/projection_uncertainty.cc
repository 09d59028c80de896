// SPDX-License-Identifier: Apache-2.0
// The projection-uncertainty grid of a calibration (calibrate.h, ProjectionUncertainty).
#include "calibration/calibrate_internal.h"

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

// dq / d(point) and dq / d(global parameters g) of the pixel of camera-frame point p (`spline`: the
// camera's knots, the problem's own: the grid is built from its camera, not copied per cell).
void ProjectionJacobians(const Problem& problem, const Normal& normal, const IntrinsicParameters& intrinsics,
                         const SplineSurface* spline, const Eigen::Vector3d& p, Eigen::Matrix<double, 2, 3>* dq_dp,
                         Eigen::Matrix<double, 2, Eigen::Dynamic, Eigen::RowMajor>* a_g) {
  using Jet = ceres::Jet<double, 3 + kIntr>;
  Jet pj[3], kj[kIntr];
  for (int i = 0; i < 3; ++i) pj[i] = Jet(p(i), i);
  for (int i = 0; i < kIntr; ++i) kj[i] = Jet(intrinsics[i], 3 + i);
  if (problem.fix_aspect) kj[1] = kj[0] * problem.aspect;
  Eigen::Matrix<Jet, 2, 1> qj;
  PixelFromCamera<Jet, Jet>(kj, Eigen::Matrix<Jet, 3, 1>(pj[0], pj[1], pj[2]), problem.lens, &qj, M_PI,
                            spline);  // the pixel's own bearing
  const int g = static_cast<int>(normal.columns.size());
  *a_g = Eigen::Matrix<double, 2, Eigen::Dynamic, Eigen::RowMajor>::Zero(2, g);
  for (int axis = 0; axis < 2; ++axis) {
    dq_dp->row(axis) = qj(axis).v.head<3>().transpose();
    for (int col = 0; col < g; ++col) {
      if (normal.columns[col] < kIntr) (*a_g)(axis, col) = qj(axis).v(3 + normal.columns[col]);
    }
  }
  SplinedPatch<double> patch;
  if (problem.NumKnots() == 0 || !SplinedPatchOf(problem.spline, p, &patch)) return;
  // The knots' columns are the last g - k: dq / d knot = f w_x w_y at the patch's knots.
  const int first = g - problem.NumKnots();
  const double f[2] = {kj[0].a, kj[1].a};
  ForEachPatchKnot(problem.spline, patch, [&](int knot, double w) {
    (*a_g)(0, first + knot) = f[0] * w;
    (*a_g)(1, first + knot + 1) = f[1] * w;
  });
}

// d(camera-frame point p) / d(pose_v) when the point is held in view v's frame, p = R_v p_v + t_v:
// (-[p - t_v]x J_l, I) with J_l the left Jacobian of SO(3) at rvec_v (projection.h); at infinity
// p = R_v p_v is a direction, (-[p]x J_l, 0).
Eigen::Matrix<double, 3, 6> PointPoseJacobian(const Eigen::Matrix3d& left_jacobian, const Eigen::Vector3d& t,
                                              const Eigen::Vector3d& p, bool infinite) {
  const Eigen::Vector3d x = infinite ? p : Eigen::Vector3d(p - t);
  Eigen::Matrix3d skew;
  skew << 0, -x(2), x(1), x(2), 0, -x(0), -x(1), x(0), 0;
  Eigen::Matrix<double, 3, 6> dp = Eigen::Matrix<double, 3, 6>::Zero();
  dp.leftCols<3>() = -skew * left_jacobian;
  if (!infinite) dp.rightCols<3>().setIdentity();
  return dp;
}

// PointPoseJacobian(p)^T = PoseBasis (1, p_x, p_y, p_z) (x) I_3: the part from t_v, then p's
// coefficients, -(E_i J_l)^T over the rotation rows (E_i the cross-product matrix of axis i).
Eigen::Matrix<double, 6, 12> PoseBasis(const Eigen::Matrix3d& left_jacobian, const Eigen::Vector3d& t, bool infinite) {
  Eigen::Matrix<double, 6, 12> basis = Eigen::Matrix<double, 6, 12>::Zero();
  if (!infinite) {
    basis.block<3, 3>(0, 0) = PointPoseJacobian(left_jacobian, t, Eigen::Vector3d::Zero(), false).leftCols<3>().transpose();
    basis.block<3, 3>(3, 0).setIdentity();
  }
  for (int i = 0; i < 3; ++i) {
    basis.block<3, 3>(0, 3 + 3 * i) = PointPoseJacobian(left_jacobian, t, Eigen::Vector3d::Unit(i), true).leftCols<3>().transpose();
  }
  return basis;
}

// The coefficients (1, p) (x) dq/dp^T that PoseBasis's H multiplies.
Eigen::Matrix<double, 12, 2> PointCoefficients(const Eigen::Vector3d& p, const Eigen::Matrix<double, 2, 3>& dq_dp) {
  Eigen::Matrix<double, 12, 2> c;
  c.topRows<3>() = dq_dp.transpose();
  for (int i = 0; i < 3; ++i) c.middleRows<3>(3 + 3 * i) = p(i) * dq_dp.transpose();
  return c;
}

Eigen::Matrix3d LeftJacobian(const std::array<double, kPose>& pose) {
  return RotationAndJacobianOfPose(pose.data()).left_jacobian;
}

// The largest standard deviation (px) of a 2 x 2 pixel covariance.
double WorstSigmaPx(const Eigen::Matrix2d& covariance) {
  const double mean = 0.5 * (covariance(0, 0) + covariance(1, 1)), half = 0.5 * (covariance(0, 0) - covariance(1, 1));
  const double off = 0.5 * (covariance(0, 1) + covariance(1, 0));
  return std::sqrt(std::max(0.0, mean + std::sqrt(half * half + off * off)));
}

}  // namespace

ProjectionGrid PrecomputeProjectionGrid(const Problem& problem, const Normal& normal, const Intrinsics& camera,
                                        double range_mm, int cols, int rows) {
  ProjectionGrid grid;
  grid.layout.range_mm = range_mm;
  grid.layout.cols = cols;
  grid.layout.rows = rows;
  grid.infinite = !std::isfinite(range_mm);
  grid.views = static_cast<int>(problem.poses.size());
  const IntrinsicParameters intrinsics = camera.Parameters();
  const CameraProjection projection(camera);
  std::vector<Eigen::Matrix3d> left_jacobians;
  std::vector<Eigen::Vector3d> translations;
  grid.h = ProjectionGrid::GlobalByTwelve::Zero(static_cast<Eigen::Index>(normal.columns.size()), 12);
  for (int v = 0; v < grid.views; ++v) {
    left_jacobians.push_back(LeftJacobian(problem.poses[v]));
    translations.emplace_back(problem.poses[v][3], problem.poses[v][4], problem.poses[v][5]);
    grid.h += normal.w[v] * (normal.v_inverse[v] * PoseBasis(left_jacobians[v], translations[v], grid.infinite));
  }
  for (int r = 0; r < rows; ++r) {
    for (int c = 0; c < cols; ++c) {
      const Eigen::Vector2d q((c + 0.5) * camera.width_px / cols - 0.5, (r + 0.5) * camera.height_px / rows - 0.5);
      grid.layout.pixels_px.push_back(q);
      ProjectionGrid::Cell cell;
      // A pixel outside the model's field (beyond a fisheye's image circle, or where the
      // distortion folds back) has no direction: NaN, not reported.
      StatusOr<Eigen::Vector3d> bearing = projection.Bearing(q);
      if (bearing.ok()) {
        cell.valid = true;
        cell.point = *bearing * (grid.infinite ? 1.0 : range_mm);
        Eigen::Matrix<double, 2, Eigen::Dynamic, Eigen::RowMajor> a_g;
        ProjectionJacobians(problem, normal, intrinsics, camera.spline.get(), cell.point, &cell.dq_dp, &a_g);
        // ProjectionJacobians sets the free intrinsics' columns and 2 (order + 1)^2 knot columns.
        static_assert(kIntr + 2 * 16 <= ProjectionGrid::kMaxColumns, "a pixel's columns fit the stack bound");
        for (int col = 0; col < a_g.cols(); ++col) {
          if (a_g(0, col) != 0 || a_g(1, col) != 0) cell.a_columns.push_back(col);
        }
        cell.a_g = a_g(Eigen::all, cell.a_columns);
        for (int v = 0; v < grid.views; ++v) {
          const Eigen::Matrix<double, 2, 6> a_v = cell.dq_dp * PointPoseJacobian(left_jacobians[v], translations[v], cell.point, grid.infinite);
          cell.sum_ava += a_v * normal.v_inverse[v] * a_v.transpose();
        }
      }
      grid.cells.push_back(std::move(cell));
    }
  }
  return grid;
}

// The pixel of a cell's point, held in the views' frames: the camera-frame point is the mean over
// the V views, dp / d(pose_v) / V. With a = (a_g, a_1 .. a_V), a^T Lambda^-1 a by the Schur blocks:
//   (a_g - sum W_v V_v^-1 a_v)^T S^-1 (...) + sum a_v^T V_v^-1 a_v,
// the first term expanded with sum W_v V_v^-1 a_v^T = H c (ProjectionGrid): a_g S^-1 a_g^T on a_g's
// nonzero columns, less the cross terms a_g (S^-1 H) c / V, plus c^T (H^T S^-1 H) c / V^2; S^-1 H
// once per call, so that a cell costs its nonzero columns squared, not g squared.
ProjectionUncertainty EvaluateProjectionGrid(const ProjectionGrid& grid, const Eigen::MatrixXd& schur_inverse,
                                             double sigma, const ExtraView* extra) {
  ProjectionUncertainty out = grid.layout;
  const double views = grid.views + (extra != nullptr ? 1 : 0);
  Eigen::Matrix3d extra_left_jacobian;
  Eigen::Vector3d extra_t = Eigen::Vector3d::Zero();
  ProjectionGrid::GlobalByTwelve h = grid.h;
  if (extra != nullptr) {
    extra_left_jacobian = LeftJacobian(extra->pose);
    extra_t = Eigen::Vector3d(extra->pose[3], extra->pose[4], extra->pose[5]);
    h += extra->w * (extra->v_inverse * PoseBasis(extra_left_jacobian, extra_t, grid.infinite));
  }
  const ProjectionGrid::GlobalByTwelve sh = schur_inverse * h;
  const Eigen::Matrix<double, 12, 12> hsh = h.transpose() * sh;
  // Gathered once per run of cells with the same columns (a parametric lens: every cell).
  std::vector<int> columns;
  Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, 0, ProjectionGrid::kMaxColumns, ProjectionGrid::kMaxColumns> s_block;
  Eigen::Matrix<double, Eigen::Dynamic, 12, 0, ProjectionGrid::kMaxColumns, 12> sh_rows;
  for (const ProjectionGrid::Cell& cell : grid.cells) {
    if (!cell.valid) {
      out.sigma_px.push_back(std::numeric_limits<double>::quiet_NaN());
      continue;
    }
    Eigen::Matrix2d sum_ava = cell.sum_ava;
    if (extra != nullptr) {
      const Eigen::Matrix<double, 2, 6> a_v = cell.dq_dp * PointPoseJacobian(extra_left_jacobian, extra_t, cell.point, grid.infinite);
      sum_ava.noalias() += a_v * extra->v_inverse * a_v.transpose();
    }
    const Eigen::Matrix<double, 12, 2> c = PointCoefficients(cell.point, cell.dq_dp);
    if (cell.a_columns != columns) {  // the blocks of S^-1 and S^-1 H this cell's columns take
      columns = cell.a_columns;
      s_block = schur_inverse(columns, columns);
      sh_rows = sh(columns, Eigen::all);
    }
    // Small products, coefficient by coefficient (Eigen's GEMM costs more than they do).
    const Eigen::Matrix<double, 2, 12> a_sh = cell.a_g.lazyProduct(sh_rows);
    const Eigen::Matrix2d cross = a_sh.lazyProduct(c);
    const Eigen::Matrix<double, 2, Eigen::Dynamic, Eigen::RowMajor, 2, ProjectionGrid::kMaxColumns> a_s = cell.a_g.lazyProduct(s_block);
    const Eigen::Matrix<double, 2, 12> c_h = c.transpose().lazyProduct(hsh);
    const Eigen::Matrix2d covariance = sum_ava / (views * views) + a_s.lazyProduct(cell.a_g.transpose()) -
                                       (cross + cross.transpose()) / views + c_h.lazyProduct(c) / (views * views);
    out.sigma_px.push_back(WorstSigmaPx(covariance * sigma * sigma));
  }
  return out;
}

// mrcal-style projection uncertainty over a grid (see calibrate.h).
ProjectionUncertainty ProjectionUncertaintyGrid(const Problem& problem, const Normal& normal,
                                                const Intrinsics& camera, double sigma, double range_mm,
                                                int cols, int rows) {
  return EvaluateProjectionGrid(PrecomputeProjectionGrid(problem, normal, camera, range_mm, cols, rows),
                                normal.schur_inverse, sigma, nullptr);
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
