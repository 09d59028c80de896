// SPDX-License-Identifier: Apache-2.0
// A rig's Kalibr camchain and Basalt calibration (formats/rig_file.h): every camera, its pose in
// each tool's convention and unit, read back by yaml-cpp and composed against the rig's own poses.
#include <gtest/gtest.h>

#include <string>
#include <vector>

#include <Eigen/Geometry>
#include <yaml-cpp/yaml.h>

#include "p4pcal/formats/camera_file.h"
#include "p4pcal/formats/rig_file.h"
#include "rig_scenes.h"

namespace p4pcal::testing {
namespace {

Intrinsics Camera(double f_px, double cx_px, double cy_px) {
  Intrinsics k;
  k.fx_px = f_px;
  k.fy_px = f_px + 2;
  k.cx_px = cx_px;
  k.cy_px = cy_px;
  k.width_px = 640;
  k.height_px = 480;
  return k;
}

// Three fisheye cameras: the reference, one 120 mm to its right turned 5 deg in, one 80 mm below
// turned about its axis; cameras 0-1 and 1-2 share frames, 0-2 none.
RigCalibration ThreeCameraRig() {
  RigCalibration rig;
  rig.names = {"left", "right", "low"};
  for (int c = 0; c < 3; ++c) {
    Intrinsics k = Camera(400 + 10 * c, 320 + c, 240 - c);
    k.lens = LensModel::kKannalaBrandt;
    k.distortion.k1 = 0.01 * (c + 1);
    k.distortion.k2 = -0.002 * (c + 1);
    k.distortion.k3 = 0.0003;
    k.distortion.k4 = -0.00004;
    rig.intrinsics.push_back(k);
  }
  const Pose low = {Eigen::AngleAxisd(0.3, Eigen::Vector3d(0.2, 0.1, 1).normalized()).toRotationMatrix(),
                    Eigen::Vector3d(1.5, -80, 2.5)};
  rig.camera_from_reference = {Pose{}, CameraAt(120, 5), low};
  rig.shared_frames = Eigen::MatrixXi::Zero(3, 3);
  rig.shared_frames << 10, 6, 0, 6, 9, 4, 0, 4, 8;
  return rig;
}

Pose PoseOfKalibr(const YAML::Node& t) {
  Pose p;
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 3; ++c) p.rotation(r, c) = t[r][c].as<double>();
    p.translation_mm(r) = 1000.0 * t[r][3].as<double>();
  }
  return p;
}

// Rotations to 1e-12 (17 significant digits written, a few products); translations to 1e-9 mm (a
// few mm through /1000 and back).
void ExpectPose(const Pose& a, const Pose& b) {
  EXPECT_LT((a.rotation - b.rotation).cwiseAbs().maxCoeff(), 1e-12);
  EXPECT_LT((a.translation_mm - b.translation_mm).cwiseAbs().maxCoeff(), 1e-9);
}

TEST(RigExports, KalibrChainsEveryCameraFromThePrevious) {
  const RigCalibration rig = ThreeCameraRig();
  StatusOr<std::string> text = KalibrRigCamchainYaml(rig);
  ASSERT_TRUE(text.ok()) << text.status().message();
  const YAML::Node root = YAML::Load(*text);
  EXPECT_FALSE(root["cam0"]["T_cn_cnm1"].IsDefined());
  Pose camera_from_reference;  // cam0's: the identity
  for (int n = 1; n < 3; ++n) {
    const YAML::Node t = root["cam" + std::to_string(n)]["T_cn_cnm1"];
    ASSERT_TRUE(t.IsSequence() && t.size() == 4) << n;
    EXPECT_EQ(t[3].as<std::vector<double>>(), (std::vector<double>{0, 0, 0, 1}));
    camera_from_reference = Compose(PoseOfKalibr(t), camera_from_reference);
    ExpectPose(camera_from_reference, rig.camera_from_reference[n]);
  }
  EXPECT_EQ(root["cam0"]["cam_overlaps"].as<std::vector<int>>(), std::vector<int>{1});
  EXPECT_EQ(root["cam1"]["cam_overlaps"].as<std::vector<int>>(), (std::vector<int>{0, 2}));
  EXPECT_EQ(root["cam2"]["distortion_model"].as<std::string>(), "equidistant");
  EXPECT_EQ(root["cam2"]["intrinsics"].as<std::vector<double>>(), (std::vector<double>{420, 422, 322, 238}));
  // A camera file reader takes cam0 of it, the reference.
  StatusOr<Intrinsics> cam0 = ParseCameraFile(*text, "chain.yaml");
  ASSERT_TRUE(cam0.ok()) << cam0.status().message();
  EXPECT_EQ(cam0->Parameters(), rig.intrinsics[0].Parameters());
}

TEST(RigExports, BasaltPutsEveryCameraInTheReference) {
  const RigCalibration rig = ThreeCameraRig();
  StatusOr<std::string> text = BasaltRigCalibrationJson(rig);
  ASSERT_TRUE(text.ok()) << text.status().message();
  const YAML::Node value = YAML::Load(*text)["value0"];
  ASSERT_EQ(value["T_imu_cam"].size(), 3u);
  ASSERT_EQ(value["intrinsics"].size(), 3u);
  ASSERT_EQ(value["resolution"].size(), 3u);
  for (int c = 0; c < 3; ++c) {
    const YAML::Node t = value["T_imu_cam"][c];
    const Eigen::Quaterniond q(t["qw"].as<double>(), t["qx"].as<double>(), t["qy"].as<double>(), t["qz"].as<double>());
    EXPECT_NEAR(q.norm(), 1.0, 1e-15);
    const Pose reference_from_camera = {q.toRotationMatrix(),
                                        1000.0 * Eigen::Vector3d(t["px"].as<double>(), t["py"].as<double>(), t["pz"].as<double>())};
    ExpectPose(Inverse(reference_from_camera), rig.camera_from_reference[c]);
    EXPECT_EQ(value["intrinsics"][c]["camera_type"].as<std::string>(), "kb4");
    EXPECT_EQ(value["intrinsics"][c]["intrinsics"]["k1"].as<double>(), rig.intrinsics[c].distortion.k1);
  }
  // A camera file reader takes its first camera, the reference.
  StatusOr<Intrinsics> first = ParseCameraFile(*text, "basalt.json");
  ASSERT_TRUE(first.ok()) << first.status().message();
  EXPECT_EQ(first->Parameters(), rig.intrinsics[0].Parameters());
}

// A lens the tool cannot hold is named by its camera; the one-camera forms' messages are unchanged.
TEST(RigExports, ALensTheToolCannotHoldIsNamed) {
  RigCalibration rig = ThreeCameraRig();
  rig.intrinsics[1] = Camera(500, 320, 240);
  rig.intrinsics[1].distortion.k3 = 0.01;
  StatusOr<std::string> kalibr = KalibrRigCamchainYaml(rig);
  ASSERT_FALSE(kalibr.ok());
  EXPECT_EQ(kalibr.status().message().rfind("camera right: Kalibr's radtan model has k1 k2 p1 p2 only", 0), 0u)
      << kalibr.status().message();
  StatusOr<std::string> basalt = BasaltRigCalibrationJson(rig);
  ASSERT_FALSE(basalt.ok());
  EXPECT_EQ(basalt.status().message().rfind("camera right: Basalt has no Brown-Conrady model", 0), 0u) << basalt.status().message();
  StatusOr<std::string> one = KalibrCamchainYaml(rig.intrinsics[1]);
  ASSERT_FALSE(one.ok());
  EXPECT_EQ(one.status().message().rfind("Kalibr's radtan model", 0), 0u) << one.status().message();
}

}  // namespace
}  // namespace p4pcal::testing
