// SPDX-License-Identifier: Apache-2.0
// The replay of issue 21 on the real sets of data/: from each set's first 3 views, views are added
// one at a time in the order next-view ranks the remaining real views (each scored by its expected
// objective before it is used: NextViewPlanner::WithView, as `next-view --candidates`), against the
// file order and 100 random orders. Every objective reported is of a calibration actually run.
// The numbers printed here are docs/next-view.md's (regenerate: build/tests/next_view_replay_test).
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>
#include <numeric>
#include <random>
#include <string>
#include <vector>

#include "p4pcal/calibration/calibrate.h"
#include "p4pcal/calibration/next_view.h"
#include "p4pcal/formats/calibration_views.h"
#include "p4pcal/formats/target_spec.h"
#include "p4pcal/vision/image_pose.h"

namespace p4pcal {
namespace {

struct RealSet {
  std::string dir, spec;
};

struct Set {
  PlanarTarget target;
  std::vector<CalibrationView> views;  // detected, in file order
  int width = 0, height = 0;
  CalibrateOptions options;  // the full set's sigma and working range, held for every subset
  double full = 0;           // the full set's objective (px)
};

Set Load(const RealSet& real) {
  Set s;
  s.target = ParseTargetSpec(real.spec).value();
  const std::vector<std::string> files = ExpandImagePaths({std::string(P4PCAL_SOURCE_DIR) + "/data/" + real.dir}).value();
  CalibrationInput input = CalibrationViewsFromImages(files, s.target, DetectOptions(), 2).value();
  for (CalibrationView& v : input.views) {
    if (v.status == DetectionStatus::kOk) s.views.push_back(std::move(v));
  }
  s.width = input.width_px;
  s.height = input.height_px;
  s.options.model = CameraModel::kOpenCv5;
  s.options.uncertainty_grid_cols = 16;
  s.options.uncertainty_grid_rows = 12;
  const Calibration full = Calibrate(s.target, s.width, s.height, s.views, s.options).value();
  // Every subset at the full set's pixel sigma and working range: the objectives differ by the
  // views alone, not by how well a few views happen to estimate the noise.
  s.options.pixel_sigma_px = full.sigma_px;
  s.options.working_range_mm = full.projection_uncertainty[0].range_mm;
  s.full = full.projection_uncertainty[0].Range().second;
  return s;
}

double Objective(const Set& s, const std::vector<int>& chosen) {
  std::vector<CalibrationView> views;
  for (int i : chosen) views.push_back(s.views[i]);
  StatusOr<Calibration> c = Calibrate(s.target, s.width, s.height, views, s.options);
  return c.ok() ? c->projection_uncertainty[0].Range().second : std::numeric_limits<double>::infinity();
}

// The objective after 3, 4, .. views of `order` (its first 3 the start); with `early`, only until
// 8 views are in and the objective is within 10 % of the full set's (all that is reported of it).
std::vector<double> Curve(const Set& s, const std::vector<int>& order, bool early = false) {
  std::vector<double> curve;
  for (size_t k = 3; k <= order.size(); ++k) {
    curve.push_back(Objective(s, std::vector<int>(order.begin(), order.begin() + k)));
    if (early && k >= 8 && std::any_of(curve.begin(), curve.end(), [&](double o) { return o <= 1.10 * s.full; })) break;
  }
  return curve;
}

// The order next-view gives: from the first 3, the best-ranked remaining view each step.
std::vector<int> GuidedOrder(const Set& s) {
  std::vector<int> order = {0, 1, 2};
  while (order.size() < s.views.size()) {
    std::vector<CalibrationView> views;
    for (int i : order) views.push_back(s.views[i]);
    const Calibration c = Calibrate(s.target, s.width, s.height, views, s.options).value();
    NextViewOptions next;
    next.range_mm = s.options.working_range_mm;
    const NextViewPlanner planner = NextViewPlanner::Create(s.target, views, s.options, c, next).value();
    int best = -1;
    double best_objective = 0;
    for (int i = 0; i < static_cast<int>(s.views.size()); ++i) {
      if (std::find(order.begin(), order.end(), i) != order.end()) continue;
      StatusOr<ViewOutlook> o = planner.WithView(s.views[i]);
      if (o.ok() && (best < 0 || o->objective < best_objective)) best = i, best_objective = o->objective;
    }
    if (best < 0) break;
    order.push_back(best);
  }
  return order;
}

// Views needed to come within 10 % of the full set's objective (the curve starts at 3 views).
double ViewsToReach(const std::vector<double>& curve, double full) {
  for (size_t i = 0; i < curve.size(); ++i) {
    if (curve[i] <= 1.10 * full) return static_cast<double>(i + 3);
  }
  return static_cast<double>(curve.size() + 3);
}

void Replay(const RealSet& real) {
  const Set s = Load(real);
  const int n = static_cast<int>(s.views.size());
  ASSERT_GE(n, 9) << real.dir;
  std::vector<int> file(n);
  std::iota(file.begin(), file.end(), 0);
  const std::vector<double> guided = Curve(s, GuidedOrder(s)), in_file = Curve(s, file);
  std::mt19937_64 rng(2021);
  double random_views = 0, random_5 = 0, random_8 = 0;
  const int orders = 100;
  for (int t = 0; t < orders; ++t) {
    std::vector<int> order = file;
    std::shuffle(order.begin() + 3, order.end(), rng);
    const std::vector<double> curve = Curve(s, order, true);
    random_views += ViewsToReach(curve, s.full) / orders;
    random_5 += curve[2] / orders;
    random_8 += curve[5] / orders;
  }
  const double guided_views = ViewsToReach(guided, s.full);
  std::printf("%s: %d views, full set %.4g px | views to within 10 %%: guided %.0f, file order %.0f, random mean %.2f | "
              "after 5 views: guided %.4g, file %.4g, random mean %.4g px | after 8: guided %.4g, file %.4g, random mean %.4g px\n",
              real.dir.c_str(), n, s.full, guided_views, ViewsToReach(in_file, s.full), random_views, guided[2], in_file[2],
              random_5, guided[5], in_file[5], random_8);
  EXPECT_LT(guided_views, random_views) << real.dir;
  ::testing::Test::RecordProperty(real.dir + "_guided_views", std::to_string(guided_views));
  ::testing::Test::RecordProperty(real.dir + "_random_mean_views", std::to_string(random_views));
}

TEST(NextViewReplay, ChessboardGuidedNeedsFewerViewsThanRandomOrders) {
  Replay({"opencv-chessboard-9x6-left", "checkerboard:9x6:25"});
}

TEST(NextViewReplay, CircleGridGuidedNeedsFewerViewsThanRandomOrders) {
  Replay({"circles-asym-4x11-left", "acircles:4x11:20"});
}

}  // namespace
}  // namespace p4pcal
