// SPDX-License-Identifier: Apache-2.0
// Shared scenes for the tests: the seed's rig, grids, seeded random poses and noise.
#pragma once

#include <cstdint>
#include <random>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "sanitized.h"
#include "p4pcal/analysis/design.h"
#include "p4pcal/base/attitude.h"
#include "p4pcal/base/camera.h"
#include "p4pcal/base/pose.h"
#include "p4pcal/base/target.h"
#include "p4pcal/formats/design_file.h"

namespace p4pcal::testing {

// Under the sanitizers (10-20 times slower) the render-heavy tests run the same paths on fewer
// renders; their statistics (accuracy against thresholds) are the Release suite's.
#ifdef P4PCAL_SANITIZED
inline constexpr bool kSanitized = true;
#else
inline constexpr bool kSanitized = false;
#endif

// A random stream per (test name, index): reproducible and independent of test order.
inline std::mt19937_64 MakeRng(const std::string& name, uint64_t index = 0) {
  uint64_t seed = 1469598103934665603ull;  // FNV-1a of the name
  for (char c : name) seed = (seed ^ static_cast<unsigned char>(c)) * 1099511628211ull;
  return std::mt19937_64(seed ^ (index * 0x9E3779B97F4A7C15ull));
}

inline SystemDesign Seed() { return SeedDesign(); }

// A machine-vision camera (8 mm lens, 3.45 um pixels, 2448 x 2048) with strong distortion.
inline Intrinsics DistortedCamera() {
  Intrinsics camera = Intrinsics::FromFocalLength(8.0, 3.45, 3.45, 1231.7, 1019.2, 2448, 2048);
  camera.distortion = {-0.21, 0.09, 0.0012, -0.0008, -0.015};
  return camera;
}

inline Pose SeedPose(double azimuth_deg, double pitch_deg, double roll_deg) {
  return Pose::FromAttitude(Attitude::FromDegrees(azimuth_deg, pitch_deg, roll_deg),
                            Seed().translation_mm);
}

inline PlanarTarget Grid(int cols, int rows, double spacing_mm) {
  return MakeCheckerboardTarget(cols, rows, spacing_mm).value();
}

// A pose looking at the target from 1.5-3 m, attitude within +-40 deg azimuth and +-25 deg
// pitch and roll, target centre within the central part of the seed camera's view.
inline Pose RandomPose(std::mt19937_64& rng) {
  std::uniform_real_distribution<double> azimuth(-40, 40), tilt(-25, 25), depth(1500, 3000),
      lateral(-150, 150);
  return Pose::FromAttitude(Attitude::FromDegrees(azimuth(rng), tilt(rng), tilt(rng)),
                            Eigen::Vector3d(lateral(rng), lateral(rng), depth(rng)));
}

// RandomPose, drawn again until every target point images inside the camera's sensor (a budget
// is only defined for a target the camera sees).
inline Pose RandomPoseInView(std::mt19937_64& rng, const Intrinsics& camera, const PlanarTarget& target) {
  for (;;) {
    const Pose pose = RandomPose(rng);
    StatusOr<std::vector<Eigen::Vector2d>> px = ProjectTarget(camera, pose, target);
    if (!px.ok()) continue;
    bool inside = true;
    for (const Eigen::Vector2d& p : *px) {
      inside = inside && p(0) >= 0 && p(1) >= 0 && p(0) <= camera.width_px - 1 && p(1) <= camera.height_px - 1;
    }
    if (inside) return pose;
  }
}

inline std::vector<Eigen::Vector2d> Pixels(const Intrinsics& camera, const Pose& pose,
                                           const PlanarTarget& target) {
  return ProjectTarget(camera, pose, target).value();
}

}  // namespace p4pcal::testing
