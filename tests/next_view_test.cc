// The first-order effect of one more view on a calibration (calibration/next_view.h), against the
// calibrations actually run with the view.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>
#include <vector>

#include "p4pcal/calibration/calibrate.h"
#include "p4pcal/calibration/next_view.h"
#include "calibration_scenes.h"

namespace p4pcal {
namespace {

using testing::NoisyViews;
using testing::RandomViews;
using testing::Scene;

constexpr double kSigmaPx = 0.3;
constexpr double kRangeMm = 700;

// calibration_scenes.h's distorted 1280 x 960 camera and a 9 x 6 board of 30 mm, views tilted
// up to 45 deg at 400-1000 mm with the whole board at least 20 px inside the image.
const Scene& Pool() {
  static const Scene scene = [] {
    Scene s{testing::SyntheticCamera(), testing::Grid(9, 6, 30), {}};
    std::mt19937_64 rng(21);
    s.poses = RandomViews(s.camera, s.board, 240, 45, 400, 1000, rng);
    return s;
  }();
  return scene;
}

// Views of poses [first, first + count) of the pool, with N(0, kSigmaPx^2) noise.
std::vector<CalibrationView> Observe(int first, int count, std::mt19937_64* rng) {
  Scene part = Pool();
  part.poses.assign(Pool().poses.begin() + first, Pool().poses.begin() + first + count);
  return NoisyViews(part, kSigmaPx, *rng);
}

CalibrateOptions Options() {
  CalibrateOptions o;
  o.model = CameraModel::kOpenCv5;
  o.pixel_sigma_px = kSigmaPx;  // given, so that prediction and realisation share it
  o.uncertainty_range_mm = kRangeMm;
  o.uncertainty_grid_cols = 16;
  o.uncertainty_grid_rows = 12;
  return o;
}

NextViewOptions PlannerOptions() {
  NextViewOptions n;
  n.range_mm = kRangeMm;
  return n;
}

Calibration Calibrated(const std::vector<CalibrationView>& views) {
  return Calibrate(Pool().board, Pool().camera.width_px, Pool().camera.height_px, views, Options()).value();
}

NextViewPlanner Planner(const std::vector<CalibrationView>& views, const Calibration& c) {
  return NextViewPlanner::Create(Pool().board, views, Options(), c, PlannerOptions()).value();
}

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
  EXPECT_NEAR(planner.current().objective_px, c.projection_uncertainty[0].Range().second,
              1e-9 * c.projection_uncertainty[0].Range().second);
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
    const double o = predicted.objective_px / realised.projection_uncertainty[0].Range().second;
    EXPECT_NEAR(o, 1, 0.15) << "candidate " << k;
    if (std::abs(o - 1) > std::abs(worst_objective_ratio - 1)) worst_objective_ratio = o;
    // Information only adds: no intrinsic's variance grows. (The projection uncertainty may: the
    // point is held in the views' mean frame, and a new view brings its own pose's error into it.)
    for (int i : c.parameters) EXPECT_LE(predicted.covariance(i, i), planner.current().covariance(i, i) * (1 + 1e-9));
  }
  RecordProperty("worst_sigma_ratio", std::to_string(worst_sigma_ratio));
  RecordProperty("worst_objective_ratio", std::to_string(worst_objective_ratio));
}

// A pool of 200 feasible views of a known camera: from 3 views, ten chosen one at a time by the
// planner (each scored as an observed view, WithView) reach a worst projection uncertainty at
// least 25 % below the median of 21 random ten-view selections from the same pool (the issue's
// synthetic acceptance); the prediction of the last step within 15 % of the calibration run.
TEST(NextView, GuidedSelectionBeatsRandomSelection) {
  std::mt19937_64 rng(3);
  const std::vector<CalibrationView> observed = Observe(40, 200, &rng);
  std::vector<int> chosen = {0, 1, 2};
  double predicted = 0;
  while (chosen.size() < 10) {
    std::vector<CalibrationView> views;
    for (int i : chosen) views.push_back(observed[i]);
    const NextViewPlanner planner = Planner(views, Calibrated(views));
    int best = -1;
    for (int i = 0; i < static_cast<int>(observed.size()); ++i) {
      if (std::find(chosen.begin(), chosen.end(), i) != chosen.end()) continue;
      const double objective = planner.WithView(observed[i]).value().objective_px;
      if (best < 0 || objective < predicted) {
        best = i;
        predicted = objective;
      }
    }
    chosen.push_back(best);
  }
  std::vector<CalibrationView> guided_views;
  for (int i : chosen) guided_views.push_back(observed[i]);
  const double guided = Calibrated(guided_views).projection_uncertainty[0].Range().second;
  EXPECT_NEAR(predicted / guided, 1, 0.15);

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
  const double median = random[10];
  EXPECT_LE(guided, 0.75 * median) << "guided " << guided << " px, random median " << median << " px";
  RecordProperty("guided_px", std::to_string(guided));
  RecordProperty("random_median_px", std::to_string(median));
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
  EXPECT_EQ(ParseNextViewObjective("mean").value(), NextViewObjective::kMeanProjection);
  EXPECT_FALSE(ParseNextViewObjective("best").ok());
}

}  // namespace
}  // namespace p4pcal
