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

// The nested fit's normal matrix M = Z^T (I - H) Z (H by the Schur complement: the poses
// eliminated per view) and Z^T r over the views, from their Jacobians. Z is sparse (a point is in
// one bin): its products are accumulated per point.
void BinnedNormal(const Problem& problem, const Normal& normal, const std::vector<ViewJacobian>& jacobians,
                  const Intrinsics& camera, bool rings, double max_radius_px, Eigen::MatrixXd* ztz, Eigen::MatrixXd* m,
                  Eigen::VectorXd* ztr) {
  const int k = rings ? kRings : 2 * kCellCols * kCellRows;
  const int g = static_cast<int>(normal.columns.size());
  Eigen::MatrixXd q = Eigen::MatrixXd::Zero(k, k), e = Eigen::MatrixXd::Zero(k, g);
  *ztz = Eigen::MatrixXd::Zero(k, k);
  *ztr = Eigen::VectorXd::Zero(k);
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
        (*ztr)(r.column) += wx * j.residuals(2 * i) + wy * j.residuals(2 * i + 1);
        for (const Regressor& s : regressors) {
          (*ztz)(r.column, s.column) += (wx * s.dx + wy * s.dy) * p.inverse_sigma[i];
        }
      }
    }
    q += b_pose * normal.v_inverse[v] * b_pose.transpose();
    e += b_global - b_pose * normal.v_inverse[v] * normal.w[v].transpose();
  }
  *m = *ztz - q - e * normal.schur_inverse * e.transpose();
}

// The offsets' size per bin with points (px: the regressors are px offsets): RMS, worst, and per
// bin with its standard error from `variance` (diag of sigma^2 M^+), the worst's too: where the model
// itself nearly spans a bin (a splined lens's knots can take up a bin's offset) the offset is large
// and so is its error (a fisheye set's spline: 5.1 px beside 0.16 px residuals).
void OffsetSizes(const Eigen::VectorXd& offsets, const Eigen::VectorXd& variance, const Eigen::MatrixXd& ztz,
                 bool rings, ResidualStructureTest* t) {
  const int step = rings ? 1 : 2;
  const double nan = std::numeric_limits<double>::quiet_NaN();
  t->bin_offset_px.assign(offsets.size() / step, nan);
  t->bin_offset_sigma_px.assign(offsets.size() / step, nan);
  double sum = 0;
  int bins = 0;
  for (int b = 0; b < offsets.size(); b += step) {
    if (!(ztz(b, b) > 0)) continue;
    const double size = rings ? std::abs(offsets(b)) : std::hypot(offsets(b), offsets(b + 1));
    t->bin_offset_px[b / step] = size;
    t->bin_offset_sigma_px[b / step] = std::sqrt(rings ? variance(b) : 0.5 * (variance(b) + variance(b + 1)));
    sum += size * size;
    ++bins;
    if (size > t->worst_offset_px) {
      t->worst_offset_px = size;
      t->worst_offset_sigma_px = t->bin_offset_sigma_px[b / step];
      t->worst_bin = BinName(rings, b, t->max_radius_px);
    }
  }
  t->pattern_rms_px = bins > 0 ? std::sqrt(sum / bins) : 0.0;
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
  Eigen::MatrixXd ztz, m;
  Eigen::VectorXd ztr;
  BinnedNormal(problem, normal, jacobians, camera, rings, max_radius_px, &ztz, &m, &ztr);
  // dSSR and the offsets on M's range (bins without points, or whose offset the model absorbs,
  // leave M rank-deficient).
  const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eigen(m);
  const Eigen::VectorXd lambda = eigen.eigenvalues();
  const double floor = 1e-9 * std::max(lambda.maxCoeff(), 1e-300);
  Eigen::VectorXd offsets = Eigen::VectorXd::Zero(m.rows()), pseudo_inverse_diagonal = offsets;
  double dssr = 0;
  for (int c = 0; c < m.rows(); ++c) {
    if (!(lambda(c) > floor)) continue;
    const Eigen::VectorXd u = eigen.eigenvectors().col(c);
    const double a = u.dot(ztr) / lambda(c);
    offsets += a * u;
    pseudo_inverse_diagonal += u.cwiseAbs2() / lambda(c);
    dssr += a * u.dot(ztr);
    ++t.dof_pattern;
  }
  const int dof = 2 * problem.NumPoints() - static_cast<int>(std::lround(normal.effective_globals)) -
                  kPose * static_cast<int>(problem.points.size());
  t.dof_residual = dof - t.dof_pattern;
  if (t.dof_pattern == 0 || t.dof_residual <= 0 || !(normal.ssr > dssr)) return t;
  t.f_statistic = (dssr / t.dof_pattern) / ((normal.ssr - dssr) / t.dof_residual);
  t.p_value = FDistributionUpperTail(t.f_statistic, t.dof_pattern, t.dof_residual);
  const double s2 = (normal.ssr - dssr) / t.dof_residual;
  OffsetSizes(offsets, s2 * pseudo_inverse_diagonal, ztz, rings, &t);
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
