// SPDX-License-Identifier: Apache-2.0
// Calibration scenes shared by the tests: a synthetic distorted camera with random views of a
// board, noisy observations, seeded Monte Carlo calibrations, and the real chessboard set.
#pragma once

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <random>
#include <string>
#include <thread>
#include <vector>

#include <Eigen/Geometry>
#include <gtest/gtest.h>
#include <opencv2/imgcodecs.hpp>

#include "p4pcal/base/camera.h"
#include "p4pcal/base/pose.h"
#include "p4pcal/base/target.h"
#include "p4pcal/calibration/calibrate.h"
#include "p4pcal/vision/detect.h"
#include "test_scenes.h"

namespace p4pcal::testing {

inline const std::string kRealSet = std::string(P4PCAL_SOURCE_DIR) + "/data/opencv-chessboard-9x6-left";

// The JPEGs of a real set (a directory), sorted by name: the chessboard set unless named.
inline std::vector<std::string> RealFiles(const std::string& set = kRealSet) {
  std::vector<std::string> files;
  for (const auto& e : std::filesystem::directory_iterator(set)) {
    if (e.path().extension() == ".jpg") files.push_back(e.path().string());
  }
  std::sort(files.begin(), files.end());
  return files;
}

// A real set's corners by p4pcal's detector, one view per image.
inline std::vector<CalibrationView> RealViews(const PlanarTarget& board, const std::string& set = kRealSet) {
  std::vector<CalibrationView> views;
  for (const std::string& f : RealFiles(set)) {
    const Detection d = DetectTarget(cv::imread(f, cv::IMREAD_GRAYSCALE), board);
    EXPECT_EQ(d.status, DetectionStatus::kOk) << f;
    if (d.status == DetectionStatus::kOk) views.push_back({f, d.pixels, {}, DetectionStatus::kOk, ""});
  }
  return views;
}

// A synthetic camera with distortion and views that keep the whole board inside the image.
struct Scene {
  Intrinsics camera;
  PlanarTarget board;
  std::vector<Pose> poses;
};

inline Intrinsics SyntheticCamera() {
  Intrinsics c;
  c.fx_px = 1000.0;
  c.fy_px = 1002.0;
  c.cx_px = 645.3;
  c.cy_px = 478.1;
  c.width_px = 1280;
  c.height_px = 960;
  c.distortion = {-0.25, 0.08, 0.0008, -0.0005, -0.01};
  return c;
}

// Random views: the board tilted up to `max_tilt_deg` about an in-plane axis, spun about its
// normal, at `min_mm`..`max_mm`, placed so that every point is at least 20 px inside the image.
inline std::vector<Pose> RandomViews(const Intrinsics& camera, const PlanarTarget& board, int count, double max_tilt_deg,
                              double min_mm, double max_mm, std::mt19937_64& rng) {
  std::uniform_real_distribution<double> tilt(-max_tilt_deg, max_tilt_deg), spin(-30, 30), depth(min_mm, max_mm),
      unit(-1, 1);
  std::vector<Pose> poses;
  while (static_cast<int>(poses.size()) < count) {
    const double z = depth(rng);
    const Eigen::Matrix3d r =
        (Eigen::AngleAxisd(tilt(rng) * M_PI / 180, Eigen::Vector3d::UnitX()) *
         Eigen::AngleAxisd(tilt(rng) * M_PI / 180, Eigen::Vector3d::UnitY()) *
         Eigen::AngleAxisd(spin(rng) * M_PI / 180, Eigen::Vector3d::UnitZ()))
            .toRotationMatrix();
    const Eigen::Vector3d t(unit(rng) * 0.45 * z * camera.width_px / camera.fx_px,
                            unit(rng) * 0.45 * z * camera.height_px / camera.fy_px, z);
    const Pose pose{r, t};
    StatusOr<std::vector<Eigen::Vector2d>> px = ProjectTarget(camera, pose, board);
    if (!px.ok()) continue;
    bool inside = true;
    for (const Eigen::Vector2d& p : *px) {
      inside = inside && p(0) > 20 && p(1) > 20 && p(0) < camera.width_px - 21 && p(1) < camera.height_px - 21;
    }
    if (inside) poses.push_back(pose);
  }
  return poses;
}

inline std::vector<CalibrationView> NoisyViews(const Scene& s, double sigma_px, std::mt19937_64& rng) {
  std::normal_distribution<double> noise(0.0, sigma_px);
  std::vector<CalibrationView> views;
  for (size_t v = 0; v < s.poses.size(); ++v) {
    std::vector<Eigen::Vector2d> px = Pixels(s.camera, s.poses[v], s.board);
    for (Eigen::Vector2d& p : px) p += Eigen::Vector2d(noise(rng), noise(rng));
    views.push_back({"view" + std::to_string(v + 1), px, {}, DetectionStatus::kOk, ""});
  }
  return views;
}

// A lens no parametric model has: NoisyViews of SyntheticCamera's opencv5 lens plus a smooth bump of
// `bump_px` (a Gaussian of 120 px radius in the top-right corner of 1280 x 960, pointing along
// (1, 1) / sqrt 2).
inline std::vector<CalibrationView> BumpedViews(const Scene& s, double sigma_px, std::mt19937_64& rng, double bump_px = 1.5) {
  const Eigen::Vector2d centre(1030, 220), direction = Eigen::Vector2d(1, 1).normalized();
  std::vector<CalibrationView> views = NoisyViews(s, sigma_px, rng);
  for (CalibrationView& v : views) {
    for (Eigen::Vector2d& q : v.pixels_px) q += bump_px * std::exp(-(q - centre).squaredNorm() / (2 * 120.0 * 120.0)) * direction;
  }
  return views;
}

// The projection uncertainty's points (calibrate.h): the point at `range_mm` along each of the truth
// camera's rays through `pixels`, in each view's frame (held there while the calibration varies).
inline std::vector<std::vector<Eigen::Vector3d>> PointsInViews(const Scene& scene, const std::vector<Eigen::Vector2d>& pixels,
                                                               double range_mm) {
  std::vector<std::vector<Eigen::Vector3d>> in_views(pixels.size());
  for (size_t c = 0; c < pixels.size(); ++c) {
    const Eigen::Vector2d k = NormalizedFromPixel(scene.camera, pixels[c]).value();
    const Eigen::Vector3d p = Eigen::Vector3d(k(0), k(1), 1).normalized() * range_mm;
    for (const Pose& pose : scene.poses) in_views[c].push_back(pose.rotation.transpose() * (p - pose.translation_mm));
  }
  return in_views;
}

// Such a point in a calibration's camera frame: the mean over its views' poses.
inline Eigen::Vector3d MeanOverViews(const Calibration& c, const std::vector<Eigen::Vector3d>& in_views) {
  Eigen::Vector3d p = Eigen::Vector3d::Zero();
  for (size_t v = 0; v < in_views.size(); ++v) p += c.views[v].camera_from_target.Apply(in_views[v]);
  return p / static_cast<double>(in_views.size());
}

// Runs `trials` seeded calibrations on two threads; result m from stream m, whatever the order.
inline std::vector<Calibration> MonteCarlo(const Scene& scene, int trials, double sigma_px, const CalibrateOptions& options,
                                    const std::string& name) {
  std::vector<Calibration> results(trials);
  auto work = [&](int first) {
    for (int m = first; m < trials; m += 2) {
      std::mt19937_64 rng = MakeRng(name, m);
      results[m] = Calibrate(scene.board, scene.camera.width_px, scene.camera.height_px,
                             NoisyViews(scene, sigma_px, rng), options)
                       .value();
    }
  };
  std::thread other(work, 1);
  work(0);
  other.join();
  return results;
}


// The issue-18 set: six views of a 9 x 6 board (30 mm) parallel to the image plane at 600-1000 mm,
// 0.2 px noise, by SyntheticCamera (1280 x 960); the first two tilted by `tilt_deg` about x and y.
// Named v1.png .. v6.png.
inline std::vector<CalibrationView> FrontoParallelViews(double tilt_deg, std::mt19937_64& rng) {
  const Intrinsics camera = SyntheticCamera();
  const PlanarTarget board = Grid(9, 6, 30);
  std::normal_distribution<double> noise(0.0, 0.2);
  std::vector<CalibrationView> views;
  for (int v = 0; v < 6; ++v) {
    Eigen::Matrix3d r = Eigen::AngleAxisd(0.3 * v, Eigen::Vector3d::UnitZ()).toRotationMatrix();
    if (v < 2) r = Eigen::AngleAxisd(tilt_deg * M_PI / 180, v == 0 ? Eigen::Vector3d::UnitX() : Eigen::Vector3d::UnitY()) * r;
    std::vector<Eigen::Vector2d> px = Pixels(camera, {r, Eigen::Vector3d(-120.0 + 25 * v, -80.0 + 10 * v, 600.0 + 80 * v)}, board);
    for (Eigen::Vector2d& p : px) p += Eigen::Vector2d(noise(rng), noise(rng));
    views.push_back({"v" + std::to_string(v + 1) + ".png", px, {}, DetectionStatus::kOk, ""});
  }
  return views;
}

}  // namespace p4pcal::testing
