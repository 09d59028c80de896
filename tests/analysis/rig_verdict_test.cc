// SPDX-License-Identifier: Apache-2.0
// The verdict on a rig (rig_verdict.h) and the rigs whose frames cannot determine it.
#include "p4pcal/analysis/rig_verdict.h"

#include <random>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "rig_scenes.h"

namespace p4pcal {
namespace {

using testing::MakeRng;

// Two cameras that share one frame (each with 10 of its own): determined, and the verdict names the
// pair and the frame; the point precision at the frames' median range is given.
TEST(RigVerdictTest, APairSharingOneFrameIsNamed) {
  std::mt19937_64 rng = MakeRng("rig_verdict_one_frame");
  testing::RigScene scene;
  scene.board = testing::Grid(9, 6, 30);
  scene.cameras = {testing::SyntheticCamera(), testing::SyntheticCamera()};
  scene.camera_from_reference = {Pose{}, testing::CameraAt(200, 5)};
  scene.AddFrames(1, 0, {0, 1}, rng);
  scene.AddFrames(10, 0, {0}, rng);
  scene.AddFrames(10, 1, {1}, rng);
  const std::vector<RigCamera> cameras = scene.Noisy(0.3, rng);
  const StatusOr<RigCalibration> rig = CalibrateRig(scene.board, cameras);
  ASSERT_TRUE(rig.ok()) << rig.status().message();
  EXPECT_EQ(rig->shared_frames(0, 1), 1);
  const StatusOr<RigVerdict> verdict = JudgeRig(scene.board, cameras, *rig);
  ASSERT_TRUE(verdict.ok()) << verdict.status().message();
  const RigFinding* shared = nullptr;
  for (const RigFinding& f : verdict->findings) shared = f.check == "shared_frames" ? &f : shared;
  ASSERT_NE(shared, nullptr);
  EXPECT_EQ(shared->severity, Severity::kWarning);
  EXPECT_NE(shared->summary.find("cameras cam0 and cam1 share one frame (1000)"), std::string::npos) << shared->summary;
  EXPECT_EQ(verdict->findings.back().check, "point_precision");
  EXPECT_NE(verdict->findings.back().summary.find("on cam0's axis: sigma_z"), std::string::npos);
  EXPECT_GE(verdict->severity(), Severity::kWarning);
}

RigFinding Find(const RigVerdict& verdict, const std::string& check) {
  for (const RigFinding& f : verdict.findings) {
    if (f.check == check) return f;
  }
  return {};
}

// Each camera well calibrated on 12 frames of its own, but the frames both see only 3, at 2.5-3 m
// where the 240 mm board spans about 90 px: the relative pose is poorly determined, and the verdict
// names the parameter. The same cameras with 15 shared frames at 0.5-1 m: determined (ok).
TEST(RigVerdictTest, AFarSharedViewLeavesThePoseUndeterminedByName) {
  std::mt19937_64 rng = MakeRng("rig_verdict_far");
  testing::RigScene scene;
  scene.board = testing::Grid(9, 6, 30);
  scene.cameras = {testing::SyntheticCamera(), testing::SyntheticCamera()};
  scene.camera_from_reference = {Pose{}, testing::CameraAt(200, 5)};
  scene.AddFrames(3, 0, {0, 1}, rng, 2500, 3000);
  scene.AddFrames(12, 0, {0}, rng);
  scene.AddFrames(12, 1, {1}, rng);
  const std::vector<RigCamera> cameras = scene.Noisy(0.3, rng);
  const StatusOr<RigCalibration> rig = CalibrateRig(scene.board, cameras);
  ASSERT_TRUE(rig.ok()) << rig.status().message();
  const StatusOr<RigVerdict> verdict = JudgeRig(scene.board, cameras, *rig);
  ASSERT_TRUE(verdict.ok()) << verdict.status().message();
  const RigFinding far = Find(*verdict, "pose_determination");
  EXPECT_GE(far.severity, Severity::kWarning) << far.summary;
  std::printf("%s\n", far.summary.c_str());
  EXPECT_NE(far.summary.find("determine"), std::string::npos) << far.summary;
  EXPECT_NE(far.summary.find(" cam1.t"), std::string::npos) << far.summary;
  EXPECT_NE(far.summary.find("% of the "), std::string::npos) << far.summary;
  EXPECT_NE(far.action.find("tilted"), std::string::npos);
  EXPECT_NE(Find(*verdict, "frames_per_pair").summary.find("cam0-cam1 3"), std::string::npos);

  const testing::RigScene near = testing::TwoCameraScene();
  const std::vector<RigCamera> near_cameras = near.Noisy(0.3, rng);
  const StatusOr<RigCalibration> good = CalibrateRig(near.board, near_cameras);
  ASSERT_TRUE(good.ok()) << good.status().message();
  const StatusOr<RigVerdict> good_verdict = JudgeRig(near.board, near_cameras, *good);
  ASSERT_TRUE(good_verdict.ok());
  EXPECT_EQ(Find(*good_verdict, "pose_determination").severity, Severity::kOk) << Find(*good_verdict, "pose_determination").summary;
}

// Every frame parallel to both (parallel) cameras' image planes: the focal length is undetermined,
// as for one camera, and the error names the camera (cam1 here: cam0's strong distortion, seen at
// the image's edges, holds its focal length above the one-camera check's threshold).
TEST(RigVerdictTest, FrontoParallelFramesAreNamedNotCalibrated) {
  testing::RigScene scene;
  scene.board = testing::Grid(9, 6, 30);
  scene.cameras = {testing::SyntheticCamera(), testing::SyntheticCamera()};
  scene.camera_from_reference = {Pose{}, testing::CameraAt(200, 0)};
  for (int f = 0; f < 8; ++f) {
    const Eigen::Matrix3d r = Eigen::AngleAxisd(0.3 * f, Eigen::Vector3d::UnitZ()).toRotationMatrix();
    scene.reference_from_target.push_back({r, Eigen::Vector3d(-20.0 + 10 * f, -60.0 + 8 * f, 700.0 + 40 * f)});
    scene.seen_by.push_back({0, 1});
  }
  std::mt19937_64 rng = MakeRng("rig_verdict_fronto");
  const StatusOr<RigCalibration> rig = CalibrateRig(scene.board, scene.Noisy(0.2, rng));
  ASSERT_FALSE(rig.ok());
  EXPECT_EQ(rig.status().kind(), StatusKind::kUndetermined) << rig.status().message();
  EXPECT_EQ(rig.status().message().rfind("camera cam1: degenerate set of views: the views do not determine fx", 0), 0u)
      << rig.status().message();
}

}  // namespace
}  // namespace p4pcal
