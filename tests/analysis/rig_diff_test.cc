// SPDX-License-Identifier: Apache-2.0
// Did a rig move (rig_diff.h)? Independent calibrations of one rig against each other, and of a rig
// whose second camera was moved 2 mm.
#include "p4pcal/analysis/rig_diff.h"

#include <cmath>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "p4pcal/formats/rig_diff_report.h"
#include "rig_scenes.h"

namespace p4pcal {
namespace {

// Pairs of independent calibrations of testing::TwoCameraScene (0.3 px): the squared Mahalanobis
// distance of their pose difference is chi^2 on 6 parameters, whose mean is 6 with a standard error
// of sqrt(12 / pairs) (three of them allowed).
TEST(RigDiffTest, IndependentCalibrationsOfOneRigAgree) {
  const testing::RigScene scene = testing::TwoCameraScene();
  const int pairs = testing::kSanitized ? 10 : 100;
  const std::vector<RigCalibration> runs = testing::RigMonteCarlo(scene, 2 * pairs, 0.3, {}, "rig_diff_same");
  double sum = 0;
  for (int k = 0; k < pairs; ++k) {
    const RigPoseDiff d = DiffRigPoses(runs[2 * k], runs[2 * k + 1]).value();
    ASSERT_EQ(d.cameras.size(), 1u);
    sum += d.cameras[0].mahalanobis * d.cameras[0].mahalanobis;
  }
  EXPECT_NEAR(sum / pairs, 6.0, 3 * std::sqrt(12.0 / pairs));
}

// The second camera moved 2 mm along its x, about 12 of the combined sigmas (0.16 mm: x trades with
// the rotation about y in a 15-frame calibration), so that the squared Mahalanobis distance, a
// noncentral chi^2 on 6 parameters with lambda about 150, is beyond the 0.01 significance's 16.8
// for any noise draw (at 1 mm, lambda about 38, one draw in 60 is not: a clang build's was p 0.0017):
// named as moved, with the axis; the change within three of its sigmas of the truth.
TEST(RigDiffTest, ACameraMovedTwoMillimetresIsNamed) {
  testing::RigScene scene = testing::TwoCameraScene();
  std::mt19937_64 rng = testing::MakeRng("rig_diff_moved");
  const RigCalibration before = CalibrateRig(scene.board, scene.Noisy(0.3, rng)).value();
  scene.camera_from_reference[1].translation_mm(0) += 2.0;
  const RigCalibration after = CalibrateRig(scene.board, scene.Noisy(0.3, rng)).value();
  const RigPoseDiff d = DiffRigPoses(before, after).value();
  EXPECT_TRUE(d.moved);
  const double sigma = d.cameras[0].change(3) / d.cameras[0].z(3);
  EXPECT_NEAR(d.cameras[0].change(3), 2.0, 3 * sigma);
  EXPECT_NE(d.cameras[0].summary.find("camera cam1 moved "), std::string::npos) << d.cameras[0].summary;
  EXPECT_NE(d.cameras[0].summary.find("along x"), std::string::npos) << d.cameras[0].summary;
  EXPECT_LT(d.cameras[0].p_value, 0.01);
}

// A splined camera's pose is not determined apart from its knots (RigCalibration::PoseAbsorbedByLens:
// its spread is 2 to 3 times its sigmas, calibration/rig_test.cc): two calibrations of the same rig
// then differ in it by several of those sigmas with nothing moved. The change is given, not judged,
// and the rig not called moved; the CSV leaves the judgement's cells empty.
TEST(RigDiffTest, ASplinedCamerasPoseIsNotJudged) {
  const testing::RigScene scene = testing::TwoCameraScene();
  std::vector<RigCalibration> runs;
  for (int m = 0; m < 2; ++m) {
    std::mt19937_64 rng = testing::MakeRng("rig_diff_splined", m);
    std::vector<RigCamera> cameras = scene.Noisy(0.3, rng);
    cameras[1].options.model = CameraModel::kSplined;
    runs.push_back(CalibrateRig(scene.board, cameras).value());
  }
  const RigPoseDiff d = DiffRigPoses(runs[0], runs[1]).value();
  ASSERT_EQ(d.cameras.size(), 1u);
  EXPECT_FALSE(d.cameras[0].judged);
  EXPECT_FALSE(d.moved);
  EXPECT_GT(d.cameras[0].change.norm(), 0.0);
  EXPECT_NE(d.cameras[0].summary.find("not judged: its pose is not determined apart from the splined lens's knots"),
            std::string::npos) << d.cameras[0].summary;
  const std::string csv = RigPoseDiffCsv(d, 0.01);
  EXPECT_NE(csv.find(",,,,,,,,,false"), std::string::npos) << csv;
}

}  // namespace
}  // namespace p4pcal
