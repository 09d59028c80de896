#include "p4pcal/budget.h"
#include "p4pcal/covariance.h"

#include <gtest/gtest.h>

#include "p4pcal/estimator.h"
#include "p4pcal/refine.h"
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

TEST(Covariance, APosterioriSigmaAndCorrelation) {
  const SystemDesign seed = testing::Seed();
  const Scene s = NoisyScene(testing::Grid(11, 8, 40), "APosterioriSigmaAndCorrelation");
  const PoseCovariance cov = ComputePoseCovariance(seed.camera, s.target, s.pixels, s.optimum, 0.0).value();
  // sigma_hat from 176 - 6 = 170 degrees of freedom: relative standard error 1/sqrt(2 * 170)
  // = 5.4 %; 4 standard errors around the true 0.3 px.
  EXPECT_NEAR(cov.sigma_px, 0.3, 4 * 0.054 * 0.3);
  const Matrix6d corr = cov.Correlation();
  for (int i = 0; i < 6; ++i) {
    EXPECT_NEAR(corr(i, i), 1.0, 1e-12);
    for (int j = 0; j < 6; ++j) EXPECT_LE(std::abs(corr(i, j)), 1.0 + 1e-12);
  }
  const PoseCovariance fixed = ComputePoseCovariance(seed.camera, s.target, s.pixels, s.optimum, 0.6).value();
  EXPECT_LT((fixed.quantities - 4.0 * ComputePoseCovariance(seed.camera, s.target, s.pixels,
                                                            s.optimum, 0.3).value().quantities).norm(),
            1e-12 * fixed.quantities.norm());
}

TEST(Covariance, FourPointsCannotEstimateSigmaWithoutDegreesOfFreedomButTwoAreEnough) {
  const SystemDesign seed = testing::Seed();
  const Scene s = NoisyScene(seed.target, "FourPoints");
  const StatusOr<PoseCovariance> cov = ComputePoseCovariance(seed.camera, s.target, s.pixels, s.optimum, 0.0);
  ASSERT_TRUE(cov.ok());
  EXPECT_EQ(cov->degrees_of_freedom, 2);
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

}  // namespace
}  // namespace p4pcal
