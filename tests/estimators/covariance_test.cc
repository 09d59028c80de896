// SPDX-License-Identifier: Apache-2.0
#include "p4pcal/analysis/budget.h"
#include "p4pcal/estimators/covariance.h"

#include <gtest/gtest.h>

#include "p4pcal/analysis/design.h"
#include "p4pcal/base/camera.h"
#include "p4pcal/base/pose.h"
#include "p4pcal/base/target.h"
#include "p4pcal/estimators/estimator.h"
#include "p4pcal/estimators/refine.h"
#include "p4pcal/estimators/sensitivity.h"
#include "test_scenes.h"

namespace p4pcal {
namespace {

struct Scene {
  PlanarTarget target;
  Pose truth;
  std::vector<Eigen::Vector2d> pixels;
  Pose optimum;
};

Scene NoisyScene(const PlanarTarget& target, const std::string& name) {
  const SystemDesign seed = testing::Seed();
  auto rng = testing::MakeRng(name);
  Scene s{target, testing::RandomPose(rng), {}, {}};
  s.pixels = testing::Pixels(seed.camera, s.truth, target);
  std::normal_distribution<double> noise(0, 0.3);
  for (auto& p : s.pixels) p += Eigen::Vector2d(noise(rng), noise(rng));
  s.optimum = RefinePose(seed.camera, target, s.pixels, s.truth).value().camera_from_target;
  return s;
}

// ceres::Covariance (DENSE_SVD) and the explicit (J^T J)^-1 agree to 1e-9 relative: both are
// exact inverses of a matrix with condition < 1e8, so they differ by ~1e-16 * 1e8.
TEST(Covariance, CeresMatchesExplicitInverse) {
  const SystemDesign seed = testing::Seed();
  for (const PlanarTarget& target : {seed.target, testing::Grid(9, 6, 50)}) {
    const Scene s = NoisyScene(target, "CeresMatchesExplicitInverse" + std::to_string(target.size()));
    for (double sigma : {0.3, 0.0}) {
      if (sigma == 0.0 && target.size() == 4) continue;  // covered below
      const PoseCovariance ceres_cov = ComputePoseCovariance(seed.camera, target, s.pixels, s.optimum,
                                                             sigma, CovarianceMethod::kCeres).value();
      const PoseCovariance eigen_cov = ComputePoseCovariance(seed.camera, target, s.pixels, s.optimum,
                                                             sigma, CovarianceMethod::kEigen).value();
      EXPECT_LT((ceres_cov.parameters - eigen_cov.parameters).norm(), 1e-9 * eigen_cov.parameters.norm());
      EXPECT_LT((ceres_cov.quantities - eigen_cov.quantities).norm(), 1e-9 * eigen_cov.quantities.norm());
      EXPECT_EQ(ceres_cov.sigma_estimated, sigma == 0.0);
      EXPECT_EQ(ceres_cov.degrees_of_freedom, 2 * target.size() - 6);
    }
  }
}

// sigma_hat from 176 - 6 = 170 degrees of freedom: relative standard error 1/sqrt(2 * 170) =
// 5.4 %, 4 of them around the true 0.3 px; a fixed sigma scales the covariance as sigma^2.
TEST(Covariance, APosterioriSigma) {
  const SystemDesign seed = testing::Seed();
  const Scene s = NoisyScene(testing::Grid(11, 8, 40), "APosterioriSigmaAndCorrelation");
  const PoseCovariance cov = ComputePoseCovariance(seed.camera, s.target, s.pixels, s.optimum, 0.0).value();
  EXPECT_NEAR(cov.sigma_px, 0.3, 4 * 0.054 * 0.3);
  const PoseCovariance fixed = ComputePoseCovariance(seed.camera, s.target, s.pixels, s.optimum, 0.6).value();
  EXPECT_LT((fixed.quantities - 4.0 * ComputePoseCovariance(seed.camera, s.target, s.pixels,
                                                            s.optimum, 0.3).value().quantities).norm(),
            1e-12 * fixed.quantities.norm());
}

// The predicted correlations are the measured ones: over 4000 seeded refinements of the seed
// square at (30, 5, 5) deg (correlations up to 0.69 in magnitude), each sample correlation
// has standard error (1 - rho^2) / sqrt(N); 4 of them, plus 0.01 for the linearisation.
TEST(Covariance, CorrelationsMatchMonteCarlo) {
  const SystemDesign seed = testing::Seed();
  const Pose truth = testing::SeedPose(30, 5, 5);
  const auto pixels = testing::Pixels(seed.camera, truth, seed.target);
  const Matrix6d predicted = ComputePoseCovariance(seed.camera, seed.target, pixels, truth, 0.3).value().Correlation();
  auto rng = testing::MakeRng("CorrelationsMatchMonteCarlo");
  std::normal_distribution<double> noise(0, 0.3);
  const int trials = 4000;
  std::vector<Vector6d> q(trials);
  Vector6d mean = Vector6d::Zero();
  for (int t = 0; t < trials; ++t) {
    auto noisy = pixels;
    for (auto& p : noisy) p += Eigen::Vector2d(noise(rng), noise(rng));
    q[t] = EstimatePose(seed.camera, seed.target, noisy).value().Quantities();
    mean += q[t] / trials;
  }
  Matrix6d cov = Matrix6d::Zero();
  for (const Vector6d& v : q) cov += (v - mean) * (v - mean).transpose() / (trials - 1);
  double strongest = 0;
  for (int i = 0; i < 6; ++i) {
    for (int j = i + 1; j < 6; ++j) {
      const double measured = cov(i, j) / std::sqrt(cov(i, i) * cov(j, j));
      const double rho = predicted(i, j);
      EXPECT_NEAR(measured, rho, 4 * (1 - rho * rho) / std::sqrt(trials) + 0.01) << i << "," << j;
      strongest = std::max(strongest, std::abs(rho));
    }
  }
  EXPECT_GT(strongest, 0.5);  // a coupling strong enough to be tested
}

// Four points leave 2n - 6 = 2 degrees of freedom: SSR / sigma^2 at the optimum is chi-square
// with 2, whose mean is 2 and whose 95 % point is 5.99. Over 4000 seeded trials the mean is
// 2 +- 4 x 2 / sqrt(4000) and the exceedance 5 % +- 4 x 0.34 %.
TEST(Covariance, FourPointsLeaveTwoDegreesOfFreedom) {
  const SystemDesign seed = testing::Seed();
  const Pose truth = testing::SeedPose(20, 8, -4);
  const auto pixels = testing::Pixels(seed.camera, truth, seed.target);
  auto rng = testing::MakeRng("FourPointsLeaveTwoDegreesOfFreedom");
  std::normal_distribution<double> noise(0, 0.3);
  const int trials = 4000;
  double sum = 0;
  int above = 0;
  for (int t = 0; t < trials; ++t) {
    auto noisy = pixels;
    for (auto& p : noisy) p += Eigen::Vector2d(noise(rng), noise(rng));
    const Pose optimum = EstimatePose(seed.camera, seed.target, noisy).value().camera_from_target;
    const PoseCovariance cov = ComputePoseCovariance(seed.camera, seed.target, noisy, optimum, 0.0).value();
    ASSERT_EQ(cov.degrees_of_freedom, 2);
    const double chi2 = cov.sigma_px * cov.sigma_px * cov.degrees_of_freedom / (0.3 * 0.3);
    sum += chi2;
    above += chi2 > 5.991;
  }
  EXPECT_NEAR(sum / trials, 2.0, 4 * 2.0 / std::sqrt(trials));
  EXPECT_NEAR(static_cast<double>(above) / trials, 0.05, 4 * std::sqrt(0.05 * 0.95 / trials));
}

TEST(Covariance, DegenerateGeometryIsReported) {
  const SystemDesign seed = testing::Seed();
  // Four points on a line: the rotation about that line is unobservable.
  const PlanarTarget line = MakePointsTarget({{-200, 0}, {-50, 0}, {100, 0}, {200, 0}}).value();
  const Pose pose = testing::SeedPose(5, 3, 3);
  const auto pixels = testing::Pixels(seed.camera, pose, line);
  const StatusOr<PoseCovariance> cov = ComputePoseCovariance(seed.camera, line, pixels, pose, 0.3);
  ASSERT_FALSE(cov.ok());
  EXPECT_NE(cov.status().message().find("degenerate geometry"), std::string::npos) << cov.status().message();
}

// Noise-free points (exact projections: the residuals are rounding, ~1e-10 px): the estimated
// sigma would be ~0 and the covariance with it; it is an error naming the cause and what to give,
// not "J^T J is singular" (before: the whitening divided by a zero sigma) nor a covariance of 0.
// A given sigma gives the covariance of that sigma.
TEST(Covariance, NoiseFreePointsNameTheMissingSigma) {
  const SystemDesign seed = testing::Seed();
  for (const PlanarTarget& target : {seed.target, testing::Grid(9, 6, 50)}) {
    const Pose pose = testing::SeedPose(5, 3, 3);
    const auto pixels = testing::Pixels(seed.camera, pose, target);
    for (RobustLoss loss : {RobustLoss::kNone, RobustLoss::kHuber}) {
      CovarianceOptions options;
      options.loss = loss;
      const StatusOr<PoseCovariance> cov = ComputePoseCovariance(seed.camera, target, pixels, pose, options);
      ASSERT_FALSE(cov.ok()) << target.size();
      EXPECT_NE(cov.status().message().find("noise-free"), std::string::npos) << cov.status().message();
      EXPECT_NE(cov.status().message().find("give the pixel sigma"), std::string::npos) << cov.status().message();
      EXPECT_EQ(cov.status().message().find("singular"), std::string::npos) << cov.status().message();
    }
    const PoseCovariance given = ComputePoseCovariance(seed.camera, target, pixels, pose, 0.2).value();
    EXPECT_GT(given.Sigmas().minCoeff(), 0.0);
  }
}

// Linearisation against central differences of the refinement itself. h = 1e-3 px, 1e-3 mm and
// 1e-6 relative for intrinsics; the refinement converges to ~1e-12 relative, so the difference
// quotient carries ~1e-12 |q| / h of noise: 1e-5 of each row's largest entry.
TEST(Covariance, SensitivitiesMatchCentralDifferences) {
  const SystemDesign seed = testing::Seed();
  auto rng = testing::MakeRng("SensitivitiesMatchCentralDifferences");
  Intrinsics camera = seed.camera;
  camera.distortion = {-0.05, 0.01, 0.0002, -0.0001, 0.0};
  const PlanarTarget target = testing::Grid(4, 3, 120);
  const Pose truth = testing::RandomPose(rng);
  const auto pixels = testing::Pixels(camera, truth, target);
  const RefinedSensitivity lin = LinearizeRefinedPose(camera, target, truth).value();
  RefineOptions options;
  options.refine_mirror = false;
  auto q_of = [&](const Intrinsics& c, const PlanarTarget& t, const std::vector<Eigen::Vector2d>& p) {
    const Pose r = RefinePose(c, t, p, truth, options).value().camera_from_target;
    Vector6d q;
    q << AttitudeFromRotation(r.rotation).Vector(), r.translation_mm;
    return q;
  };
  auto check = [&](const Matrix6Xd& analytic, int column, const Vector6d& numeric) {
    for (int q = 0; q < 6; ++q) {
      EXPECT_NEAR(analytic(q, column), numeric(q), 1e-5 * analytic.row(q).cwiseAbs().maxCoeff())
          << "quantity " << q << " column " << column;
    }
  };
  for (int j = 0; j < 2 * target.size(); ++j) {
    auto plus = pixels, minus = pixels;
    plus[j / 2](j % 2) += 1e-3;
    minus[j / 2](j % 2) -= 1e-3;
    check(lin.pixels, j, (q_of(camera, target, plus) - q_of(camera, target, minus)) / 2e-3);
    PlanarTarget tp = target, tm = target;
    tp.points_mm[j / 2](j % 2) += 1e-3;
    tm.points_mm[j / 2](j % 2) -= 1e-3;
    check(lin.target_points, j, (q_of(camera, tp, pixels) - q_of(camera, tm, pixels)) / 2e-3);
  }
  const Matrix6Xd intrinsics = lin.intrinsics;
  for (int j = 0; j < kNumIntrinsicParameters; ++j) {
    IntrinsicParameters p = camera.Parameters(), m = camera.Parameters();
    const double h = j < 4 ? 1e-3 : 1e-6;
    p[j] += h;
    m[j] -= h;
    Intrinsics cp = camera, cm = camera;
    cp.SetParameters(p);
    cm.SetParameters(m);
    check(intrinsics, j, (q_of(cp, target, pixels) - q_of(cm, target, pixels)) / (2 * h));
  }
}

TEST(Covariance, IntrinsicsCovarianceIsPropagated) {
  const SystemDesign seed = testing::Seed();
  const Pose pose = testing::SeedPose(30, 5, 5);
  IntrinsicsCovariance cov_i = IntrinsicsCovariance::Zero();
  cov_i(2, 2) = cov_i(3, 3) = 100.0;  // 10 px principal point sigma
  const Matrix6d added = PropagateIntrinsicsCovariance(seed.camera, seed.target, pose, cov_i).value();
  // Against the budget's principal point row for `refined`: the RSS of the two signed
  // single-axis effects equals sqrt of the propagated variance.
  ErrorSources x_only, y_only;
  x_only.principal_point_px = {10, 0};
  y_only.principal_point_px = {0, 10};
  const double ax = ComputeBudget(Estimator::kRefined, seed.camera, seed.target, pose, x_only)
                        ->term(BudgetSource::kPrincipalPoint).first_order(0);
  const double ay = ComputeBudget(Estimator::kRefined, seed.camera, seed.target, pose, y_only)
                        ->term(BudgetSource::kPrincipalPoint).first_order(0);
  EXPECT_NEAR(std::sqrt(added(0, 0)), std::hypot(ax, ay), 1e-9 * std::hypot(ax, ay));
  EXPECT_FALSE(PropagateIntrinsicsCovariance(seed.camera, seed.target, pose,
                                             cov_i * std::nan("")).ok());
}

// Per-trial refinement of noisy pixels, and the sample covariance of the pose quantities.
Matrix6d MonteCarloCovariance(const Intrinsics& camera, const PlanarTarget& target, const Pose& truth,
                              const std::vector<Eigen::Vector2d>& mean_pixels, const std::vector<double>& sigmas_px,
                              const RefineOptions& options, bool per_point, int trials, const std::string& name) {
  auto rng = testing::MakeRng(name);
  std::normal_distribution<double> unit(0, 1);
  std::vector<Vector6d> q(trials);
  Vector6d mean = Vector6d::Zero();
  for (int t = 0; t < trials; ++t) {
    auto noisy = mean_pixels;
    for (int i = 0; i < target.size(); ++i) noisy[i] += sigmas_px[i] * Eigen::Vector2d(unit(rng), unit(rng));
    const Pose r =
        RefinePose(camera, target, noisy, truth, options, per_point ? &sigmas_px : nullptr).value().camera_from_target;
    q[t] << AttitudeFromRotation(r.rotation).Vector(), r.translation_mm;
    mean += q[t] / trials;
  }
  Matrix6d cov = Matrix6d::Zero();
  for (const Vector6d& v : q) cov += (v - mean) * (v - mean).transpose() / (trials - 1);
  return cov;
}

// Issue 8: the covariance is weighted as the refinement is. Half the grid at 0.1 px, half at
// 1.0 px: the weighted covariance matches ceres::Covariance (1e-9, as above) and a Monte Carlo of
// the weighted refinement. A sample variance of N = 2000 draws has relative standard error
// sqrt(2 / N) = 3.2 %: 4 of them (12.6 %) is the tolerance; the unweighted covariance (one sigma,
// the RMS of the two) is off by far more than that, so the test tells the two apart.
TEST(Covariance, PerPointSigmasWeightTheCovarianceAsTheRefinement) {
  const SystemDesign seed = testing::Seed();
  const PlanarTarget grid = testing::Grid(9, 6, 50);
  const Pose truth = testing::SeedPose(25, 10, -5);
  const auto pixels = testing::Pixels(seed.camera, truth, grid);
  std::vector<double> sigmas(grid.size());
  for (int i = 0; i < grid.size(); ++i) sigmas[i] = grid.points_mm[i](0) < 0 ? 0.1 : 1.0;
  CovarianceOptions options;
  options.point_sigmas_px = sigmas;
  const PoseCovariance ceres_cov = ComputePoseCovariance(seed.camera, grid, pixels, truth, options).value();
  options.method = CovarianceMethod::kEigen;
  const PoseCovariance eigen_cov = ComputePoseCovariance(seed.camera, grid, pixels, truth, options).value();
  EXPECT_LT((ceres_cov.quantities - eigen_cov.quantities).norm(), 1e-9 * eigen_cov.quantities.norm());
  EXPECT_FALSE(ceres_cov.sigma_estimated);
  EXPECT_EQ(ceres_cov.sigma_px, 0.0);
  RefineOptions refine;
  refine.refine_mirror = false;
  const int trials = 2000;
  const Matrix6d measured = MonteCarloCovariance(seed.camera, grid, truth, pixels, sigmas, refine, true, trials,
                                                 "PerPointSigmasWeightTheCovariance");
  const double tolerance = 4 * std::sqrt(2.0 / trials);
  const PoseCovariance unweighted =
      ComputePoseCovariance(seed.camera, grid, pixels, truth, std::sqrt((0.01 + 1.0) / 2)).value();
  double largest_unweighted_error = 0;
  for (int q = 0; q < 6; ++q) {
    EXPECT_NEAR(measured(q, q) / ceres_cov.quantities(q, q), 1.0, tolerance) << "quantity " << q;
    largest_unweighted_error = std::max(largest_unweighted_error, std::abs(unweighted.quantities(q, q) / ceres_cov.quantities(q, q) - 1));
  }
  EXPECT_GT(largest_unweighted_error, 3 * tolerance);
  // Contradictory or wrong-sized options are errors naming them.
  options.pixel_sigma_px = 0.3;
  EXPECT_NE(ComputePoseCovariance(seed.camera, grid, pixels, truth, options).status().message().find("not both"),
            std::string::npos);
  options.pixel_sigma_px = 0;
  options.point_sigmas_px.pop_back();
  EXPECT_NE(ComputePoseCovariance(seed.camera, grid, pixels, truth, options).status().message().find("one sigma per point"),
            std::string::npos);
}

// Issue 8: with a robust loss the covariance is the M-estimator's (sandwich) one. Twelve of the
// 54 points carry gross errors (8-15 px): Huber at 1 px = 3.3 sigma nearly ignores them, so the
// pose is as precise as from the 42 good points, and the least-squares covariance of all 54
// (under-stated by ~54/42 in variance) would fail. N = 4000 trials: 4 standard errors of a
// sample variance are 4 sqrt(2 / N) = 8.9 %; the linearisation about the noise-free optimum adds
// O(sigma / outlier) = 3 % at most (the outliers' weight k/|z| varies with their noise).
TEST(Covariance, RobustLossCovarianceMatchesMonteCarloWithOutliers) {
  const SystemDesign seed = testing::Seed();
  const PlanarTarget grid = testing::Grid(9, 6, 50);
  const Pose truth = testing::SeedPose(-20, 8, 12);
  auto pixels = testing::Pixels(seed.camera, truth, grid);
  auto rng = testing::MakeRng("RobustLossOutliers");
  std::uniform_real_distribution<double> size(8, 15), angle(0, 2 * kPi);
  for (int i = 0; i < grid.size(); i += 4) {
    if (i / 4 >= 12) break;
    const double a = angle(rng);
    pixels[i] += size(rng) * Eigen::Vector2d(std::cos(a), std::sin(a));
  }
  RefineOptions refine;
  refine.refine_mirror = false;
  refine.loss = RobustLoss::kHuber;
  refine.loss_scale_px = 1.0;
  refine.pixel_sigma_px = 0.3;
  const Pose optimum = RefinePose(seed.camera, grid, pixels, truth, refine).value().camera_from_target;
  const PoseCovariance robust =
      ComputePoseCovariance(seed.camera, grid, pixels, optimum, CovarianceOptionsFor(refine)).value();
  const int trials = 4000;
  const Matrix6d measured = MonteCarloCovariance(seed.camera, grid, truth, pixels, std::vector<double>(grid.size(), 0.3),
                                                 refine, false, trials, "RobustLossCovariance");
  const double tolerance = 4 * std::sqrt(2.0 / trials) + 0.03;
  const PoseCovariance least_squares = ComputePoseCovariance(seed.camera, grid, pixels, optimum, 0.3).value();
  double largest_least_squares_error = 0;
  for (int q = 0; q < 6; ++q) {
    EXPECT_NEAR(measured(q, q) / robust.quantities(q, q), 1.0, tolerance) << "quantity " << q;
    largest_least_squares_error =
        std::max(largest_least_squares_error, std::abs(least_squares.quantities(q, q) / measured(q, q) - 1));
  }
  EXPECT_GT(largest_least_squares_error, tolerance);
  // The robust scale: 1.4826 MAD of the residual coordinates. With the 24 outlier coordinates
  // of 108 above the median, the median is the 0.64 quantile of the 84 good |r|, 0.92 sigma:
  // sigma_hat = 1.36 sigma x the dof factor 1.03 (+-7 % for 84 draws); least squares would
  // give the outliers' RMS, ~5 sigma.
  auto noisy = pixels;
  std::normal_distribution<double> noise(0, 0.3);
  for (auto& p : noisy) p += Eigen::Vector2d(noise(rng), noise(rng));
  RefineOptions estimate = refine;
  estimate.pixel_sigma_px = 0;
  estimate.loss_scale_px = 0.3 * 3.3;  // the same loss in px: the residuals are weighted by 1 px
  const Pose at = RefinePose(seed.camera, grid, noisy, truth, estimate).value().camera_from_target;
  const PoseCovariance scale = ComputePoseCovariance(seed.camera, grid, noisy, at, CovarianceOptionsFor(estimate)).value();
  EXPECT_TRUE(scale.sigma_estimated);
  EXPECT_NEAR(scale.sigma_px / 0.3, 1.36 * 1.03, 3 * 0.07 * 1.4);
}

}  // namespace
}  // namespace p4pcal
