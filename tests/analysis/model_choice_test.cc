// SPDX-License-Identifier: Apache-2.0
// --model auto (analysis/model_choice.h): the nested F tests keep the lens's own model.
#include "p4pcal/analysis/model_choice.h"

#include <algorithm>
#include <cstdio>
#include <random>
#include <string>
#include <thread>
#include <utility>
#include <vector>

#include <gtest/gtest.h>

#include "p4pcal/base/camera.h"
#include "calibration_scenes.h"
#include "test_cli.h"
#include "test_scenes.h"

namespace p4pcal {
namespace {

using testing::Scene;

struct Kept {
  CameraModel model = CameraModel::kPinhole;
  double p_against_splined = 1.0;  // of the lens's own model (candidate `own`) against splined
};

// The kept model over `seeds` seeded sets of `views` views (0.3 px noise) of `lens` (`bumped`:
// with calibration_scenes.h's bump), on two threads; `own`: the lens's own candidate.
std::vector<Kept> KeptModels(const Intrinsics& lens, int seeds, int views, const std::string& name, CameraModel own,
                             bool bumped = false) {
  std::vector<Kept> kept(seeds);
  auto work = [&](int first) {
    for (int s = first; s < seeds; s += 2) {
      std::mt19937_64 rng = testing::MakeRng(name, s);
      Scene scene{lens, testing::Grid(9, 6, 30), {}};
      scene.poses = testing::RandomViews(lens, scene.board, views, 45, 450, 900, rng);
      CalibrateOptions options;
      options.uncertainty_grid_cols = 4;  // the choice does not use the map: a small one
      options.uncertainty_grid_rows = 3;
      const std::vector<CalibrationView> data = bumped ? testing::BumpedViews(scene, 0.3, rng) : testing::NoisyViews(scene, 0.3, rng);
      const ModelChoice choice = ChooseCameraModel(scene.board, lens.width_px, lens.height_px, data, options).value();
      kept[s].model = choice.candidates[choice.chosen].model;
      for (size_t i = 0; i < choice.candidates.size(); ++i) {
        if (choice.candidates[i].model == own) kept[s].p_against_splined = choice.candidates[i].p_against_richer.back();
      }
    }
  };
  std::thread other(work, 1);
  work(0);
  other.join();
  return kept;
}

std::string Listed(const std::vector<Kept>& kept) {
  std::string got;
  for (const Kept& k : kept) got += std::string(" ") + CameraModelName(k.model);
  return got;
}

// The floor: the lens's own model in at least 95 % of seeds. A right model is rejected when
// one of the (up to four) richer candidates' F tests falls below 0.01 / 4 by chance (Bonferroni):
// at most 1 % per seed. Over 150 seeds the floor allows 7 misses; at the 1 % bound P(8 or more) =
// 0.02 %. Measured: 146 and 145 of 150 (with 100 seeds and opencv8 the richest: 2 misses for each
// lens; without Bonferroni, at 0.01 per test, 6 of 100 for the opencv4 lens). The seeds are fixed, so the count is too for one
// compiler. Left out under the sanitizers (SANITIZE_SKIP: statistical repetitions).
// Not here: an opencv8 lens. On a rational lens beyond opencv5 ((1 - 0.4 x)(1 + 0.2 x)(1 - 0.1 x) /
// ((1 + 0.5 x)(1 + 0.3 x)(1 + 0.1 x)), x = r^2; 60 views) auto kept opencv8 in 30 of 40 seeds
// (opencv5 7, opencv4 3): in the rest opencv8's own solve stopped at a residual sum no better than
// opencv5's (F 0) or did not calibrate, also when started from opencv5's solution. That is the
// opencv8 solve's defect, not the choice's; it is left open.
TEST(ModelChoice, AutoKeepsTheLensOwnModel) {
  const int seeds = 150;
  Intrinsics pinhole = testing::SyntheticCamera(), opencv4 = pinhole;
  pinhole.distortion = {};
  opencv4.distortion.k3 = 0;
  int splined_alarms = 0;
  for (const auto& [lens, own] : {std::pair{pinhole, CameraModel::kPinhole}, std::pair{opencv4, CameraModel::kOpenCv4}}) {
    const CameraModel model = own;  // a lambda below captures it (C++17: not a structured binding)
    const std::vector<Kept> kept = KeptModels(lens, seeds, 20, std::string("ModelChoice") + CameraModelName(model), model);
    const int right = static_cast<int>(std::count_if(kept.begin(), kept.end(), [&](const Kept& k) { return k.model == model; }));
    std::printf("%s lens: its own model kept in %d of %d seeds\n", CameraModelName(model), right, seeds);
    EXPECT_GE(right, 143) << CameraModelName(model) << ":" << Listed(kept);
    splined_alarms += static_cast<int>(std::count_if(kept.begin(), kept.end(), [](const Kept& k) { return k.p_against_splined < 0.01; }));
  }
  // The splined candidate's own F test (the right model against it, at 0.01 alone) over the 300
  // calibrations: a false alarm at the significance, 3 expected; P(9 or more) = 0.4 % at that rate.
  // Measured: 4 (11 when P counted the knots by tr(H), normal_equations.cc).
  std::printf("splined against the right model: %d of %d below p 0.01\n", splined_alarms, 2 * seeds);
  EXPECT_LE(splined_alarms, 8);
}

// The bump no parametric model has (calibration_scenes.h): auto keeps splined in at least 95 % of
// seeds (issue 31). 100 views, as the splined fit's own test. Measured: 20 of 20.
TEST(ModelChoice, AutoKeepsSplinedWhereNoParametricModelFits) {
  const int seeds = 20;
  const std::vector<Kept> kept = KeptModels(testing::SyntheticCamera(), seeds, 100, "ModelChoiceBump", CameraModel::kOpenCv5, true);
  const int right = static_cast<int>(std::count_if(kept.begin(), kept.end(), [](const Kept& k) { return k.model == CameraModel::kSplined; }));
  std::printf("bump lens: splined kept in %d of %d seeds\n", right, seeds);
  EXPECT_GE(right, 19) << Listed(kept);
}

// On the real chessboard set opencv4 fits as well as opencv5 (issue 31: RMS 0.1762 against 0.1761
// px; k3 = 0.095 +- 0.080), but opencv8 betters both (F 4.8, p 0.002 against opencv5), and the
// splined model betters opencv8 (F 4.57 on 51 and 1263 degrees of freedom, p 1.6e-22): the pattern
// every parametric model leaves there (model_choice.h) is the lens's, and the spline takes it up. auto
// keeps splined and prints every candidate with its worst uncertainty (opencv8's 116 px, the
// spline's 564 px in the corners no view reaches) beside the F tests.
TEST(ModelChoice, TheRealSetPrintsTheComparisonAndSaysWhy) {
  const std::string dir = testing::TempDir("model_auto").string();
  const testing::RunResult r = testing::P4pcal("calibrate --target checkerboard:9x6:25 --images " + std::string(P4PCAL_SOURCE_DIR) +
                                               "/data/opencv-chessboard-9x6-left --model auto --output " + dir + "/c.yaml");
  // The kept model fits: no residual pattern fails it (opencv5's exit is kChessboardSetExit, 5).
  EXPECT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("--model auto kept splined: the richest candidate that calibrated; the leaner ones do not fit as well "
                           "(pinhole against opencv4: F "),
            std::string::npos) << r.output;
  EXPECT_NE(r.output.find("opencv5 against opencv8: F 4.82, p 0.0024"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("opencv8 against splined: F 4.57, p 1.6e-22"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("opencv4   86          0.1762    0.1286    1.82 "), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("model splined, 13 of 13 views"), std::string::npos) << r.output;
  // next-view does not choose: a usage error naming the flag.
  const testing::RunResult next = testing::P4pcal("next-view --target checkerboard:9x6:25 --images " + std::string(P4PCAL_SOURCE_DIR) +
                                                  "/data/opencv-chessboard-9x6-left --model auto");
  EXPECT_EQ(next.exit_code, 2) << next.output;
  EXPECT_NE(next.output.find("--model auto: calibrate chooses models"), std::string::npos) << next.output;
}

}  // namespace
}  // namespace p4pcal
