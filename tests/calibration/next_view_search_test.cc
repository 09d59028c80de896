// SPDX-License-Identifier: Apache-2.0
// Sampled next views (SuggestViews) and the parameter and pose objectives of calibration/next_view.h,
// against the calibrations actually run and a Monte Carlo of the pose.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>
#include <string>
#include <vector>

#include <Eigen/Cholesky>

#include "p4pcal/base/attitude.h"
#include "p4pcal/estimators/estimator.h"
#include "next_view_scenes.h"

namespace p4pcal {
namespace {

using namespace next_view_scenes;  // NOLINT: the scene of every test here

// A view of the pool's camera at `pose` with N(0, kSigmaPx^2) noise.
CalibrationView ObserveAt(const Pose& pose, std::mt19937_64* rng) {
  Scene one = Pool();
  one.poses = {pose};
  return NoisyViews(one, kSigmaPx, *rng)[0];
}

// Suggestions are feasible (the whole board inside the image, tilt and distance in range), best
// first and distinct; the best one's first-order objective is the calibration actually run with
// a view taken there, within 15 % (as for the listed views: next_view_test); and it is better than
// every one of 100 random feasible views of the pool (the same camera, the same planner).
TEST(NextViewSearch, SuggestionsAreFeasibleBestFirstAndHonest) {
  std::mt19937_64 rng(5);
  const std::vector<CalibrationView> views = Observe(0, 5, &rng);
  const Calibration c = Calibrated(views);
  const NextViewPlanner planner = Planner(views, c);
  FeasiblePoses feasible;
  const ViewSuggestions suggestions = SuggestViews(planner, feasible, 5).value();
  const std::vector<SuggestedView>& suggested = suggestions.views;
  EXPECT_EQ(suggestions.sampled, feasible.samples);
  EXPECT_GT(suggestions.feasible, 0);
  EXPECT_GE(suggestions.scored, suggestions.feasible);
  ASSERT_EQ(suggested.size(), 5u);
  const Intrinsics& camera = planner.camera();
  for (size_t i = 0; i < suggested.size(); ++i) {
    const SuggestedView& s = suggested[i];
    if (i > 0) {
      EXPECT_LE(suggested[i - 1].outlook.objective, s.outlook.objective);
    }
    EXPECT_EQ(s.outlook.n_points, Pool().board.size()) << i;
    for (const Eigen::Vector2d& q : ProjectTarget(camera, s.camera_from_target, Pool().board).value()) {
      EXPECT_TRUE(q(0) >= -0.5 && q(1) >= -0.5 && q(0) <= camera.width_px - 0.5 && q(1) <= camera.height_px - 0.5) << i;
    }
    double distance = 0, tilt = 0;
    TargetGeometry(Pool().board, s.camera_from_target, &distance, &tilt);
    EXPECT_NEAR(distance, s.distance_mm, 1e-6 * distance);
    EXPECT_NEAR(tilt, s.tilt_deg, 1e-6);
    EXPECT_LE(tilt, feasible.max_tilt_deg + 1e-9);
  }
  std::vector<CalibrationView> more = views;
  more.push_back(ObserveAt(suggested[0].camera_from_target, &rng));
  const double realised = Calibrated(more).projection_uncertainty[0].Range().second;
  EXPECT_NEAR(suggested[0].outlook.objective / realised, 1, 0.15);
  double best_random = 1e300;
  for (int k = 0; k < 100; ++k) best_random = std::min(best_random, planner.WithPose(Pool().poses[100 + k]).value().objective);
  EXPECT_LT(suggested[0].outlook.objective, best_random);
  RecordProperty("suggested_px", std::to_string(suggested[0].outlook.objective));
  RecordProperty("best_of_100_random_px", std::to_string(best_random));
  RecordProperty("current_px", std::to_string(planner.current().objective));
}

// The local search only improves on the best sample, and the same seed gives the same poses.
TEST(NextViewSearch, LocalSearchImprovesAndIsDeterministic) {
  std::mt19937_64 rng(6);
  const std::vector<CalibrationView> views = Observe(10, 6, &rng);
  const NextViewPlanner planner = Planner(views, Calibrated(views));
  FeasiblePoses sampled_only;
  sampled_only.samples = 200;
  sampled_only.refined = 0;
  FeasiblePoses refined = sampled_only;
  refined.refined = 4;
  const double before = SuggestViews(planner, sampled_only, 1).value().views[0].outlook.objective;
  const std::vector<SuggestedView> a = SuggestViews(planner, refined, 3).value().views;
  EXPECT_LE(a[0].outlook.objective, before);
  const std::vector<SuggestedView> b = SuggestViews(planner, refined, 3).value().views;
  ASSERT_EQ(a.size(), b.size());
  for (size_t i = 0; i < a.size(); ++i) EXPECT_EQ(a[i].camera_from_target.translation_mm, b[i].camera_from_target.translation_mm);
  FeasiblePoses impossible = sampled_only;
  impossible.min_distance_mm = impossible.max_distance_mm = 50;  // the board cannot fit at 50 mm
  EXPECT_FALSE(SuggestViews(planner, impossible, 1).ok());
  FeasiblePoses bad;
  bad.max_tilt_deg = 95;
  EXPECT_FALSE(SuggestViews(planner, bad, 1).ok());
  FeasiblePoses inverted;  // a farthest distance below the default nearest (0.8 x the nearest view's)
  inverted.max_distance_mm = 10;
  const StatusOr<ViewSuggestions> none = SuggestViews(planner, inverted, 1);
  ASSERT_FALSE(none.ok());
  EXPECT_NE(none.status().message().find("exceeds the farthest, 10 mm"), std::string::npos) << none.status().message();
}

// Named parameters: the objective is the largest sigma over its reference (the current sigma when
// none is required: 1 now); the predicted ratio for a candidate is the calibration run with it
// within 10 % (the per-parameter honesty of next_view_test); a requirement above the current
// sigma is met.
TEST(NextViewSearch, ParameterObjective) {
  std::mt19937_64 rng(7);
  const std::vector<CalibrationView> views = Observe(0, 8, &rng);
  const Calibration c = Calibrated(views);
  NextViewOptions options = PlannerOptions();
  ASSERT_TRUE(ParseNextViewObjective("fx,k1", CameraModel::kOpenCv5, &options).ok());
  const NextViewPlanner planner = NextViewPlanner::Create(Pool().board, views, Options(), c, options).value();
  EXPECT_NEAR(planner.current().objective, 1, 1e-9);
  EXPECT_FALSE(planner.current().met);
  const ViewOutlook with = planner.WithPose(Pool().poses[30]).value();
  std::vector<CalibrationView> more = views;
  more.push_back(Observe(30, 1, &rng)[0]);
  const Calibration r = Calibrated(more);
  const double realised = std::max(std::sqrt(r.covariance(0, 0) / c.covariance(0, 0)), std::sqrt(r.covariance(4, 4) / c.covariance(4, 4)));
  EXPECT_NEAR(with.objective / realised, 1, 0.10);
  EXPECT_LT(with.objective, 1);
  ASSERT_TRUE(ParseNextViewObjective("fx=" + std::to_string(2 * std::sqrt(c.covariance(0, 0))), CameraModel::kOpenCv5, &options).ok());
  const NextViewPlanner required = NextViewPlanner::Create(Pool().board, views, Options(), c, options).value();
  EXPECT_NEAR(required.current().objective, 0.5, 1e-6);
  EXPECT_TRUE(required.current().met);
  ASSERT_TRUE(ParseNextViewObjective("k3", CameraModel::kOpenCv5, &options).ok());
  CalibrateOptions held = Options();
  held.fix = {"k3"};
  const Calibration without_k3 = Calibrate(Pool().board, Pool().camera.width_px, Pool().camera.height_px, views, held).value();
  EXPECT_FALSE(NextViewPlanner::Create(Pool().board, views, held, without_k3, options).ok());  // k3 is held
}

// The pose objective's sigmas at the working pose: a Monte Carlo of the pose estimated from noisy
// pixels (the calibration's sigma) with intrinsics drawn from the calibration's covariance. 4000
// trials: a sample standard deviation's relative standard error is 1 / sqrt(2 * 4000) = 1.1 %; 5
// of them, and the first order's own error at this noise (below 1 %), give 7 %.
TEST(NextViewSearch, PoseObjectiveIsTheMonteCarloOfThePose) {
  std::mt19937_64 rng(8);
  const std::vector<CalibrationView> views = Observe(0, 6, &rng);
  const Calibration c = Calibrated(views);
  NextViewOptions options = PlannerOptions();
  options.objective = NextViewObjective::kPose;
  options.pose_requirement = PoseRequirement::Parse("0.05,0.05,0.05").value();
  // The working pose: the board tilted 20 deg at the working range, off the axis.
  const Pose working = Pose::FromAttitude(Attitude::FromDegrees(10, 20, -5), Eigen::Vector3d(-60, -50, kRangeMm));
  options.working_pose = working;
  const NextViewPlanner planner = NextViewPlanner::Create(Pool().board, views, Options(), c, options).value();
  const Vector6d predicted = planner.current().pose_sigmas;
  const std::vector<Eigen::Vector2d> truth = ProjectTarget(c.camera, working, Pool().board).value();
  const Eigen::MatrixXd sub = [&] {
    Eigen::MatrixXd m(c.parameters.size(), c.parameters.size());
    for (size_t i = 0; i < c.parameters.size(); ++i)
      for (size_t j = 0; j < c.parameters.size(); ++j) m(i, j) = c.covariance(c.parameters[i], c.parameters[j]);
    return m;
  }();
  const Eigen::MatrixXd l = sub.llt().matrixL();
  std::normal_distribution<double> normal(0.0, 1.0);
  const int n = 4000;
  Vector6d sum = Vector6d::Zero(), sum2 = Vector6d::Zero();
  for (int t = 0; t < n; ++t) {
    Eigen::VectorXd z(c.parameters.size());
    for (int i = 0; i < z.size(); ++i) z(i) = normal(rng);
    const Eigen::VectorXd dk = l * z;
    IntrinsicParameters k = c.camera.Parameters();
    for (size_t i = 0; i < c.parameters.size(); ++i) k[c.parameters[i]] += dk(i);
    Intrinsics drawn = c.camera;
    drawn.SetParameters(k);
    std::vector<Eigen::Vector2d> pixels = truth;
    for (Eigen::Vector2d& q : pixels) q += c.sigma_px * Eigen::Vector2d(normal(rng), normal(rng));
    const Vector6d q = EstimatePose(drawn, Pool().board, pixels, EstimatorOptionsFor(Estimator::kRefined)).value().Quantities();
    sum += q;
    sum2 += q.cwiseProduct(q);
  }
  for (int i = 0; i < 6; ++i) {
    const double mean = sum(i) / n, sd = std::sqrt(std::max(0.0, sum2(i) / n - mean * mean) * n / (n - 1));
    EXPECT_NEAR(predicted(i) / sd, 1, 0.07) << PoseQuantityName(i);
  }
  EXPECT_NEAR(planner.current().objective, (predicted.head<3>() / RadFromDeg(0.05)).maxCoeff(), 1e-12);
  // A view that improves the intrinsics lowers the pose's sigmas.
  EXPECT_LT(planner.WithPose(Pool().poses[50]).value().objective, planner.current().objective);
}

}  // namespace
}  // namespace p4pcal
