// SPDX-License-Identifier: Apache-2.0
#include "p4pcal/analysis/budget.h"

#include <gtest/gtest.h>

#include <tuple>

#include "p4pcal/analysis/design.h"
#include "p4pcal/base/camera.h"
#include "p4pcal/base/pose.h"
#include "p4pcal/base/target.h"
#include "p4pcal/estimators/covariance.h"
#include "p4pcal/estimators/estimator.h"
#include "p4pcal/estimators/sensitivity.h"
#include "test_scenes.h"

namespace p4pcal {
namespace {

Intrinsics DistortedSeedCamera() {
  Intrinsics camera = testing::Seed().camera;
  camera.distortion = {-0.08, 0.02, 0.0005, -0.0003, 0.0};
  return camera;
}

Vector6d Quantities(Estimator e, const Intrinsics& camera, const PlanarTarget& target,
                    const std::vector<Eigen::Vector2d>& pixels) {
  return EstimatePose(camera, target, pixels, EstimatorOptionsFor(e)).value().Quantities();
}

// Sensitivity to pixels through a distorted camera (undistortion chained in) against central
// differences of the whole estimator: h = 1e-3 px on pixels ~1e3, truncation ~h^2 |q'''| is
// negligible and rounding eps |q| / h ~ 1e-10 |q|; 1e-6 of each row's largest entry.
TEST(Budget, PixelSensitivityMatchesCentralDifferences) {
  const Intrinsics camera = DistortedSeedCamera();
  auto rng = testing::MakeRng("PixelSensitivityMatchesCentralDifferences");
  const PlanarTarget targets[] = {MakeSquareTarget(450).value(), testing::Grid(4, 3, 120)};
  for (const PlanarTarget& target : targets) {
    for (Estimator e : {Estimator::kPaper, Estimator::kClosedForm}) {
      const auto pixels = testing::Pixels(camera, testing::RandomPose(rng), target);
      const Matrix6Xd s = PoseSensitivity(e, camera, target, pixels).value();
      const double h = 1e-3;
      for (int j = 0; j < 2 * target.size(); ++j) {
        auto plus = pixels, minus = pixels;
        plus[j / 2](j % 2) += h;
        minus[j / 2](j % 2) -= h;
        const Vector6d numeric =
            (Quantities(e, camera, target, plus) - Quantities(e, camera, target, minus)) / (2 * h);
        for (int q = 0; q < 6; ++q) {
          EXPECT_NEAR(s(q, j), numeric(q), 1e-6 * s.row(q).cwiseAbs().maxCoeff());
        }
      }
    }
  }
}

// Each systematic source against the estimator actually run with that error: the model's
// principal point or focal length off, or every observation moved radially. The difference
// is the second-order remainder: relative to the effect, of the order of the perturbation's
// relative size eps (1 % for the focal length; 10 px over image offsets of ~1000 px, 1 %, for
// the principal point; 0.1 % for distortion). Tolerance 2 eps of the worst case, + 1e-9.
TEST(Budget, SystematicSourcesMatchTheEstimatorRunWithTheError) {
  const SystemDesign seed = testing::Seed();
  ErrorSources errors;
  errors.principal_point_px = {10, -7};
  errors.focal_length_percent = 1;
  errors.distortion_percent = 0.1;
  auto rng = testing::MakeRng("SystematicSourcesMatchTheEstimatorRunWithTheError");
  for (int trial = 0; trial < 5; ++trial) {
    const Pose truth = testing::RandomPoseInView(rng, seed.camera, seed.target);
    const auto pixels = testing::Pixels(seed.camera, truth, seed.target);
    for (Estimator e : {Estimator::kPaper, Estimator::kClosedForm}) {
      const Budget b = ComputeBudget(e, seed.camera, seed.target, truth, errors).value();
      const Vector6d exact = Quantities(e, seed.camera, seed.target, pixels);

      Intrinsics off = seed.camera;
      off.cx_px += errors.principal_point_px(0);
      off.cy_px += errors.principal_point_px(1);
      const Vector6d pp = Quantities(e, off, seed.target, pixels) - exact;

      off = seed.camera;
      off.fx_px *= 1.01;
      off.fy_px *= 1.01;
      const Vector6d focal = Quantities(e, off, seed.target, pixels) - exact;

      auto radial = pixels;
      for (auto& p : radial) {
        p += 0.001 * (p - Eigen::Vector2d(seed.camera.cx_px, seed.camera.cy_px));
      }
      const Vector6d distortion = Quantities(e, seed.camera, seed.target, radial) - exact;

      const std::tuple<BudgetSource, Vector6d, double> cases[] = {
          {BudgetSource::kPrincipalPoint, pp, 1e-2},
          {BudgetSource::kFocalLength, focal, 1e-2},
          {BudgetSource::kDistortion, distortion, 1e-3}};
      for (const auto& [source, actual, eps] : cases) {
        const BudgetTerm& t = b.term(source);
        for (int q = 0; q < 6; ++q) {
          EXPECT_NEAR(t.first_order(q), actual(q), 2 * eps * t.worst_case(q) + 1e-9)
              << BudgetSourceName(source) << " quantity " << q;
        }
      }
    }
  }
}

// Target-point errors: the seed's dk = dX / Tz against the estimator run on a target whose
// points are really off. Exact for a fronto-parallel target at depth Tz; at the seed's small
// tilts the approximation holds to ~(1 - cos tilt) + |t_xy| / Tz ~ 6 %; 10 % tolerance.
TEST(Budget, TargetPointApproximationAtSmallTilt) {
  const SystemDesign seed = testing::Seed();
  ErrorSources errors;
  errors.target_points_mm = 0.1;
  const Pose truth = testing::SeedPose(5, 3, 3);
  const Budget b = ComputeBudget(Estimator::kPaper, seed.camera, seed.target, truth, errors).value();
  const auto pixels = testing::Pixels(seed.camera, truth, seed.target);
  const Vector6d exact = Quantities(Estimator::kPaper, seed.camera, seed.target, pixels);
  // Monte Carlo over Gaussian target errors: RSS prediction is the standard deviation.
  auto rng = testing::MakeRng("TargetPointApproximationAtSmallTilt");
  std::normal_distribution<double> noise(0, 0.1);
  const int trials = 4000;  // standard error of a std ~1.1 %
  Vector6d sum_sq = Vector6d::Zero();
  for (int t = 0; t < trials; ++t) {
    PlanarTarget moved = seed.target;
    for (auto& p : moved.points_mm) p += Eigen::Vector2d(noise(rng), noise(rng));
    const auto observed = testing::Pixels(seed.camera, truth, moved);
    const Vector6d d = Quantities(Estimator::kPaper, seed.camera, seed.target, observed) - exact;
    sum_sq += d.cwiseAbs2();
  }
  for (int q = 0; q < 3; ++q) {
    EXPECT_NEAR(std::sqrt(sum_sq(q) / trials) / b.term(BudgetSource::kTargetPoints).first_order(q),
                1.0, 0.10)
        << "quantity " << q;
  }
}

TEST(Budget, ZeroErrorsGiveZeroBudget) {
  const SystemDesign seed = testing::Seed();
  const Budget b =
      ComputeBudget(Estimator::kClosedForm, seed.camera, seed.target, testing::SeedPose(5, 3, 3), {}).value();
  for (const BudgetTerm& t : b.terms) {
    EXPECT_EQ(t.first_order.cwiseAbs().maxCoeff(), 0.0) << BudgetSourceName(t.source);
    EXPECT_EQ(t.worst_case.cwiseAbs().maxCoeff(), 0.0) << BudgetSourceName(t.source);
  }
  EXPECT_EQ(b.n_points, 4);
  EXPECT_EQ(b.terms.back().source, BudgetSource::kTotal);
}

// The first-order terms are the derivative they claim to be: a principal point error of 0.01 px
// (a thousandth of the seed's) or a focal error of 0.001 % moves every estimator's estimate from
// the exact pixels by the budget's signed first-order value. The remainder is second order: under
// 5 % of the largest effect of its unit (rad or mm) at the seed's full sizes (simulate_test), so
// under 5e-5 of it here. Tolerance: 1e-3 of that largest effect, plus 1e-10 for rounding.
TEST(Budget, FirstOrderTermsAreTheDerivativeOfTheEstimate) {
  const SystemDesign seed = testing::Seed();
  const Pose pose = testing::SeedPose(30, 5, 5);
  const auto pixels = testing::Pixels(seed.camera, pose, seed.target);
  for (Estimator e : {Estimator::kPaper, Estimator::kClosedForm, Estimator::kRefined}) {
    const Vector6d at = EstimatePose(seed.camera, seed.target, pixels, EstimatorOptionsFor(e)).value().Quantities();
    ErrorSources pp, focal;
    pp.principal_point_px = {0.01, -0.01};
    focal.focal_length_percent = 0.001;
    Intrinsics shifted = seed.camera, scaled = seed.camera;
    shifted.cx_px += 0.01;
    shifted.cy_px -= 0.01;
    scaled.fx_px *= 1.00001;
    scaled.fy_px *= 1.00001;
    const Vector6d moved_pp =
        EstimatePose(shifted, seed.target, pixels, EstimatorOptionsFor(e)).value().Quantities() - at;
    const Vector6d moved_focal =
        EstimatePose(scaled, seed.target, pixels, EstimatorOptionsFor(e)).value().Quantities() - at;
    const Vector6d predicted_pp =
        ComputeBudget(e, seed.camera, seed.target, pose, pp)->term(BudgetSource::kPrincipalPoint).first_order;
    const Vector6d predicted_focal =
        ComputeBudget(e, seed.camera, seed.target, pose, focal)->term(BudgetSource::kFocalLength).first_order;
    auto largest = [](const Vector6d& v, int q) { return v.segment<3>(q < 3 ? 0 : 3).cwiseAbs().maxCoeff(); };
    for (int q = 0; q < 6; ++q) {
      EXPECT_NEAR(moved_pp(q), predicted_pp(q), 1e-3 * largest(predicted_pp, q) + 1e-10) << EstimatorName(e) << " q" << q;
      EXPECT_NEAR(moved_focal(q), predicted_focal(q), 1e-3 * largest(predicted_focal, q) + 1e-10)
          << EstimatorName(e) << " q" << q;
    }
    EXPECT_GT(predicted_pp.cwiseAbs().maxCoeff(), 1e-3);  // an effect to test (tx, ty in mm)
  }
}

TEST(Budget, InvalidSourcesAndPosesAreErrors) {
  const SystemDesign seed = testing::Seed();
  ErrorSources bad;
  bad.image_noise_px = -0.3;
  const StatusOr<Budget> b =
      ComputeBudget(Estimator::kPaper, seed.camera, seed.target, testing::SeedPose(0, 0, 0), bad);
  ASSERT_FALSE(b.ok());
  EXPECT_NE(b.status().message().find("image_noise_px"), std::string::npos);
  const Pose behind = Pose::FromAttitude({}, {0, 0, -2000});
  EXPECT_FALSE(ComputeBudget(Estimator::kPaper, seed.camera, seed.target, behind, {}).ok());
}

// The largest supported target (100 x 100 points over the seed square's 450 mm): the budget
// is computed in O(n) (issue 9: it took 226 s), and refined's image-noise row is exactly the
// covariance's sigma (sigma^2 A G G^T A^T = sigma^2 A (J^T J)^-1 A^T), to rounding of a sum over
// 20 000 residuals (1e-9 relative).
TEST(Budget, LargestTargetImageNoiseRowIsTheCovariance) {
  const SystemDesign seed = testing::Seed();
  const PlanarTarget grid = testing::Grid(100, 100, 450.0 / 99);
  const Pose pose = testing::SeedPose(30, 5, 5);
  ErrorSources errors;
  errors.image_noise_px = 0.3;
  const Budget refined = ComputeBudget(Estimator::kRefined, seed.camera, grid, pose, errors).value();
  const PoseCovariance cov =
      ComputePoseCovariance(seed.camera, grid, testing::Pixels(seed.camera, pose, grid), pose, 0.3).value();
  const Vector6d& row = refined.term(BudgetSource::kImageNoise).first_order;
  for (int q = 0; q < 6; ++q) EXPECT_NEAR(row(q), cov.Sigmas()(q), 1e-9 * cov.Sigmas()(q)) << q;
  ASSERT_TRUE(ComputeBudget(Estimator::kClosedForm, seed.camera, grid, pose, errors).ok());
}

}  // namespace
}  // namespace p4pcal
