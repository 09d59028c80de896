// SPDX-License-Identifier: Apache-2.0
// Did a rig move (rig_diff.h)? Independent calibrations of one rig against each other, and of a rig
// whose second camera was moved 2 mm.
#include "p4pcal/analysis/rig_diff.h"

#include <cmath>
#include <string>
#include <vector>

#include <gtest/gtest.h>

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

}  // namespace
}  // namespace p4pcal
