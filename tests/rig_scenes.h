// SPDX-License-Identifier: Apache-2.0
// Synthetic rigs shared by the tests: cameras fixed to each other, frames of a board that chosen
// cameras see whole, noisy observations and seeded Monte Carlo calibrations of the rig.
#pragma once

#include <random>
#include <string>
#include <thread>
#include <vector>

#include <Eigen/Geometry>

#include "p4pcal/calibration/rig.h"
#include "calibration_scenes.h"

namespace p4pcal::testing {

inline Pose Compose(const Pose& a_from_b, const Pose& b_from_c) {
  return {a_from_b.rotation * b_from_c.rotation, a_from_b.rotation * b_from_c.translation_mm + a_from_b.translation_mm};
}
inline Pose Inverse(const Pose& a_from_b) {
  return {a_from_b.rotation.transpose(), -a_from_b.rotation.transpose() * a_from_b.translation_mm};
}

// A camera `x_mm` to the right of the reference, turned `toe_in_deg` about its y axis towards it.
inline Pose CameraAt(double x_mm, double toe_in_deg) {
  const Eigen::Matrix3d r = Eigen::AngleAxisd(-toe_in_deg * M_PI / 180, Eigen::Vector3d::UnitY()).toRotationMatrix();
  return {r, -r * Eigen::Vector3d(x_mm, 0, 0)};
}

inline bool SeesWhole(const Intrinsics& camera, const Pose& camera_from_target, const PlanarTarget& board) {
  StatusOr<std::vector<Eigen::Vector2d>> px = ProjectTarget(camera, camera_from_target, board);
  if (!px.ok()) return false;
  for (const Eigen::Vector2d& p : *px) {
    if (!(p(0) > 20 && p(1) > 20 && p(0) < camera.width_px - 21 && p(1) < camera.height_px - 21)) return false;
  }
  return true;
}

struct RigScene {
  PlanarTarget board;
  std::vector<Intrinsics> cameras;
  std::vector<Pose> camera_from_reference;  // [0] the identity
  std::vector<Pose> reference_from_target;  // per frame
  std::vector<std::vector<int>> seen_by;    // per frame: the cameras that observe it

  // `count` frames drawn as RandomViews of camera `host` (tilt 40 deg, min_mm to max_mm) that every
  // camera of `cameras_seeing` images whole.
  void AddFrames(int count, int host, const std::vector<int>& cameras_seeing, std::mt19937_64& rng, double min_mm = 500,
                 double max_mm = 1000) {
    while (count > 0) {
      const Pose host_from_target = RandomViews(cameras[host], board, 1, 40, min_mm, max_mm, rng)[0];
      const Pose frame = Compose(Inverse(camera_from_reference[host]), host_from_target);
      bool whole = true;
      for (int c : cameras_seeing) whole = whole && SeesWhole(cameras[c], Compose(camera_from_reference[c], frame), board);
      if (!whole) continue;
      reference_from_target.push_back(frame);
      seen_by.push_back(cameras_seeing);
      --count;
    }
  }

  // The rig's cameras with noisy views (sigma_px per coordinate), every camera with `options`.
  std::vector<RigCamera> Noisy(double sigma_px, std::mt19937_64& rng, const CalibrateOptions& options = {}) const {
    std::normal_distribution<double> noise(0.0, sigma_px);
    std::vector<RigCamera> out;
    for (size_t c = 0; c < cameras.size(); ++c) {
      out.push_back({"cam" + std::to_string(c), cameras[c].width_px, cameras[c].height_px, {}, {}, options});
    }
    for (size_t f = 0; f < reference_from_target.size(); ++f) {
      for (int c : seen_by[f]) {
        std::vector<Eigen::Vector2d> px = Pixels(cameras[c], Compose(camera_from_reference[c], reference_from_target[f]), board);
        for (Eigen::Vector2d& p : px) p += Eigen::Vector2d(noise(rng), noise(rng));
        out[c].views.push_back({"cam" + std::to_string(c) + "_" + std::to_string(f), px, {}, DetectionStatus::kOk, ""});
        out[c].frames.push_back(std::to_string(1000 + f));
      }
    }
    return out;
  }
};

// Two cameras 200 mm apart, the second toed in 5 deg, SyntheticCamera's opencv5 lens (the second's
// fx 1010, cx 630); 15 frames both see whole.
inline RigScene TwoCameraScene() {
  std::mt19937_64 rng = MakeRng("rig_two_scene");
  RigScene scene;
  scene.board = Grid(9, 6, 30);
  scene.cameras = {SyntheticCamera(), SyntheticCamera()};
  scene.cameras[1].fx_px = 1010;
  scene.cameras[1].cx_px = 630;
  scene.camera_from_reference = {Pose{}, CameraAt(200, 5)};
  scene.AddFrames(15, 0, {0, 1}, rng);
  return scene;
}

// `trials` seeded rig calibrations on two threads; result m from stream m, whatever the order.
inline std::vector<RigCalibration> RigMonteCarlo(const RigScene& scene, int trials, double sigma_px,
                                                 const CalibrateOptions& options, const std::string& name) {
  std::vector<RigCalibration> results(trials);
  auto work = [&](int first) {
    for (int m = first; m < trials; m += 2) {
      std::mt19937_64 rng = MakeRng(name, m);
      results[m] = CalibrateRig(scene.board, scene.Noisy(sigma_px, rng, options)).value();
    }
  };
  std::thread other(work, 1);
  work(0);
  other.join();
  return results;
}

}  // namespace p4pcal::testing
