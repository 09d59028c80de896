// SPDX-License-Identifier: Apache-2.0
// Issue 30: an AprilGrid through a fisheye lens, tilted steeply near the image circle's edge
// (real Kalibr frames of that kind lost half their tags). Renders of that case: a kb4 lens with a
// 190 deg field on 1024 x 1024, the board's centre 55-75 deg off the axis, its normal 60-70 deg
// from the axis (up to 55 deg from the line of sight), tags whose edges curve. At least 95 % of
// the tags whole inside the image circle are found, and of their corners, none misidentified.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <random>
#include <string>
#include <vector>

#include <Eigen/Geometry>

#include "p4pcal/base/camera.h"
#include "p4pcal/base/pose.h"
#include "p4pcal/base/target.h"
#include "p4pcal/formats/target_spec.h"
#include "p4pcal/vision/detect.h"
#include "p4pcal/vision/render.h"
#include "test_scenes.h"

namespace p4pcal {
namespace {

constexpr double kPi = 3.14159265358979323846;

// Equidistant with a little kb4 distortion: r = f theta (1 + k1 theta^2 + ...); theta = 95 deg at
// the image's edge (a 190 deg circle inscribed in the square image).
Intrinsics Fisheye() {
  Intrinsics c;
  c.lens = LensModel::kKannalaBrandt;
  c.width_px = c.height_px = 1024;
  c.cx_px = c.cy_px = 511.5;
  c.fx_px = c.fy_px = 512 / (95 * kPi / 180) / (1 - 0.02 * 2.75 + 0.002 * 7.5);
  c.distortion = {-0.02, 0.002, 0, 0, 0};
  return c;
}

// The board's centre at `off_axis` from the optical axis (towards azimuth `azimuth`), `depth` mm
// away; its printed side (Kalibr's +z) towards the camera with its normal `tilt` from the
// optical axis, leaning `lean` (azimuth about the axis) from the board's own direction, and
// turned in its plane at random.
Pose SteepPose(std::mt19937_64& rng, const PlanarTarget& t, double off_axis, double azimuth, double tilt, double lean,
               double depth) {
  std::uniform_real_distribution<double> u(0, 2 * kPi);
  const Eigen::Vector3d sight(std::sin(off_axis) * std::cos(azimuth), std::sin(off_axis) * std::sin(azimuth), std::cos(off_axis));
  const double towards = azimuth + lean;
  const Eigen::Vector3d normal = -Eigen::Vector3d(std::sin(tilt) * std::cos(towards), std::sin(tilt) * std::sin(towards), std::cos(tilt));
  const Eigen::Vector3d x = Eigen::AngleAxisd(u(rng), normal) * normal.unitOrthogonal();
  Eigen::Matrix3d r;
  r.col(0) = x;
  r.col(1) = normal.cross(x);
  r.col(2) = normal;
  Eigen::Vector2d c = Eigen::Vector2d::Zero();
  for (const Eigen::Vector2d& p : t.points_mm) c += p;
  c /= t.size();
  return Pose{r, depth * sight - r * Eigen::Vector3d(c(0), c(1), 0)};
}

// Tags of 16-56 px a side (the 10-cell tags 1.6-5.6 px a cell), up to 55 deg from facing the
// camera. A tag counts as whole when its four corners are within 500 px of the centre (the image
// circle's 512 px less a margin for the corner window). Every point found must be within a
// third of the local tag-to-tag pitch of its own truth: a wrong id is a pitch or more away.
TEST(FisheyeAprilGrid, SteepTagsNearTheImageCircleAreFound) {
  const PlanarTarget grid = *ParseTargetSpec("aprilgrid:6x6:30:0.3");
  const Intrinsics camera = Fisheye();
  auto rng = testing::MakeRng("fisheye_aprilgrid");
  std::uniform_real_distribution<double> off(55, 75), tilt(60, 70), azimuth(0, 360), lean(-60, 60), depth(250, 350);
  const int renders = testing::kSanitized ? 4 : 20;
  const int cols = 2 * grid.board_cols;  // tag t's corners are 2 x 2 points from its base (coded_target.h)
  const auto tag_of = [&](int point) { return (point / cols / 2) * grid.board_cols + (point % cols) / 2; };
  int tags_whole = 0, tags_found = 0, points_whole = 0, points_found = 0;
  for (int i = 0; i < renders; ++i) {
    const double deg = kPi / 180;
    const Pose pose = SteepPose(rng, grid, off(rng) * deg, azimuth(rng) * deg, tilt(rng) * deg, lean(rng) * deg, depth(rng));
    RenderOptions options;
    options.blur_sigma_px = 0.7;
    options.noise_dn = 2;
    options.seed = i + 1;
    const RenderedImage r = RenderTarget(camera, grid, pose, options).value();
    const Detection d = DetectTarget(r.image, grid);
    std::vector<int> whole_corners(grid.markers.size(), 0), corners(grid.markers.size(), 0);
    for (int p = 0; p < grid.size(); ++p) {
      whole_corners[tag_of(p)] += (r.truth_px[p] - Eigen::Vector2d(camera.cx_px, camera.cy_px)).norm() < 500;
    }
    for (size_t k = 0; k < d.ids.size(); ++k) {
      const int p = d.ids[k];
      // The local pitch: the image distance to the same corner of the next tag along a row or column.
      const int next = (p % cols) + 2 < cols ? p + 2 : p - 2;
      const double pitch_px = (r.truth_px[next] - r.truth_px[p]).norm();
      const double error = (d.pixels[k] - r.truth_px[p]).norm();
      ASSERT_LT(error, pitch_px / 3) << "render " << i << ": point " << p << " is " << error << " px from its true place ("
                                     << pitch_px << " px a pitch): misidentified";
      ++corners[tag_of(p)];
      points_found += whole_corners[tag_of(p)] == 4;
    }
    int whole = 0, found = 0;
    for (size_t m = 0; m < grid.markers.size(); ++m) {
      whole += whole_corners[m] == 4;
      found += whole_corners[m] == 4 && corners[m] > 0;
    }
    std::printf("render %d: %d of %d whole tags found (%s)\n", i, found, whole, d.message.c_str());
    tags_whole += whole;
    tags_found += found;
    points_whole += 4 * whole;
  }
  std::printf("%d of %d whole tags found, %d of their %d corners\n", tags_found, tags_whole, points_found, points_whole);
  EXPECT_GE(tags_found, 0.95 * tags_whole);
  EXPECT_GE(points_found, 0.95 * points_whole);
}

}  // namespace
}  // namespace p4pcal
