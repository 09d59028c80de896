// SPDX-License-Identifier: Apache-2.0
// Did a rig move (rig_diff.h)? Independent calibrations of one rig against each other, and of a rig
// whose second camera was moved 2 mm.
#include "p4pcal/analysis/rig_diff.h"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "p4pcal/formats/rig_diff_report.h"
#include "p4pcal/formats/table.h"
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

// A splined camera's rotation is not determined apart from its knots (RigCalibration::
// RotationAbsorbedByLens: its spread is 2 to 3 times its sigma, calibration/rig_test.cc): two
// calibrations of one rig may differ in it by several of those sigmas with nothing moved. Its centre
// is determined (its spread 0.95 to 1.03 times its sigma there), and judges the change: on 3
// parameters, the pose's z cells of the CSV empty. The same rig: not moved (p above 0.01 for these
// two draws; a chi^2 on 3 is below 11.3 in 99 % of them); the right camera's centre moved 5 mm along
// x (about 30 combined sigmas: x's is 0.15 mm per calibration): moved, along x.
TEST(RigDiffTest, ASplinedCameraIsJudgedByItsCentre) {
  testing::RigScene scene = testing::TwoCameraScene();
  auto calibrate = [&](int m) {
    std::mt19937_64 rng = testing::MakeRng("rig_diff_splined", m);
    std::vector<RigCamera> cameras = scene.Noisy(0.3, rng);
    cameras[1].options.model = CameraModel::kSplined;
    return CalibrateRig(scene.board, cameras).value();
  };
  const RigCalibration first = calibrate(0), again = calibrate(1);
  const RigPoseDiff same = DiffRigPoses(first, again).value();
  ASSERT_EQ(same.cameras.size(), 1u);
  EXPECT_EQ(same.cameras[0].judged_parameters, 3);
  EXPECT_FALSE(same.moved) << same.cameras[0].summary;
  EXPECT_NE(same.cameras[0].summary.find("on its centre's 3 parameters (its rotation is not determined apart from a splined lens's knots)"), std::string::npos) << same.cameras[0].summary;
  // The CSV read back: a header and one row, the pose's six z cells empty, judged on 3.
  std::istringstream csv(RigPoseDiffCsv(same, 0.01));
  std::string header, row;
  std::getline(csv, header);
  std::getline(csv, row);
  const std::vector<std::string> names = ColumnsOfHeader(header), cells = ColumnsOfHeader(row);
  ASSERT_EQ(cells.size(), names.size()) << row;
  auto cell = [&](const std::string& name) { return cells[std::find(names.begin(), names.end(), name) - names.begin()]; };
  for (const char* z : {"z_rx", "z_ry", "z_rz", "z_tx", "z_ty", "z_tz"}) EXPECT_EQ(cell(z), "") << z;
  EXPECT_EQ(cell("judged_parameters"), "3");
  EXPECT_EQ(cell("moved"), "false");
  EXPECT_NEAR(std::stod(cell("d_cx_mm")), same.cameras[0].centre_change_mm(0), 1e-6);
  const Eigen::Vector3d centre = -scene.camera_from_reference[1].rotation.transpose() * scene.camera_from_reference[1].translation_mm;
  scene.camera_from_reference[1].translation_mm = -scene.camera_from_reference[1].rotation * (centre + Eigen::Vector3d(5, 0, 0));
  const RigPoseDiff moved = DiffRigPoses(first, calibrate(2)).value();
  EXPECT_TRUE(moved.moved);
  EXPECT_NE(moved.cameras[0].summary.find("camera cam1's centre moved "), std::string::npos) << moved.cameras[0].summary;
  EXPECT_NE(moved.cameras[0].summary.find("along x"), std::string::npos) << moved.cameras[0].summary;
}

}  // namespace
}  // namespace p4pcal
