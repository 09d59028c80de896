// SPDX-License-Identifier: Apache-2.0
// The seed paper's printed numbers (Zhu et al. 2018), as tests. See docs/reproduction.md for
// the rows of Table 3 that do not follow from the paper's own equations.
#include <gtest/gtest.h>

#include "p4pcal/analysis/budget.h"
#include "p4pcal/analysis/design.h"
#include "p4pcal/base/pose.h"
#include "p4pcal/estimators/estimator.h"
#include "p4pcal/estimators/sensitivity.h"
#include "test_scenes.h"

namespace p4pcal {
namespace {

using testing::Seed;
using testing::SeedPose;

// Section 4.2: A_X = 5, A_Y = 5, A_Z = 30 deg.
const Eigen::Vector2d kPrintedPixels[4] = {
    {381.357, 1080.685}, {1605.487, 374.791}, {2337.195, 1613.724}, {1074.699, 2329.641}};
const std::vector<Eigen::Vector2d> kMaximumPattern = {
    {381.657, 1080.985}, {1605.187, 374.491}, {2337.495, 1613.424}, {1074.399, 2329.941}};
const std::vector<Eigen::Vector2d> kMinimumPattern = {
    {381.057, 1080.385}, {1605.787, 375.091}, {2336.895, 1614.024}, {1074.999, 2329.341}};

TEST(SeedSection42, ImagePoints) {
  const SystemDesign seed = Seed();
  const auto pixels = testing::Pixels(seed.camera, SeedPose(30, 5, 5), seed.target);
  for (int i = 0; i < 4; ++i) {
    // Printed to 3 decimals: half a unit in the last place.
    EXPECT_NEAR(pixels[i](0), kPrintedPixels[i](0), 5e-4) << "point " << i + 1;
    EXPECT_NEAR(pixels[i](1), kPrintedPixels[i](1), 5e-4) << "point " << i + 1;
  }
}

TEST(SeedSection42, PerturbedAzimuths) {
  const SystemDesign seed = Seed();
  const auto max = EstimatePose(seed.camera, seed.target, kMaximumPattern, EstimatorOptionsFor(Estimator::kPaper));
  const auto min = EstimatePose(seed.camera, seed.target, kMinimumPattern, EstimatorOptionsFor(Estimator::kPaper));
  ASSERT_TRUE(max.ok() && min.ok());
  // Printed to 4 decimals.
  EXPECT_NEAR(DegFromRad(max->attitude.azimuth_rad), 30.0303, 5e-5);
  EXPECT_NEAR(DegFromRad(min->attitude.azimuth_rad), 29.9697, 5e-5);
}

// The printed patterns are the adverse sign patterns: each +-0.3 px has the sign of the
// azimuth sensitivity to that coordinate, so the first-order worst case predicts them.
TEST(SeedSection42, PatternsAreTheWorstCaseOfTheBudget) {
  const SystemDesign seed = Seed();
  const auto pixels = testing::Pixels(seed.camera, SeedPose(30, 5, 5), seed.target);
  const Matrix6Xd s = PoseSensitivity(Estimator::kPaper, seed.camera, seed.target, pixels).value();
  for (int i = 0; i < 4; ++i) {
    for (int axis = 0; axis < 2; ++axis) {
      const double shift = kMaximumPattern[i](axis) - kPrintedPixels[i](axis);
      EXPECT_GT(s(0, 2 * i + axis) * shift, 0) << "point " << i + 1 << " axis " << axis;
    }
  }
  ErrorSources errors;
  errors.image_noise_px = 0.3;
  const Budget budget =
      ComputeBudget(Estimator::kPaper, seed.camera, seed.target, SeedPose(30, 5, 5), errors).value();
  // First order against the exact 0.0303 deg: the second-order remainder is
  // ~|d2A/dk2| (0.3 / F)^2 * 8 terms, a few 1e-5 deg at this geometry.
  EXPECT_NEAR(DegFromRad(budget.term(BudgetSource::kImageNoise).worst_case(0)), 0.0303, 1e-4);
}

// Table 3, principal point row: printed to 4 decimals with sign.
TEST(SeedTable3, PrincipalPointRow) {
  const SystemDesign seed = Seed();
  const double printed[9] = {0, -0.0047, -0.0047, 0.0047, 0.0047, -0.0079, -0.0079, 0.0079, 0.0079};
  ASSERT_EQ(seed.attitudes.size(), 9u);
  for (int c = 0; c < 9; ++c) {
    const Pose pose = Pose::FromAttitude(seed.attitudes[c], seed.translation_mm);
    const Budget b = ComputeBudget(Estimator::kPaper, seed.camera, seed.target, pose, seed.errors).value();
    EXPECT_NEAR(DegFromRad(b.term(BudgetSource::kPrincipalPoint).first_order(0)), printed[c], 5e-5)
        << "column " << c + 1;
    // Distortion and focal length rows print 0 (to 4 decimals).
    EXPECT_LT(std::abs(DegFromRad(b.term(BudgetSource::kDistortion).first_order(0))), 5e-5);
    EXPECT_LT(std::abs(DegFromRad(b.term(BudgetSource::kFocalLength).first_order(0))), 5e-5);
  }
}

// Eq. 13 with Table 1-2 inputs at the zero attitude; the independent check quoted in the
// issue gives 0.0131 deg where Table 3 prints 0.0200 (docs/reproduction.md).
TEST(SeedTable3, ImageNoiseFollowsEquation13) {
  const SystemDesign seed = Seed();
  const Budget b =
      ComputeBudget(Estimator::kPaper, seed.camera, seed.target, SeedPose(0, 0, 0), seed.errors).value();
  EXPECT_NEAR(DegFromRad(b.term(BudgetSource::kImageNoise).first_order(0)), 0.0131, 5e-5);
}

// Eq. 22: the total is the root-sum-square of the five first-order values.
TEST(SeedTable3, TotalIsEquation22) {
  const SystemDesign seed = Seed();
  for (const Attitude& attitude : seed.attitudes) {
    const Budget b = ComputeBudget(Estimator::kPaper, seed.camera, seed.target,
                                   Pose::FromAttitude(attitude, seed.translation_mm), seed.errors)
                         .value();
    for (int q = 0; q < 6; ++q) {
      double sum_sq = 0, worst = 0;
      for (BudgetSource s : {BudgetSource::kImageNoise, BudgetSource::kDistortion,
                             BudgetSource::kPrincipalPoint, BudgetSource::kFocalLength,
                             BudgetSource::kTargetPoints}) {
        sum_sq += std::pow(b.term(s).first_order(q), 2);
        worst += b.term(s).worst_case(q);
      }
      EXPECT_NEAR(b.term(BudgetSource::kTotal).first_order(q), std::sqrt(sum_sq), 1e-15);
      EXPECT_NEAR(b.term(BudgetSource::kTotal).worst_case(q), worst, 1e-15);
    }
  }
}

// The root-sum-square figure is the standard deviation of the `paper` azimuth under the
// seed's random-sign +-0.3 px noise (variance 0.09 px^2 per coordinate), at every attitude of
// Table 3. 20000 trials: the standard error of a standard deviation is ~sqrt((kurtosis - 1) /
// 4N) < 0.4 %; the nonlinearity at 0.3 px is ~1e-3 relative, so 3 % is a test that fails if
// the prediction is wrong by more than a few percent.
TEST(SeedMonteCarlo, RandomSignNoiseMatchesRss) {
  const SystemDesign seed = Seed();
  for (size_t c = 0; c < seed.attitudes.size(); ++c) {
    auto rng = testing::MakeRng("RandomSignNoiseMatchesRss", c);
    std::bernoulli_distribution sign(0.5);
    const Pose truth = Pose::FromAttitude(seed.attitudes[c], seed.translation_mm);
    const auto pixels = testing::Pixels(seed.camera, truth, seed.target);
    ErrorSources errors;
    errors.image_noise_px = 0.3;
    const double predicted =
        ComputeBudget(Estimator::kPaper, seed.camera, seed.target, truth, errors)
            ->term(BudgetSource::kImageNoise)
            .first_order(0);
    const int trials = 20000;
    double sum = 0, sum_sq = 0;
    for (int t = 0; t < trials; ++t) {
      auto noisy = pixels;
      for (auto& p : noisy) {
        p(0) += sign(rng) ? 0.3 : -0.3;
        p(1) += sign(rng) ? 0.3 : -0.3;
      }
      const double error =
          EstimatePose(seed.camera, seed.target, noisy, EstimatorOptionsFor(Estimator::kPaper))->attitude.azimuth_rad -
          seed.attitudes[c].azimuth_rad;
      sum += error;
      sum_sq += error * error;
    }
    const double mean = sum / trials;
    const double std_dev = std::sqrt(sum_sq / trials - mean * mean);
    EXPECT_NEAR(std_dev / predicted, 1.0, 0.03) << "attitude column " << c + 1;
  }
}

}  // namespace
}  // namespace p4pcal
