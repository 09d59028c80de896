// SPDX-License-Identifier: Apache-2.0
// --model auto (analysis/model_choice.h): the nested F tests keep the lens's own model.
#include "p4pcal/analysis/model_choice.h"

#include <algorithm>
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

// The kept model over `seeds` seeded sets of 20 views (0.3 px noise) of `lens`, on two threads.
std::vector<CameraModel> KeptModels(const Intrinsics& lens, int seeds, int views, const std::string& name) {
  std::vector<CameraModel> kept(seeds);
  auto work = [&](int first) {
    for (int s = first; s < seeds; s += 2) {
      std::mt19937_64 rng = testing::MakeRng(name, s);
      Scene scene{lens, testing::Grid(9, 6, 30), {}};
      scene.poses = testing::RandomViews(lens, scene.board, views, 45, 450, 900, rng);
      CalibrateOptions options;
      options.uncertainty_grid_cols = 4;  // the choice does not use the map: a small one
      options.uncertainty_grid_rows = 3;
      const ModelChoice choice =
          ChooseCameraModel(scene.board, lens.width_px, lens.height_px, testing::NoisyViews(scene, 0.3, rng), options).value();
      kept[s] = choice.candidates[choice.chosen].model;
    }
  };
  std::thread other(work, 1);
  work(0);
  other.join();
  return kept;
}

// The floor: the lens's own model in at least 95 % of seeds. A right model is rejected when
// one of the (up to three) richer candidates' F tests falls below 0.01 / 3 by chance (Bonferroni):
// at most 1 % per seed. Over 100 seeds the floor allows 5 misses; at the 1 % bound P(6 or more) =
// 0.06 %. Measured: 2 misses of 100 for each lens (without Bonferroni, at 0.01 per test, 6 of 100
// for the opencv4 lens, and this test failed on clang's rounding). The seeds are fixed, so the count
// is too for one compiler. Left out under the sanitizers (SANITIZE_SKIP: statistical repetitions).
// Not here: an opencv8 lens. On a rational lens beyond opencv5 ((1 - 0.4 x)(1 + 0.2 x)(1 - 0.1 x) /
// ((1 + 0.5 x)(1 + 0.3 x)(1 + 0.1 x)), x = r^2; 60 views) auto kept opencv8 in 30 of 40 seeds
// (opencv5 7, opencv4 3): in the rest opencv8's own solve stopped at a residual sum no better than
// opencv5's (F 0) or did not calibrate, also when started from opencv5's solution. That is the
// opencv8 solve's defect, not the choice's; it is left open.
TEST(ModelChoice, AutoKeepsTheLensOwnModel) {
  const int seeds = 100;
  Intrinsics pinhole = testing::SyntheticCamera(), opencv4 = pinhole;
  pinhole.distortion = {};
  opencv4.distortion.k3 = 0;
  for (const auto& [lens, model] : {std::pair{pinhole, CameraModel::kPinhole}, std::pair{opencv4, CameraModel::kOpenCv4}}) {
    const std::vector<CameraModel> kept = KeptModels(lens, seeds, 20, std::string("ModelChoice") + CameraModelName(model));
    const int right = static_cast<int>(std::count(kept.begin(), kept.end(), model));
    std::string got;
    for (CameraModel m : kept) got += std::string(" ") + CameraModelName(m);
    EXPECT_GE(right, 95) << CameraModelName(model) << ":" << got;
  }
}

// On the real chessboard set opencv4 fits as well as opencv5 (issue 31: RMS 0.1762 against 0.1761
// px; k3 = 0.095 +- 0.080), but opencv8 betters both (F 4.8, p 0.002 against opencv5): the pattern
// every model leaves there (model_choice.h) makes the tests prefer the richest. auto keeps it and
// prints every candidate with its worst uncertainty (opencv8's 116 px) beside the F tests.
TEST(ModelChoice, TheRealSetPrintsTheComparisonAndSaysWhy) {
  const std::string dir = testing::TempDir("model_auto").string();
  const testing::RunResult r = testing::P4pcal("calibrate --target checkerboard:9x6:25 --images " + std::string(P4PCAL_SOURCE_DIR) +
                                               "/data/opencv-chessboard-9x6-left --model auto --output " + dir + "/c.yaml");
  EXPECT_EQ(r.exit_code, testing::kChessboardSetExit) << r.output;
  EXPECT_NE(r.output.find("--model auto kept opencv8: the richest candidate that calibrated; the leaner ones do not fit as well "
                           "(pinhole against opencv4: F "),
            std::string::npos) << r.output;
  EXPECT_NE(r.output.find("opencv5 against opencv8: F 4.82, p 0.0024"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("opencv4   86          0.1762    0.1286    1.82 "), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("model opencv8, 13 of 13 views"), std::string::npos) << r.output;
  // next-view does not choose: a usage error naming the flag.
  const testing::RunResult next = testing::P4pcal("next-view --target checkerboard:9x6:25 --images " + std::string(P4PCAL_SOURCE_DIR) +
                                                  "/data/opencv-chessboard-9x6-left --model auto");
  EXPECT_EQ(next.exit_code, 2) << next.output;
  EXPECT_NE(next.output.find("--model auto: calibrate chooses models"), std::string::npos) << next.output;
}

}  // namespace
}  // namespace p4pcal
