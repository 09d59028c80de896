// SPDX-License-Identifier: Apache-2.0
// The one pose entry point (issue 9): every option reaches the stage it belongs to, and the
// covariance it returns is the one covariance.h and sensitivity.h give for the same inputs.
#include "p4pcal/estimators/estimator.h"

#include <gtest/gtest.h>

#include "p4pcal/analysis/design.h"
#include "p4pcal/base/camera.h"
#include "p4pcal/base/io.h"
#include "p4pcal/base/pose.h"
#include "p4pcal/base/target.h"
#include "p4pcal/estimators/covariance.h"
#include "p4pcal/estimators/refine.h"
#include "p4pcal/estimators/sensitivity.h"
#include "test_scenes.h"

namespace p4pcal {
namespace {

std::vector<Eigen::Vector2d> Noisy(const Intrinsics& camera, const Pose& pose, const PlanarTarget& target,
                                   const std::string& name) {
  auto rng = testing::MakeRng(name);
  std::normal_distribution<double> noise(0, 0.3);
  auto pixels = testing::Pixels(camera, pose, target);
  for (auto& p : pixels) p += Eigen::Vector2d(noise(rng), noise(rng));
  return pixels;
}

TEST(Estimator, ClosedFormOptionsReachTheSolver) {
  const SystemDesign seed = testing::Seed();
  const auto pixels = testing::Pixels(seed.camera, testing::SeedPose(30, 5, 5), seed.target);
  EstimatorOptions options = EstimatorOptionsFor(Estimator::kClosedForm);
  const StatusOr<PoseEstimate> accepted = EstimatePose(seed.camera, seed.target, pixels, options);
  ASSERT_TRUE(accepted.ok());
  ASSERT_GT(accepted->condition_number, 1.0);  // sqrt of a ratio of pivots, > 1 unless all are equal
  // A limit just below this system's condition number refuses it.
  options.closed_form.max_condition_number = 1.0 + (accepted->condition_number - 1.0) / 2;
  const StatusOr<PoseEstimate> refused = EstimatePose(seed.camera, seed.target, pixels, options);
  ASSERT_FALSE(refused.ok());
  EXPECT_NE(refused.status().message().find("exceeds " + FormatNumber(options.closed_form.max_condition_number, 6)),
            std::string::npos)
      << refused.status().message();
  options.closed_form.max_condition_number = 0.5;
  EXPECT_NE(EstimatePose(seed.camera, seed.target, pixels, options).status().message().find("closed-form options"),
            std::string::npos);
}

// The covariance EstimatePose returns is ComputePoseCovariance's at its optimum (refined), and
// sigma^2 S S^T with the sigma that covariance estimated (closed forms): the same computation,
// so equal to rounding (1e-12 relative).
TEST(Estimator, CovarianceIsTheOneOfCovarianceAndSensitivity) {
  const SystemDesign seed = testing::Seed();
  const PlanarTarget grid = testing::Grid(9, 6, 50);
  const auto pixels = Noisy(seed.camera, testing::SeedPose(20, -10, 5), grid, "EstimatorCovariance");
  for (Estimator e : {Estimator::kPaper, Estimator::kClosedForm, Estimator::kRefined}) {
    EstimatorOptions options = EstimatorOptionsFor(e);
    options.covariance = true;
    const PoseEstimate estimate = EstimatePose(seed.camera, grid, pixels, options).value();
    ASSERT_TRUE(estimate.covariance) << estimate.covariance_error;
    ASSERT_TRUE(estimate.refined);
    const PoseCovariance direct =
        ComputePoseCovariance(seed.camera, grid, pixels, estimate.refined->camera_from_target, 0.0).value();
    EXPECT_TRUE(estimate.covariance->sigma_estimated);
    EXPECT_NEAR(estimate.covariance->sigma_px, direct.sigma_px, 1e-12);
    Matrix6d expected = direct.quantities;
    if (e != Estimator::kRefined) {
      const Matrix6Xd s = PoseSensitivity(e, seed.camera, grid, pixels).value();
      expected = direct.sigma_px * direct.sigma_px * s * s.transpose();
    }
    EXPECT_LT((estimate.covariance->quantities - expected).norm(), 1e-12 * expected.norm()) << EstimatorName(e);
  }
}

// Per-point sigmas weight the refinement: the estimate is RefinePose's with those sigmas from
// the same closed-form start (the same computation: equal to 1e-12), and differs from the
// unweighted one by far more than the solver's convergence (1e-9 rad).
TEST(Estimator, PointSigmasWeightTheRefinement) {
  const SystemDesign seed = testing::Seed();
  const PlanarTarget grid = testing::Grid(9, 6, 50);
  const auto pixels = Noisy(seed.camera, testing::SeedPose(-15, 12, 3), grid, "EstimatorPointSigmas");
  EstimatorOptions options;
  for (int i = 0; i < grid.size(); ++i) options.point_sigmas_px.push_back(i % 2 == 0 ? 0.1 : 2.0);
  const PoseEstimate weighted = EstimatePose(seed.camera, grid, pixels, options).value();
  const PoseEstimate plain = EstimatePose(seed.camera, grid, pixels).value();
  const PoseEstimate start = EstimatePose(seed.camera, grid, pixels, EstimatorOptionsFor(Estimator::kClosedForm)).value();
  const RefinedPose direct =
      RefinePose(seed.camera, grid, pixels, start.camera_from_target, {}, &options.point_sigmas_px).value();
  EXPECT_LT((weighted.camera_from_target.rotation - direct.camera_from_target.rotation).norm(), 1e-12);
  EXPECT_GT((weighted.camera_from_target.rotation - plain.camera_from_target.rotation).norm(), 1e-6);
  options.refine.pixel_sigma_px = 0.3;
  EXPECT_NE(EstimatePose(seed.camera, grid, pixels, options).status().message().find("not both"), std::string::npos);
}

}  // namespace
}  // namespace p4pcal
