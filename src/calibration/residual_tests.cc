// SPDX-License-Identifier: Apache-2.0
// The tests of a calibration's residuals (residual_tests.h says the math).
#include "p4pcal/calibration/residual_tests.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>
#include <vector>

#include <Eigen/Dense>

#include "p4pcal/base/camera.h"
#include "p4pcal/base/io.h"
#include "base/statistics.h"
#include "calibration/problem.h"
#include "calibration/residual_tests_internal.h"

namespace p4pcal::internal {

namespace {

constexpr int kCellCols = kResidualCellCols, kCellRows = kResidualCellRows, kRings = 8;

// The ring of radius r (px) within `max_radius_px`, the outer ring's points at its edge included.
int RingOf(double r, double max_radius_px) {
  return std::clamp(static_cast<int>(r / max_radius_px * kRings), 0, kRings - 1);
}

ResidualDistributionTest TestDistribution(const Normal& normal, const std::vector<ViewJacobian>& jacobians) {
  std::vector<double> z;
  for (const ViewJacobian& j : jacobians) {
    for (int i = 0; i < j.residuals.size(); ++i) z.push_back(j.residuals(i));
  }
  ResidualDistributionTest t;
  t.n = static_cast<int>(z.size());
  if (t.n < 8 || !(normal.ssr > 0)) return t;
  const double rms = std::sqrt(normal.ssr / t.n);
  double m4 = 0;
  for (double& x : z) {
    x /= rms;
    m4 += x * x * x * x;
  }
  t.excess_kurtosis = m4 / t.n - 3.0;
  t.kurtosis_standard_error = std::sqrt(24.0 / t.n);
  std::sort(z.begin(), z.end());
  double d = 0;
  for (int i = 0; i < t.n; ++i) {
    const double phi = NormalCdf(z[i]);
    d = std::max({d, (i + 1.0) / t.n - phi, phi - static_cast<double>(i) / t.n});
  }
  t.ks_statistic = d;
  t.ks_p_value = KolmogorovUpperTail(std::sqrt(static_cast<double>(t.n)) * d);
  return t;
}

// The bins' regressors of one point: (bin column, px offset along x, along y) per entry.
struct Regressor {
  int column;
  double dx, dy;
};

// Image cells: an x and a y offset column per cell. Rings: a radial offset column per ring.
std::vector<Regressor> PointRegressors(bool rings, const Eigen::Vector2d& px, const Intrinsics& camera,
                                       double max_radius_px) {
  if (!rings) {
    const int cell = ImageCell(px, camera.width_px, camera.height_px, kCellCols, kCellRows);
    return {{2 * cell, 1, 0}, {2 * cell + 1, 0, 1}};
  }
  const Eigen::Vector2d d = px - Eigen::Vector2d(camera.cx_px, camera.cy_px);
  const double r = d.norm();
  if (!(r > 1e-9)) return {};
  return {{RingOf(r, max_radius_px), d(0) / r, d(1) / r}};
}

std::string BinName(bool rings, int bin, double max_radius_px) {
  if (rings) {
    const double w = max_radius_px / kRings;
    return "radius " + FormatNumber(bin * w, 3) + ".." + FormatNumber((bin + 1) * w, 3) + " px";
  }
  const int cell = bin / 2;
  return "cell (col " + std::to_string(cell % kCellCols + 1) + ", row " + std::to_string(cell / kCellCols + 1) +
         ") of " + std::to_string(kCellCols) + " x " + std::to_string(kCellRows);
}

// The nested fit's sums over the views, from their Jacobians: Z^T Z, M = Z^T (I - H) Z (H by the
// Schur complement: the poses eliminated per view), E = sum_v (Z_v^T J_g,v - Z_v^T J_v V_v^-1 W_v^T)
// (k x g), each view's Z_v^T J_v (k x 6) and Z^T r. Z is sparse (a point is in one bin): its
// products are accumulated per point.
struct BinnedSums {
  Eigen::MatrixXd ztz, m, e;
  std::vector<Eigen::MatrixXd> z_pose;
  Eigen::VectorXd ztr;
};

// A point's rows of Z (whitened, as the residuals): its x and y residual components per bin column.
Eigen::Matrix<double, 2, Eigen::Dynamic> PointRows(const std::vector<Regressor>& regressors, double inverse_sigma, int k) {
  Eigen::Matrix<double, 2, Eigen::Dynamic> z = Eigen::Matrix<double, 2, Eigen::Dynamic>::Zero(2, k);
  for (const Regressor& r : regressors) z.col(r.column) += inverse_sigma * Eigen::Vector2d(r.dx, r.dy);
  return z;
}

BinnedSums BinnedNormal(const Problem& problem, const Normal& normal, const std::vector<ViewJacobian>& jacobians,
                        const Intrinsics& camera, bool rings, double max_radius_px) {
  const int k = rings ? kRings : 2 * kCellCols * kCellRows;
  const int g = static_cast<int>(normal.columns.size());
  BinnedSums sums;
  Eigen::MatrixXd q = Eigen::MatrixXd::Zero(k, k);
  sums.e = Eigen::MatrixXd::Zero(k, g);
  sums.ztz = Eigen::MatrixXd::Zero(k, k);
  sums.ztr = Eigen::VectorXd::Zero(k);
  for (size_t v = 0; v < problem.points.size(); ++v) {
    const ViewJacobian& j = jacobians[v];
    const ViewPoints& p = problem.points[v];
    const Eigen::MatrixXd jg = GlobalJacobian(j, normal.columns);
    Eigen::MatrixXd b_pose = Eigen::MatrixXd::Zero(k, kPose), b_global = Eigen::MatrixXd::Zero(k, g);
    for (int i = 0; i < p.size(); ++i) {
      const std::vector<Regressor> regressors = PointRegressors(rings, p.pixels_px[i], camera, max_radius_px);
      for (const Regressor& r : regressors) {
        const double wx = r.dx * p.inverse_sigma[i], wy = r.dy * p.inverse_sigma[i];  // whitened, as the residuals
        b_pose.row(r.column) += wx * j.pose.row(2 * i) + wy * j.pose.row(2 * i + 1);
        b_global.row(r.column) += wx * jg.row(2 * i) + wy * jg.row(2 * i + 1);
        sums.ztr(r.column) += wx * j.residuals(2 * i) + wy * j.residuals(2 * i + 1);
        for (const Regressor& s : regressors) sums.ztz(r.column, s.column) += (wx * s.dx + wy * s.dy) * p.inverse_sigma[i];
      }
    }
    q += b_pose * normal.v_inverse[v] * b_pose.transpose();
    sums.e += b_global - b_pose * normal.v_inverse[v] * normal.w[v].transpose();
    sums.z_pose.push_back(std::move(b_pose));
  }
  sums.m = sums.ztz - q - sums.e * normal.schur_inverse * sums.e.transpose();
  return sums;
}

// The fitted pattern as the residuals see it, per bin with points (px): the largest over the bin's
// points of |a_i^T delta|, a_i = Z^T (I - H) e_i (k x 2, the point's x and y), the calibrated model's
// error there to first order (truth minus model is (I - H) Z delta where the pattern is Z delta),
// with that point's standard error from sigma^2 a_i^T M^+ a_i (per component: over its x and y, or
// the ring's radial one). By the Schur blocks, C_g = E S^-1 and C_v = (Z_v^T J_v - C_g W_v) V_v^-1,
// a_i = z_i - C_g J_g,i^T - C_v J_v,i^T. Where the model nearly spans a bin (a splined lens's knots
// take up a cell's offset) delta is large and poorly determined there, but the miss a_i^T delta is
// not: its squares sum to at most dSSR over the points, so that no miss exceeds what the residuals
// hold (a fisheye set's spline: 440 px as delta beside 0.16 px residuals). The largest rather than
// the RMS: a bump narrower than a cell is missed most at its peak (and a parametric model that bends
// towards it misses beside it).
void VisibleOffsets(const Problem& problem, const Normal& normal, const std::vector<ViewJacobian>& jacobians,
                    const Intrinsics& camera, bool rings, const BinnedSums& sums, const Eigen::VectorXd& delta,
                    const Eigen::MatrixXd& m_pinv, double s2, ResidualStructureTest* t) {
  const int k = static_cast<int>(delta.size()), bins = rings ? k : k / 2;
  const Eigen::MatrixXd c_global = sums.e * normal.schur_inverse;
  std::vector<double> miss(bins, 0.0), variance(bins, 0.0);
  std::vector<int> count(bins, 0);
  for (size_t v = 0; v < problem.points.size(); ++v) {
    const ViewJacobian& j = jacobians[v];
    const ViewPoints& p = problem.points[v];
    const Eigen::MatrixXd c_pose = (sums.z_pose[v] - c_global * normal.w[v]) * normal.v_inverse[v];
    const Eigen::MatrixXd jg = GlobalJacobian(j, normal.columns);
    std::vector<int> used;  // a splined lens's view reaches a few of its knots' columns
    for (int c = 0; c < jg.cols(); ++c) {
      if (jg.col(c).cwiseAbs().maxCoeff() > 0) used.push_back(c);
    }
    const Eigen::MatrixXd hz = jg(Eigen::all, used) * c_global(Eigen::all, used).transpose() + j.pose * c_pose.transpose();
    for (int i = 0; i < p.size(); ++i) {
      const std::vector<Regressor> regressors = PointRegressors(rings, p.pixels_px[i], camera, t->max_radius_px);
      if (regressors.empty()) continue;
      const Eigen::Matrix<double, 2, Eigen::Dynamic> a =
          PointRows(regressors, p.inverse_sigma[i], k) - hz.middleRows<2>(2 * i);
      const int b = rings ? regressors[0].column : regressors[0].column / 2;
      const double px2 = 1.0 / (p.inverse_sigma[i] * p.inverse_sigma[i]);
      const double m2 = (a * delta).squaredNorm() * px2;
      if (m2 >= miss[b]) {
        miss[b] = m2;
        variance[b] = (a * m_pinv * a.transpose()).trace() * px2 * s2;
      }
      ++count[b];
    }
  }
  const double nan = std::numeric_limits<double>::quiet_NaN();
  t->bin_offset_px.assign(bins, nan);
  t->bin_offset_sigma_px.assign(bins, nan);
  double sum = 0;
  int filled = 0;
  for (int b = 0; b < bins; ++b) {
    if (count[b] == 0) continue;
    const double size = std::sqrt(miss[b]);
    t->bin_offset_px[b] = size;
    t->bin_offset_sigma_px[b] = std::sqrt(variance[b] / (rings ? 1.0 : 2.0));
    sum += size * size;
    ++filled;
    if (size > t->worst_offset_px) {
      t->worst_offset_px = size;
      t->worst_offset_sigma_px = t->bin_offset_sigma_px[b];
      t->worst_bin = BinName(rings, rings ? b : 2 * b, t->max_radius_px);
    }
  }
  t->pattern_rms_px = filled > 0 ? std::sqrt(sum / filled) : 0.0;
}

ResidualStructureTest TestStructure(const Problem& problem, const Normal& normal,
                                    const std::vector<ViewJacobian>& jacobians, const Intrinsics& camera, bool rings) {
  double max_radius_px = 1e-9;
  for (const ViewPoints& p : problem.points) {
    for (const Eigen::Vector2d& x : p.pixels_px) {
      max_radius_px = std::max(max_radius_px, (x - Eigen::Vector2d(camera.cx_px, camera.cy_px)).norm() * (1 + 1e-9));
    }
  }
  ResidualStructureTest t;
  t.binning = rings ? "radius" : "image_cells";
  t.max_radius_px = rings ? max_radius_px : 0.0;
  const BinnedSums sums = BinnedNormal(problem, normal, jacobians, camera, rings, max_radius_px);
  // dSSR and the offsets on M's range (bins without points, or whose offset the model absorbs,
  // leave M rank-deficient).
  const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eigen(sums.m);
  const Eigen::VectorXd lambda = eigen.eigenvalues();
  const double floor = 1e-9 * std::max(lambda.maxCoeff(), 1e-300);
  Eigen::VectorXd offsets = Eigen::VectorXd::Zero(sums.m.rows());
  Eigen::MatrixXd m_pinv = Eigen::MatrixXd::Zero(sums.m.rows(), sums.m.rows());
  double dssr = 0;
  for (int c = 0; c < sums.m.rows(); ++c) {
    if (!(lambda(c) > floor)) continue;
    const Eigen::VectorXd u = eigen.eigenvectors().col(c);
    const double a = u.dot(sums.ztr) / lambda(c);
    offsets += a * u;
    m_pinv += u * u.transpose() / lambda(c);
    dssr += a * u.dot(sums.ztr);
    ++t.dof_pattern;
  }
  const int dof = 2 * problem.NumPoints() - static_cast<int>(std::lround(normal.effective_globals)) -
                  kPose * static_cast<int>(problem.points.size());
  t.dof_residual = dof - t.dof_pattern;
  if (t.dof_pattern == 0 || t.dof_residual <= 0 || !(normal.ssr > dssr)) return t;
  t.f_statistic = (dssr / t.dof_pattern) / ((normal.ssr - dssr) / t.dof_residual);
  t.p_value = FDistributionUpperTail(t.f_statistic, t.dof_pattern, t.dof_residual);
  const double s2 = (normal.ssr - dssr) / t.dof_residual;
  VisibleOffsets(problem, normal, jacobians, camera, rings, sums, offsets, m_pinv, s2, &t);
  return t;
}

}  // namespace

ResidualTests TestResiduals(const Problem& problem, const Normal& normal, const Intrinsics& camera) {
  ResidualTests tests;
  std::vector<ViewJacobian> jacobians(problem.points.size());
  for (size_t v = 0; v < problem.points.size(); ++v) {
    if (!Linearize(problem, v, &jacobians[v])) return tests;  // BuildNormal evaluated every view: not reached
  }
  tests.distribution = TestDistribution(normal, jacobians);
  tests.image_cells = TestStructure(problem, normal, jacobians, camera, false);
  tests.radius = TestStructure(problem, normal, jacobians, camera, true);
  return tests;
}

}  // namespace p4pcal::internal

namespace p4pcal {

int ResidualBin(const ResidualStructureTest& t, const Eigen::Vector2d& px, int width_px, int height_px, double cx_px,
                double cy_px) {
  if (t.binning != "radius") return ImageCell(px, width_px, height_px, internal::kCellCols, internal::kCellRows);
  const double r = (px - Eigen::Vector2d(cx_px, cy_px)).norm();
  if (!(t.max_radius_px > 0) || !(r <= t.max_radius_px)) return -1;
  return internal::RingOf(r, t.max_radius_px);
}

}  // namespace p4pcal
