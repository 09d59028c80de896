// SPDX-License-Identifier: Apache-2.0
// mrcal's splined stereographic model (base/splined_model.h): its projection against mrcal 2.2's
// own (Debian's python3-mrcal, tests/oracles/mrcal_project.py; skipped where it is not installed),
// its unprojection, its name and limits.
#include "p4pcal/base/splined_model.h"

#include <cmath>
#include <cstdio>
#include <fstream>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include <ceres/jet.h>
#include <gtest/gtest.h>

#include "p4pcal/base/io.h"
#include "test_cli.h"
#include "test_scenes.h"

namespace p4pcal {
namespace {

// Knots of a smooth, lens-like correction with a ripple (up to about 2 % of u), fx fy cx cy first.
std::vector<double> Parameters(const SplinedModel& m, std::mt19937_64& rng) {
  std::uniform_real_distribution<double> noise(-0.004, 0.004);
  std::vector<double> p = {1180.5, 1177.25, 959.7, 601.3};
  for (int y = 0; y < m.ny; ++y) {
    for (int x = 0; x < m.nx; ++x) {
      const double ux = (x - (m.nx - 1) / 2.0) / m.KnotsPerU(), uy = (y - (m.ny - 1) / 2.0) / m.KnotsPerU();
      p.push_back(-0.01 * ux * (ux * ux + uy * uy) + noise(rng));
      p.push_back(-0.01 * uy * (ux * ux + uy * uy) + noise(rng));
    }
  }
  return p;
}

// Points across the model's field, 0.3 .. 30 m away.
std::vector<Eigen::Vector3d> PointsInTheField(const SplinedModel& m, std::mt19937_64& rng, int n) {
  const double half = 0.92 * m.fov_x_deg / 2 * M_PI / 180;
  std::uniform_real_distribution<double> angle(-half, half), range(300, 30000);
  std::vector<Eigen::Vector3d> points;
  for (int i = 0; i < n; ++i) {
    const double ax = angle(rng), ay = angle(rng) * m.ny / m.nx;
    points.push_back(range(rng) * Eigen::Vector3d(std::sin(ax), std::sin(ay) * std::cos(ax), std::cos(ax) * std::cos(ay)).normalized());
  }
  return points;
}

// mrcal's projections of `points` (and with `unproject`, its bearings of them): empty when the
// oracle is not installed.
std::vector<Eigen::VectorXd> Mrcal(const SplinedModel& m, const std::vector<double>& p, const std::vector<Eigen::Vector3d>& points,
                                   bool unproject) {
  const std::string dir = testing::TempDir("splined_oracle").string();
  std::ofstream in(dir + "/in.txt");
  in << m.Name() << "\n";
  for (double v : p) in << FormatNumber(v) << " ";
  in << "\n";
  for (const Eigen::Vector3d& x : points) in << FormatNumber(x(0)) << " " << FormatNumber(x(1)) << " " << FormatNumber(x(2)) << "\n";
  in.close();
  const testing::RunResult r = testing::Shell("/usr/bin/python3 " + std::string(P4PCAL_SOURCE_DIR) + "/tests/oracles/mrcal_project.py " +
                                              (unproject ? "--unproject" : "") + " < " + dir + "/in.txt");
  std::vector<Eigen::VectorXd> rows;
  if (r.exit_code != 0) return rows;
  std::istringstream out(r.output);
  for (std::string line; std::getline(out, line);) {
    std::istringstream fields(line);
    std::vector<double> v;
    for (double x; fields >> x;) v.push_back(x);
    rows.push_back(Eigen::Map<Eigen::VectorXd>(v.data(), v.size()));
  }
  return rows;
}

// Bit-compatible with mrcal: the same arithmetic in another order, so to rounding (1e-6 px is the
// issue's floor; the pixels are ~1e3, so 1e-9 px is a few hundred ulps).
TEST(SplinedModel, ProjectsAsMrcalDoes) {
  for (const SplinedModel m : {SplinedModel{3, 16, 12, 120}, SplinedModel{2, 11, 9, 100}, SplinedModel{3, 30, 20, 170}}) {
    std::mt19937_64 rng = testing::MakeRng("Splined" + m.Name());
    const std::vector<double> p = Parameters(m, rng);
    const std::vector<Eigen::Vector3d> points = PointsInTheField(m, rng, 500);
    const std::vector<Eigen::VectorXd> theirs = Mrcal(m, p, points, true);
    if (theirs.empty()) GTEST_SKIP() << "mrcal (python3-mrcal) is not installed: scripts/install-deps.sh installs it";
    ASSERT_EQ(theirs.size(), 2 * points.size());
    double worst = 0, worst_bearing = 0;
    for (size_t i = 0; i < points.size(); ++i) {
      Eigen::Vector2d q;
      ASSERT_TRUE(ProjectSplined<double>(m, p.data(), points[i], &q));
      worst = std::max(worst, (q - theirs[i].head<2>()).norm());
      // mrcal's unprojection of its pixel, against p4pcal's: the same ray (1e-9 rad: Newton to 1e-10 px).
      const StatusOr<Eigen::Vector3d> b = UnprojectSplined(m, p.data(), q);
      ASSERT_TRUE(b.ok()) << b.status().message();
      worst_bearing = std::max(worst_bearing, (*b - theirs[points.size() + i].head<3>()).norm());
      EXPECT_LT((*b - points[i].normalized()).norm(), 1e-9) << m.Name();
    }
    EXPECT_LT(worst, 1e-9) << m.Name();
    EXPECT_LT(worst_bearing, 1e-9) << m.Name();
  }
}

// The template takes Ceres Jets: its derivatives by point and by knot against central differences
// (h = 1e-6 of a point of ~1e3 mm, 1e-7 of a knot; the patch is a cubic: error ~h^2, well below 1e-5).
TEST(SplinedModel, JetDerivativesMatchFiniteDifferences) {
  const SplinedModel m{3, 16, 12, 120};
  std::mt19937_64 rng = testing::MakeRng("SplinedJets");
  const std::vector<double> p = Parameters(m, rng);
  using Jet = ceres::Jet<double, 3>;
  for (const Eigen::Vector3d& x : PointsInTheField(m, rng, 50)) {
    const Eigen::Matrix<Jet, 3, 1> xj(Jet(x(0), 0), Jet(x(1), 1), Jet(x(2), 2));
    Eigen::Matrix<Jet, 2, 1> qj;
    ASSERT_TRUE((ProjectSplined<Jet, double>(m, p.data(), xj, &qj)));
    for (int k = 0; k < 3; ++k) {
      Eigen::Vector3d a = x, b = x;
      const double h = 1e-6 * x.norm();
      a(k) += h;
      b(k) -= h;
      Eigen::Vector2d qa, qb;
      ProjectSplined<double>(m, p.data(), a, &qa);
      ProjectSplined<double>(m, p.data(), b, &qb);
      const Eigen::Vector2d numeric = (qa - qb) / (2 * h);
      EXPECT_NEAR(qj(0).v(k), numeric(0), 1e-5 * (1 + std::abs(numeric(0))));
      EXPECT_NEAR(qj(1).v(k), numeric(1), 1e-5 * (1 + std::abs(numeric(1))));
    }
  }
}

// The knots' derivatives the calibration uses (SplinedPatchOf's weights: d q_x / d knot = fx w_x w_y
// at the patch's knots, SplinedKnotIndex) against Ceres Jets through the projection: the same
// numbers to rounding (both are the same polynomial's coefficients).
TEST(SplinedModel, KnotDerivativesAreThePatchWeights) {
  const SplinedModel m{3, 9, 7, 100};
  std::mt19937_64 rng = testing::MakeRng("SplinedKnotWeights");
  const std::vector<double> p = Parameters(m, rng);
  const int n = 2 * m.nx * m.ny;
  using Jet = ceres::Jet<double, 126>;
  ASSERT_EQ(n, 126);
  std::vector<Jet> knots(n);
  for (int k = 0; k < n; ++k) knots[k] = Jet(p[4 + k], k);
  for (const Eigen::Vector3d& x : PointsInTheField(m, rng, 50)) {
    Eigen::Matrix<Jet, 2, 1> q;
    ASSERT_TRUE((ProjectSplined<Jet, double, Jet>(m, p.data(), knots.data(), x.cast<Jet>(), &q)));
    SplinedPatch<double> patch;
    ASSERT_TRUE(SplinedPatchOf(m, x, &patch));
    Eigen::Matrix<double, 2, 126> expected = Eigen::Matrix<double, 2, 126>::Zero();
    for (int row = 0; row < 4; ++row) {
      for (int col = 0; col < 4; ++col) {
        const int k = SplinedKnotIndex(m, patch.x0, patch.y0, col, row);
        expected(0, k) = p[0] * patch.wx[col] * patch.wy[row];
        expected(1, k + 1) = p[1] * patch.wx[col] * patch.wy[row];
      }
    }
    EXPECT_LT((expected.row(0) - q(0).v.transpose()).cwiseAbs().maxCoeff(), 1e-12 * p[0]);
    EXPECT_LT((expected.row(1) - q(1).v.transpose()).cwiseAbs().maxCoeff(), 1e-12 * p[1]);
  }
}

TEST(SplinedModel, NamesLimitsAndTheEdgeOfTheKnots) {
  const SplinedModel m = SplinedModel::Parse("LENSMODEL_SPLINED_STEREOGRAPHIC_order=3_Nx=30_Ny=20_fov_x_deg=170").value();
  EXPECT_EQ(m.order, 3);
  EXPECT_EQ(m.NumParameters(), 4 + 2 * 30 * 20);
  EXPECT_EQ(m.Name(), "LENSMODEL_SPLINED_STEREOGRAPHIC_order=3_Nx=30_Ny=20_fov_x_deg=170");
  EXPECT_EQ(SplinedModel::Parse("LENSMODEL_SPLINED_STEREOGRAPHIC_order=4_Nx=30_Ny=20_fov_x_deg=170").status().message(),
            "LENSMODEL_SPLINED_STEREOGRAPHIC_order=4_Nx=30_Ny=20_fov_x_deg=170: order: must be 2 or 3, got 4");
  EXPECT_FALSE(SplinedModel::Parse("LENSMODEL_SPLINED_STEREOGRAPHIC_order=3_Nx=3_Ny=20_fov_x_deg=170").ok());
  EXPECT_FALSE(SplinedModel::Parse("LENSMODEL_SPLINED_STEREOGRAPHIC_order=3_Nx=30_Ny=20_fov_x_deg=400").ok());
  EXPECT_FALSE(SplinedModel::Parse("LENSMODEL_OPENCV8").ok());
  // mrcal's names hold whole degrees: mrcal 2.2 cannot parse fov_x_deg=81.5.
  EXPECT_NE(SplinedModel::Parse("LENSMODEL_SPLINED_STEREOGRAPHIC_order=3_Nx=7_Ny=6_fov_x_deg=81.5").status().message().find(
                "whole number of degrees"),
            std::string::npos);
  // A pixel far beyond the field the knots span: a named failure, not an extrapolated ray.
  std::mt19937_64 rng = testing::MakeRng("SplinedEdge");
  const SplinedModel small{3, 16, 12, 60};
  const std::vector<double> p = Parameters(small, rng);
  const StatusOr<Eigen::Vector3d> far = UnprojectSplined(small, p.data(), Eigen::Vector2d(-3000, 601));
  ASSERT_FALSE(far.ok());
  EXPECT_NE(far.status().message().find("outside the splined model's knots"), std::string::npos) << far.status().message();
}

}  // namespace
}  // namespace p4pcal
