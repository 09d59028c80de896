// SPDX-License-Identifier: Apache-2.0
// The first-order effect of one more view on a calibration (calibration/next_view.h), against the
// calibrations actually run with the view.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <optional>
#include <string>
#include <random>
#include <utility>
#include <vector>

#include "p4pcal/calibration/calibrate.h"
#include "p4pcal/calibration/next_view.h"
#include "next_view_scenes.h"

namespace p4pcal {
namespace {

using namespace next_view_scenes;  // NOLINT: the scene of every test here

TEST(NextView, TheCurrentOutlookIsTheCalibrationsOwn) {
  std::mt19937_64 rng(1);
  const std::vector<CalibrationView> views = Observe(0, 6, &rng);
  const Calibration c = Calibrated(views);
  const NextViewPlanner planner = Planner(views, c);
  // The same problem rebuilt from the result: the same covariance and grid, to rounding.
  for (int i : c.parameters) {
    EXPECT_NEAR(planner.current().covariance(i, i), c.covariance(i, i), 1e-9 * c.covariance(i, i)) << i;
  }
  ASSERT_EQ(planner.current().projection_uncertainty.sigma_px.size(), c.projection_uncertainty[0].sigma_px.size());
  EXPECT_NEAR(planner.current().objective, c.projection_uncertainty[0].Range().second,
              1e-9 * c.projection_uncertainty[0].Range().second);
}

// The result owns its solve state: a planner made from a copy of the calibration alone (the views,
// target and options gone with the original) is the planner of the checked form, to the bit, as
// both read the one state; a Calibration that Calibrate did not make has none, and says so.
TEST(NextView, TheCalibrationAloneIsEnough) {
  std::mt19937_64 rng(1);
  const std::vector<CalibrationView> views = Observe(0, 6, &rng);
  std::optional<Calibration> original = Calibrated(views);
  const Calibration copy = *original;
  const NextViewPlanner checked = Planner(views, *original);
  original.reset();
  const NextViewPlanner planner = NextViewPlanner::Create(copy, PlannerOptions()).value();
  EXPECT_EQ(planner.current().objective, checked.current().objective);
  EXPECT_EQ(planner.view_poses().size(), copy.views.size());
  const Pose& candidate = Pool().poses[10];
  EXPECT_EQ(planner.WithPose(candidate).value().objective, checked.WithPose(candidate).value().objective);
  Calibration by_hand = copy;
  by_hand.state = nullptr;
  const StatusOr<NextViewPlanner> none = NextViewPlanner::Create(by_hand, PlannerOptions());
  ASSERT_FALSE(none.ok());
  EXPECT_NE(none.status().message().find("no solve state"), std::string::npos) << none.status().message();
}

// The acceptance: for 20 candidate views, the predicted standard deviation of every
// intrinsic after adding the view within 10 % of the calibration's with it, and the predicted
// worst projection uncertainty within 15 % of the realised one, from 8 views. The estimate moves
// by about its standard deviation when a view is added, which changes the Jacobian at second
// order only (docs/next-view.md has the measured ratios, and what happens from fewer views).
TEST(NextView, FirstOrderPredictionIsTheCalibrationWithTheView) {
  std::mt19937_64 rng(2);
  const std::vector<CalibrationView> views = Observe(0, 8, &rng);
  const Calibration c = Calibrated(views);
  const NextViewPlanner planner = Planner(views, c);
  double worst_sigma_ratio = 1, worst_objective_ratio = 1;
  for (int k = 0; k < 20; ++k) {
    const Pose& candidate = Pool().poses[8 + k];
    const ViewOutlook predicted = planner.WithPose(candidate).value();
    EXPECT_EQ(predicted.n_points, Pool().board.size());
    std::vector<CalibrationView> more = views;
    more.push_back(Observe(8 + k, 1, &rng)[0]);
    const Calibration realised = Calibrated(more);
    const Eigen::VectorXd p = predicted.StdDev(c.parameters), r = realised.StdDev();
    for (int i = 0; i < p.size(); ++i) {
      EXPECT_NEAR(p(i) / r(i), 1, 0.10) << "parameter " << c.parameters[i] << ", candidate " << k;
      if (std::abs(p(i) / r(i) - 1) > std::abs(worst_sigma_ratio - 1)) worst_sigma_ratio = p(i) / r(i);
    }
    const double o = predicted.objective / realised.projection_uncertainty[0].Range().second;
    EXPECT_NEAR(o, 1, 0.15) << "candidate " << k;
    if (std::abs(o - 1) > std::abs(worst_objective_ratio - 1)) worst_objective_ratio = o;
    // Information only adds: no intrinsic's variance grows. (The projection uncertainty may: the
    // point is held in the views' mean frame, and a new view brings its own pose's error into it.)
    for (int i : c.parameters) EXPECT_LE(predicted.covariance(i, i), planner.current().covariance(i, i) * (1 + 1e-9));
  }
  RecordProperty("worst_sigma_ratio", std::to_string(worst_sigma_ratio));
  RecordProperty("worst_objective_ratio", std::to_string(worst_objective_ratio));
}

struct Selection {
  double guided_px = 0, random_median_px = 0, worst_step_error = 0;
};

// From the pool's 200 views from `first` on, observed with noise seed `seed`: 3 to start and 7
// chosen one at a time, each step's prediction against the calibration run with it; and the median
// of 21 random ten-view selections.
Selection GuidedAndRandom(int first, unsigned seed) {
  std::mt19937_64 rng(seed);
  const std::vector<CalibrationView> observed = Observe(first, 200, &rng);
  std::vector<int> chosen = {0, 1, 2};
  Selection result;
  while (chosen.size() < 10) {
    std::vector<CalibrationView> views;
    for (int i : chosen) views.push_back(observed[i]);
    const NextViewPlanner planner = Planner(views, Calibrated(views));
    int best = -1;
    double predicted = 0;
    for (int i = 0; i < static_cast<int>(observed.size()); ++i) {
      if (std::find(chosen.begin(), chosen.end(), i) != chosen.end()) continue;
      const double objective = planner.WithView(observed[i]).value().objective;
      if (best < 0 || objective < predicted) {
        best = i;
        predicted = objective;
      }
    }
    chosen.push_back(best);
    views.push_back(observed[best]);
    result.guided_px = Calibrated(views).projection_uncertainty[0].Range().second;
    EXPECT_NEAR(predicted / result.guided_px, 1, 0.15) << "seed " << seed << ", step " << chosen.size();
    result.worst_step_error = std::max(result.worst_step_error, std::abs(predicted / result.guided_px - 1));
  }
  std::vector<double> random;
  std::vector<int> order(observed.size());
  for (size_t i = 0; i < order.size(); ++i) order[i] = static_cast<int>(i);
  for (int trial = 0; trial < 21; ++trial) {
    std::shuffle(order.begin(), order.end(), rng);
    std::vector<CalibrationView> views;
    for (int k = 0; k < 10; ++k) views.push_back(observed[order[k]]);
    random.push_back(Calibrated(views).projection_uncertainty[0].Range().second);
  }
  std::nth_element(random.begin(), random.begin() + 10, random.end());
  result.random_median_px = random[10];
  return result;
}

// A pool of 200 feasible views of a known camera: ten views chosen by the planner (each scored as
// an observed view, WithView) reach a worst projection uncertainty at least 25 % below the median
// of random ten-view selections from the same pool (the synthetic acceptance), for each of
// three pools and noise seeds; every step's prediction within 15 % of the calibration run with it.
TEST(NextView, GuidedSelectionBeatsRandomSelection) {
  double worst_ratio = 0;
  for (const auto& [first, seed] : std::vector<std::pair<int, unsigned>>{{40, 3}, {0, 13}, {20, 23}}) {
    const Selection s = GuidedAndRandom(first, seed);
    EXPECT_LE(s.guided_px, 0.75 * s.random_median_px)
        << "seed " << seed << ": guided " << s.guided_px << " px, random median " << s.random_median_px << " px";
    worst_ratio = std::max(worst_ratio, s.guided_px / s.random_median_px);
    RecordProperty("guided_px_seed" + std::to_string(seed), std::to_string(s.guided_px));
    RecordProperty("random_median_px_seed" + std::to_string(seed), std::to_string(s.random_median_px));
    RecordProperty("worst_step_prediction_error_seed" + std::to_string(seed), std::to_string(s.worst_step_error));
  }
  RecordProperty("worst_guided_over_random_median", std::to_string(worst_ratio));
}

TEST(NextView, BadCandidatesAreErrors) {
  std::mt19937_64 rng(4);
  const std::vector<CalibrationView> views = Observe(0, 4, &rng);
  const Calibration c = Calibrated(views);
  const NextViewPlanner planner = Planner(views, c);
  // Behind the camera, and beside it: no point in the image.
  EXPECT_FALSE(planner.WithPose({Eigen::Matrix3d::Identity(), Eigen::Vector3d(0, 0, -500)}).ok());
  EXPECT_FALSE(planner.WithPose({Eigen::Matrix3d::Identity(), Eigen::Vector3d(5000, 0, 500)}).ok());
  EXPECT_FALSE(planner.WithPose(Pool().poses[5], {0, 1, 2}).ok());  // 3 points pose nothing
  EXPECT_FALSE(planner.WithPose(Pool().poses[5], {99}).ok());
  // The calibration must be of the views given.
  const std::vector<CalibrationView> fewer(views.begin(), views.end() - 1);
  EXPECT_FALSE(NextViewPlanner::Create(Pool().board, fewer, Options(), c).ok());
  NextViewOptions bad;
  bad.grid_cols = 0;
  EXPECT_FALSE(NextViewPlanner::Create(Pool().board, views, Options(), c, bad).ok());
  NextViewOptions parsed;
  ASSERT_TRUE(ParseNextViewObjective("mean", CameraModel::kOpenCv5, &parsed).ok());
  EXPECT_EQ(parsed.objective, NextViewObjective::kMeanProjection);
  ASSERT_TRUE(ParseNextViewObjective("fx=0.5,k1", CameraModel::kOpenCv5, &parsed).ok());
  EXPECT_EQ(parsed.objective, NextViewObjective::kParameters);
  EXPECT_EQ(parsed.parameters, (std::vector<int>{0, 4}));
  EXPECT_EQ(parsed.required_sigma, (std::vector<double>{0.5, 0.0}));
  EXPECT_FALSE(ParseNextViewObjective("best", CameraModel::kOpenCv5, &parsed).ok());
  EXPECT_FALSE(ParseNextViewObjective("k4", CameraModel::kOpenCv5, &parsed).ok());  // not of the model
  EXPECT_FALSE(ParseNextViewObjective("xi", CameraModel::kOpenCv5, &parsed).ok());
  EXPECT_FALSE(ParseNextViewObjective("fx=-1", CameraModel::kOpenCv5, &parsed).ok());
  EXPECT_FALSE(ParseNextViewObjective("fx,fx", CameraModel::kOpenCv5, &parsed).ok());
}

}  // namespace
}  // namespace p4pcal
