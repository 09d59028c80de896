// SPDX-License-Identifier: Apache-2.0
// Issue 8's acceptance list for the library: each input here once crashed, hung or passed
// silently; each now gets an error that names it.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "p4pcal/analysis/budget.h"
#include "p4pcal/analysis/design.h"
#include "p4pcal/analysis/simulate.h"
#include "p4pcal/base/camera.h"
#include "p4pcal/base/pose.h"
#include "p4pcal/base/target.h"
#include "p4pcal/estimators/covariance.h"
#include "p4pcal/formats/camera_file.h"
#include "p4pcal/formats/design_file.h"
#include "p4pcal/formats/target_spec.h"
#include "p4pcal/vision/detect.h"
#include "p4pcal/vision/render.h"
#include "test_scenes.h"

namespace p4pcal {
namespace {

TEST(Reliability, HostileCameraFileIsAnErrorNotAnAbort) {
  // 28 bytes that made OpenCV's FileStorage throw std::length_error.
  const StatusOr<Intrinsics> c = ParseCameraFile("%YAML:1.0\nk:\n   a: 3\n   : [ 1 ]\n", "c.yaml");
  ASSERT_FALSE(c.ok());
  EXPECT_NE(c.status().message().find("c.yaml"), std::string::npos) << c.status().message();
}

// Every input the fuzzers found (tests/fuzz/corpus/*/regression_*) is an error, not a crash.
// Sensor noise where a circle grid is sought: OpenCV's tuned blob detector finds ~5000 blobs in
// it, and findCirclesGrid's search over them ran for minutes (found after issue 10 by timing
// detection on noise). Each detector's blobs are now capped; the grid is simply not found.
TEST(Reliability, CircleGridInNoiseIsNotFoundPromptly) {
  cv::Mat noise(960, 1280, CV_8U);
  cv::RNG rng(7);
  rng.fill(noise, cv::RNG::UNIFORM, 0, 256);
  for (const char* spec : {"acircles:4x11:20", "circles:7x5:30"}) {
    const Detection d = DetectTarget(noise, ParseTargetSpec(spec).value());
    EXPECT_EQ(d.status, DetectionStatus::kNotFound) << spec << ": " << d.message;
  }
}

TEST(Reliability, FuzzerRegressions) {
  const std::string dir = std::string(P4PCAL_SOURCE_DIR) + "/tests/fuzz/corpus/camera_file/";
  // `rows:p1`: OpenCV read the matrix as 0xc00000030 bytes.
  const StatusOr<CameraFile> rows = LoadCameraFileWithCalibration(dir + "regression_rows_not_int.yaml");
  ASSERT_FALSE(rows.ok());
  EXPECT_NE(rows.status().message().find("camera_matrix: rows and cols must be integers"), std::string::npos)
      << rows.status().message();
  // An alias bomb (10^9 nodes from 9 lines): the duplicate-key walk grew yaml-cpp's memory past 2 GB.
  const std::string bomb = std::string(P4PCAL_SOURCE_DIR) + "/tests/fuzz/corpus/design/regression_alias_bomb.yaml";
  const StatusOr<SystemDesign> design = LoadSystemDesign(bomb);
  ASSERT_FALSE(design.ok());
  EXPECT_NE(design.status().message().find("more than 200000 YAML nodes"), std::string::npos) << design.status().message();
  // 2000 aliases of one 100 x 100 checkerboard as alternative targets (8 KB): 20 M points, 6.6 GB
  // and 500 s of `budget` before the design-wide cap.
  const StatusOr<SystemDesign> targets = LoadSystemDesign(
      std::string(P4PCAL_SOURCE_DIR) + "/tests/fuzz/corpus/design/regression_alternative_targets_bomb.yaml");
  ASSERT_FALSE(targets.ok());
  // 913 bytes on which yaml-cpp 0.7's LoadAll loops forever, allocating (22 GB in 111 s), and a
  // lone comma, its shortest form (yaml-cpp PR 1319).
  const StatusOr<SystemDesign> loop = LoadSystemDesign(
      std::string(P4PCAL_SOURCE_DIR) + "/tests/fuzz/corpus/design/regression_loadall_loop.yaml");
  ASSERT_FALSE(loop.ok());
  EXPECT_NE(loop.status().message().find("regression_loadall_loop.yaml: line 11:"), std::string::npos)
      << loop.status().message();
  EXPECT_EQ(ParseSystemDesign(",\n", "comma.yaml").status().message(), "comma.yaml: line 1: not valid YAML");
  EXPECT_NE(targets.status().message().find("alternative_targets[9]: the design's targets hold more than 100000 points"),
            std::string::npos)
      << targets.status().message();
}

TEST(Reliability, TargetSizesAreCheckedIn64BitsAgainstTheCap) {
  for (const auto& [cols, rows] : {std::pair{70000, 70000}, {40000, 40000}, {1000000, 1000000}, {101, 100}}) {
    const StatusOr<PlanarTarget> t = MakeCheckerboardTarget(cols, rows, 1.0);
    ASSERT_FALSE(t.ok()) << cols;
    EXPECT_NE(t.status().message().find("largest supported target (10000 points)"), std::string::npos)
        << t.status().message();
  }
  EXPECT_TRUE(MakeCheckerboardTarget(100, 100, 1.0).ok());
  const StatusOr<PlanarTarget> spec = ParseTargetSpec("checkerboard:40000x40000:1");
  ASSERT_FALSE(spec.ok());
  EXPECT_NE(spec.status().message().find("largest supported target"), std::string::npos) << spec.status().message();
  EXPECT_NE(ParseTargetSpec("checkerboard:2x2:25").status().message().find("at least 3 x 3"), std::string::npos);
  EXPECT_FALSE(MakePointsTarget(std::vector<Eigen::Vector2d>(kMaxTargetPoints + 1, Eigen::Vector2d(1, 2))).ok());
}

TEST(Reliability, CovarianceRefusesNonFiniteInput) {
  const SystemDesign seed = testing::Seed();
  const Pose pose = testing::SeedPose(30, 5, 5);
  std::vector<Eigen::Vector2d> pixels = testing::Pixels(seed.camera, pose, seed.target);
  for (double bad : {std::numeric_limits<double>::infinity(), std::nan("")}) {
    std::vector<Eigen::Vector2d> p = pixels;
    p[2](1) = bad;
    for (CovarianceMethod m : {CovarianceMethod::kCeres, CovarianceMethod::kEigen}) {
      const StatusOr<PoseCovariance> c = ComputePoseCovariance(seed.camera, seed.target, p, pose, 0.3, m);
      ASSERT_FALSE(c.ok());
      EXPECT_NE(c.status().message().find("image point 3"), std::string::npos) << c.status().message();
    }
  }
}

TEST(Reliability, SimulationTrialsAreCapped) {
  SimulateOptions options;
  options.trials = 2147483647;
  const Status s = options.Validate();
  ASSERT_FALSE(s.ok());
  EXPECT_NE(s.message().find("at most 100000000"), std::string::npos) << s.message();
}

TEST(Reliability, RenderBlurIsBounded) {
  RenderOptions options;
  for (double blur : {1e300, 1e6, 51.0, -1.0, std::nan("")}) {
    options.blur_sigma_px = blur;
    EXPECT_FALSE(options.Validate().ok()) << blur;
  }
  options.blur_sigma_px = 50;
  EXPECT_TRUE(options.Validate().ok());
}

// Section 4: what was accepted silently, or answered with the wrong cause.
std::string SeedWith(const std::string& from, const std::string& to) {
  std::string text = SeedDesignYaml();
  const size_t at = text.find(from);
  EXPECT_NE(at, std::string::npos) << from;
  return text.replace(at, from.size(), to);
}

TEST(Reliability, DuplicateKeysAndSecondDocumentsNameTheLine) {
  StatusOr<SystemDesign> d = ParseSystemDesign(SeedWith("  focal_length_mm: 35\n", "  focal_length_mm: 35\n  focal_length_mm: 0\n"), "d.yaml");
  ASSERT_FALSE(d.ok());
  EXPECT_NE(d.status().message().find("d.yaml: line 12: key 'focal_length_mm' appears twice"), std::string::npos)
      << d.status().message();
  d = ParseSystemDesign(SeedWith("target:\n", "camera:\n  focal_length_mm: 20\ntarget:\n"), "d.yaml");
  ASSERT_FALSE(d.ok());
  EXPECT_NE(d.status().message().find("key 'camera' appears twice"), std::string::npos) << d.status().message();
  d = ParseSystemDesign(SeedDesignYaml() + "---\ncamera: {}\n", "d.yaml");
  ASSERT_FALSE(d.ok());
  EXPECT_NE(d.status().message().find("a second YAML document"), std::string::npos) << d.status().message();
  const StatusOr<Intrinsics> c = ParseCameraFile(
      "camera_matrix: {data: [1, 0, 0, 0, 1, 0, 0, 0, 1]}\nimage_width: 10\nimage_width: 20\nimage_height: 10\n", "c.yaml");
  ASSERT_FALSE(c.ok());
  EXPECT_NE(c.status().message().find("image_width' appears twice"), std::string::npos) << c.status().message();
}

TEST(Reliability, BudgetsOfUnseenTargetsOrInfiniteErrorsAreRefused) {
  const Estimator e = Estimator::kPaper;
  auto budget = [&](const std::string& from, const std::string& to) -> Status {
    StatusOr<SystemDesign> d = ParseSystemDesign(SeedWith(from, to), "d.yaml");
    if (!d.ok()) return d.status();
    return ComputeBudget(e, d->camera, d->target, Pose::FromAttitude(d->attitudes[0], d->translation_mm), d->errors)
        .status();
  };
  Status s = budget("resolution_px: [4096, 4096]", "resolution_px: [1, 1]");
  EXPECT_NE(s.message().find("outside the 1x1 image"), std::string::npos) << s.message();
  s = budget("translation_mm: [100, 100, 2000]", "translation_mm: [5000, 100, 2000]");
  EXPECT_NE(s.message().find("outside the 4096x4096 image"), std::string::npos) << s.message();
  // An error size beyond physical sense is refused before any arithmetic (issue 16).
  s = budget("image_noise_px: 0.3", "image_noise_px: 1e300");
  EXPECT_NE(s.message().find("image_noise_px 1e+300 px is beyond physical sense"), std::string::npos) << s.message();
  s = budget("    - [0, 0, 0]", "    - [1e300, 0, 0]");
  EXPECT_NE(s.message().find("within [-360, 360] deg"), std::string::npos) << s.message();
  // A huge square was "all target points coincide": it is a target outside the image.
  s = budget("side_mm: 450", "side_mm: 1e12");
  EXPECT_NE(s.message().find("outside the 4096x4096 image"), std::string::npos) << s.message();
  // Numbers in messages are short (a 1e300 coefficient printed 300 digits).
  Intrinsics camera = testing::Seed().camera;
  camera.distortion.k1 = 1e300;
  const StatusOr<Eigen::Vector2d> k = NormalizedFromPixel(camera, Eigen::Vector2d(1e300, 5));
  ASSERT_FALSE(k.ok());
  EXPECT_LT(k.status().message().size(), 120u) << k.status().message();
}

TEST(ReliabilityDeathTest, ContractViolationsFailLoudlyInEveryBuild) {
  const StatusOr<int> error = Status::Error("the reason");
  EXPECT_DEATH((void)error.value(), "StatusOr::value\\(\\) on an error: the reason");
  Budget empty;
  EXPECT_DEATH((void)empty.term(BudgetSource::kTotal), "Budget::term");
}

}  // namespace
}  // namespace p4pcal
