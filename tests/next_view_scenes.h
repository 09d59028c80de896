// SPDX-License-Identifier: Apache-2.0
// The scene of the next-view tests: a pool of feasible views of calibration_scenes.h's camera, and
// the calibration and planner of a set of them.
#pragma once

#include <random>
#include <vector>

#include "p4pcal/calibration/calibrate.h"
#include "p4pcal/calibration/next_view.h"
#include "calibration_scenes.h"

namespace p4pcal::next_view_scenes {

using testing::NoisyViews;
using testing::RandomViews;
using testing::Scene;

inline constexpr double kSigmaPx = 0.3;
inline constexpr double kRangeMm = 700;

// calibration_scenes.h's distorted 1280 x 960 camera and a 9 x 6 board of 30 mm, views tilted
// up to 45 deg at 400-1000 mm with the whole board at least 20 px inside the image.
inline const Scene& Pool() {
  static const Scene scene = [] {
    Scene s{testing::SyntheticCamera(), testing::Grid(9, 6, 30), {}};
    std::mt19937_64 rng(21);
    s.poses = RandomViews(s.camera, s.board, 240, 45, 400, 1000, rng);
    return s;
  }();
  return scene;
}

// Views of poses [first, first + count) of the pool, with N(0, kSigmaPx^2) noise.
inline std::vector<CalibrationView> Observe(int first, int count, std::mt19937_64* rng) {
  Scene part = Pool();
  part.poses.assign(Pool().poses.begin() + first, Pool().poses.begin() + first + count);
  return NoisyViews(part, kSigmaPx, *rng);
}

inline CalibrateOptions Options() {
  CalibrateOptions o;
  o.model = CameraModel::kOpenCv5;
  o.pixel_sigma_px = kSigmaPx;  // given, so that prediction and realisation share it
  o.working_range_mm = kRangeMm;
  o.uncertainty_grid_cols = 16;
  o.uncertainty_grid_rows = 12;
  return o;
}

inline NextViewOptions PlannerOptions() {
  NextViewOptions n;
  n.range_mm = kRangeMm;
  return n;
}

inline Calibration Calibrated(const std::vector<CalibrationView>& views) {
  return Calibrate(Pool().board, Pool().camera.width_px, Pool().camera.height_px, views, Options()).value();
}

inline NextViewPlanner Planner(const std::vector<CalibrationView>& views, const Calibration& c) {
  return NextViewPlanner::Create(Pool().board, views, Options(), c, PlannerOptions()).value();
}

}  // namespace p4pcal::next_view_scenes
