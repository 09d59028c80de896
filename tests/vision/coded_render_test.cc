// SPDX-License-Identifier: Apache-2.0
// Coded targets on renders with truth (issue 19, section 4): corner accuracy against p4pcal's
// chessboard corners under the same conditions, and no misidentified point over 500 renders
// tilted to 60 deg, blurred, noisy, partly outside the image and partly occluded.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <random>
#include <string>
#include <vector>

#include <opencv2/imgproc.hpp>

#include "p4pcal/base/attitude.h"
#include "p4pcal/base/camera.h"
#include "p4pcal/base/coded_target.h"
#include "p4pcal/base/pose.h"
#include "p4pcal/base/target.h"
#include "p4pcal/formats/target_spec.h"
#include "p4pcal/vision/detect.h"
#include "p4pcal/vision/render.h"
#include "test_scenes.h"

namespace p4pcal {
namespace {

// Fewer renders under the sanitizers (test_scenes.h): the accuracy comparison and the 500 renders
// are the Release suite's.
using testing::kSanitized;
constexpr int kAccuracyViews = kSanitized ? 4 : 25;
constexpr int kIdentityRenders = kSanitized ? 30 : 250;  // per target type: 500 in all

// 1280 x 960 with moderate distortion, as render_detect_test's chessboard accuracy test.
Intrinsics Camera(int width = 1280, int height = 960) {
  Intrinsics c;
  c.fx_px = c.fy_px = 1.09 * width;
  c.cx_px = (width - 1) / 2.0;
  c.cy_px = (height - 1) / 2.0;
  c.width_px = width;
  c.height_px = height;
  c.distortion = {-0.12, 0.05, 0.0005, -0.0003, 0};
  return c;
}

RenderOptions Realistic(uint64_t seed) {  // blur 0.7 px, sensor noise 2 DN
  RenderOptions options;
  options.blur_sigma_px = 0.7;
  options.noise_dn = 2;
  options.seed = seed;
  return options;
}

Eigen::Vector2d Centre(const PlanarTarget& t) {
  Eigen::Vector2d c = Eigen::Vector2d::Zero();
  for (const Eigen::Vector2d& p : t.points_mm) c += p;
  return c / t.size();
}

// A pose with the target's centre at `depth` mm on the optical axis (plus `lateral`), turned
// in its plane at random (the seed's azimuth, about Z) and tilted by up to `tilt_deg` about both
// other axes (pitch about X, roll about Y: docs/conventions.md).
// Kalibr's AprilGrid frame has z out of the printed side: a half turn about x faces it to the
// camera (OpenCV's ChArUco and chessboard frames face it with z away from the camera).
Pose TiltedPose(std::mt19937_64& rng, const PlanarTarget& t, double tilt_deg, double depth, double lateral) {
  std::uniform_real_distribution<double> u(-1, 1);
  Pose p = Pose::FromAttitude(Attitude::FromDegrees(180 * u(rng), tilt_deg * u(rng), tilt_deg * u(rng)),
                              Eigen::Vector3d::Zero());
  if (t.type == TargetType::kAprilGrid) p.rotation = p.rotation * Eigen::Vector3d(1, -1, -1).asDiagonal();
  const Eigen::Vector2d c = Centre(t);
  const Eigen::Vector3d offset = p.rotation * Eigen::Vector3d(c(0), c(1), 0);
  return Pose{p.rotation, Eigen::Vector3d(lateral * u(rng), lateral * u(rng), depth) - offset};
}

// RMS error (px) against truth of the points found over `views` renders of the whole target in
// view at tilts up to 60 deg; every target point must be found (the target is whole in view).
double CornerRms(const PlanarTarget& t, double depth, int views, const std::string& name) {
  const Intrinsics camera = Camera();
  auto rng = testing::MakeRng(name);
  double sum_sq = 0;
  int n = 0, found = 0;
  for (int i = 0; i < views; ++i) {
    Pose pose;
    StatusOr<std::vector<Eigen::Vector2d>> px = Status::Error("");
    bool inside = false;
    while (!inside) {  // whole in the image with a 20 px margin
      pose = TiltedPose(rng, t, 60, depth, 0.1 * depth);
      px = ProjectTarget(camera, pose, t);
      inside = px.ok();
      for (const Eigen::Vector2d& p : px.ok() ? *px : std::vector<Eigen::Vector2d>{}) {
        inside = inside && p(0) > 20 && p(1) > 20 && p(0) < camera.width_px - 21 && p(1) < camera.height_px - 21;
      }
    }
    const RenderedImage r = RenderTarget(camera, t, pose, Realistic(i + 1)).value();
    const Detection d = DetectTarget(r.image, t);
    if (d.status != DetectionStatus::kOk) {
      ADD_FAILURE() << name << " view " << i << ": " << d.message;
      continue;
    }
    found += static_cast<int>(d.ids.size());
    // Whole in view: a point not found was dropped by refinement or the geometry check, and counted.
    EXPECT_GE(static_cast<int>(d.ids.size()) + d.dropped, t.size()) << name << " view " << i << ": " << d.message;
    for (size_t k = 0; k < d.ids.size(); ++k) {
      // A chessboard's numbering is its own (detect.h: from the image's top-left), not the
      // render's: its corners are matched to the nearest true one.
      double best = (d.pixels[k] - r.truth_px[d.ids[k]]).squaredNorm();
      for (int j = 0; !t.coded() && j < t.size(); ++j) best = std::min(best, (d.pixels[k] - r.truth_px[j]).squaredNorm());
      sum_sq += best;
      ++n;
    }
  }
  // A corner whose refinement fails is dropped (detect.h): at a combined tilt near 75 deg a
  // crossing square or margin is a sliver a few px wide. At least 95 % of the points are found.
  std::printf("%s: %d of %d points found\n", name.c_str(), found, views * t.size());
  EXPECT_GE(found, 0.95 * views * t.size()) << name;
  return std::sqrt(sum_sq / std::max(n, 1));
}

// No worse than p4pcal's chessboard corners on the same renders: the chessboard with the ChArUco
// board's squares (its 4 x 6 inner corners, 40 mm), and for the AprilGrid one whose squares are
// the tag's size. Each RMS is over >= 600 corners, whose relative standard error is about
// 1 / sqrt(2 n) < 3 %; "no worse" is taken as at most 10 % above (three such errors).
TEST(CodedRender, CornerAccuracyAgainstChessboard) {
  const PlanarTarget charuco = *ParseTargetSpec("charuco:5x7:40:20:DICT_6X6_250");
  const PlanarTarget chess = *MakeCheckerboardTarget(4, 6, 40, false);
  const double depth = 700;
  const double charuco_rms = CornerRms(charuco, depth, kAccuracyViews, "charuco");
  const double chess_rms = CornerRms(chess, depth, kAccuracyViews, "chess_40");
  std::printf("corner RMS vs truth at tilts to 60 deg: charuco %.4f px, chessboard %.4f px\n", charuco_rms, chess_rms);
  if (!kSanitized) EXPECT_LE(charuco_rms, 1.1 * chess_rms);
  const PlanarTarget april = *ParseTargetSpec("aprilgrid:4x3:40:0.3");
  const PlanarTarget chess_tag = *MakeCheckerboardTarget(6, 4, 40, false);
  const double april_rms = CornerRms(april, depth, kAccuracyViews, "aprilgrid");
  const double chess_tag_rms = CornerRms(chess_tag, depth, kAccuracyViews, "chess_tag");
  std::printf("corner RMS vs truth at tilts to 60 deg: aprilgrid %.4f px, chessboard %.4f px\n", april_rms, chess_tag_rms);
  if (!kSanitized) EXPECT_LE(april_rms, 1.1 * chess_tag_rms);
}

// A render whose target may be partly outside the image, with a random occluder (a grey
// rectangle over part of the board) in a third of them.
cv::Mat Occluded(cv::Mat image, std::mt19937_64& rng) {
  std::uniform_real_distribution<double> u(0, 1);
  if (u(rng) > 1.0 / 3) return image;
  const int w = static_cast<int>(image.cols * (0.1 + 0.25 * u(rng))), h = static_cast<int>(image.rows * (0.1 + 0.25 * u(rng)));
  const int x = static_cast<int>((image.cols - w) * u(rng)), y = static_cast<int>((image.rows - h) * u(rng));
  cv::rectangle(image, cv::Rect(x, y, w, h), cv::Scalar(40 + 180 * u(rng)), cv::FILLED);
  return image;
}

// Every point found is at its own id's true place: within a third of the distance to its nearest
// neighbour on the board (a wrong id is at least one neighbour away); a wrong id fails the test.
void NoMisidentifiedPoint(const PlanarTarget& t, int renders, const std::string& name) {
  const Intrinsics camera = Camera(640, 480);
  auto rng = testing::MakeRng(name);
  std::uniform_real_distribution<double> depth(250, 600);
  int points = 0, views = 0;
  const double pitch = t.type == TargetType::kCharuco ? t.spacing_mm : t.marker_mm * std::min(1.0, t.tag_spacing_ratio);
  for (int i = 0; i < renders; ++i) {
    const double z = depth(rng);
    const Pose pose = TiltedPose(rng, t, 60, z, 0.4 * z);
    StatusOr<RenderedImage> r = RenderTarget(camera, t, pose, Realistic(i + 1));
    if (!r.ok()) continue;  // behind the camera
    const Detection d = DetectTarget(Occluded(r->image, rng), t);
    if (d.status != DetectionStatus::kOk) continue;
    ++views;
    for (size_t k = 0; k < d.ids.size(); ++k) {
      // The local scale: the image distance of one board pitch at this point.
      const Eigen::Vector2d& p = t.points_mm[d.ids[k]];
      const Eigen::Vector3d a = pose.Apply({p(0), p(1), 0}), b = pose.Apply({p(0) + pitch, p(1), 0});
      const double scale_px = camera.fx_px * (a.head<2>() / a(2) - b.head<2>() / b(2)).norm();
      const double error = (d.pixels[k] - r->truth_px[d.ids[k]]).norm();
      ASSERT_LT(error, scale_px / 3) << name << " render " << i << ": point " << d.ids[k] << " is " << error
                                     << " px from its true place (" << scale_px << " px a pitch): misidentified";
      ++points;
    }
  }
  std::printf("%s: %d points in %d of %d renders, none misidentified\n", name.c_str(), points, views, renders);
  EXPECT_GT(views, renders / 2);
}

// Issue 30: a board split by an occluder into two parts kept only the larger. A band across a
// ChArUco board two squares high (an arm) leaves the markers above and below it more than two
// squares apart, so that no neighbour links the parts: both are the board's (the larger part's
// homography puts the other where it is) and both are kept, every point where the render has it.
TEST(CodedRender, BothPartsOfABoardSplitByAnOccluderAreKept) {
  const PlanarTarget board = *ParseTargetSpec("charuco:8x6:30:22:DICT_4X4_50");
  const Intrinsics camera = Camera();
  const Eigen::Vector2d c = Centre(board);
  const Pose pose = Pose::FromAttitude(Attitude::FromDegrees(5, 15, -10), Eigen::Vector3d(-c(0), -c(1), 500));
  RenderedImage r = RenderTarget(camera, board, pose, Realistic(7)).value();
  // The band over squares rows 2 and 3 (y 60 .. 120 mm), a little wider than the board.
  std::vector<cv::Point> band;
  for (const Eigen::Vector2d& xy : {Eigen::Vector2d(-20, 58), Eigen::Vector2d(260, 58), Eigen::Vector2d(260, 122),
                                    Eigen::Vector2d(-20, 122)}) {
    const Eigen::Vector3d x = pose.Apply(Eigen::Vector3d(xy(0), xy(1), 0));
    Eigen::Vector2d p;
    ASSERT_TRUE(PixelFromCamera(camera, x, &p));
    band.emplace_back(static_cast<int>(p(0)), static_cast<int>(p(1)));
  }
  cv::fillConvexPoly(r.image, band, cv::Scalar(150));
  const Detection d = DetectTarget(r.image, board);
  ASSERT_EQ(d.status, DetectionStatus::kOk) << d.message;
  int above = 0, below = 0;
  for (size_t k = 0; k < d.ids.size(); ++k) {
    EXPECT_LT((d.pixels[k] - r.truth_px[d.ids[k]]).norm(), 1.0) << "point " << d.ids[k];  // none misidentified
    const double y = board.points_mm[d.ids[k]](1);
    above += y < 60;
    below += y > 120;
  }
  // The inner corners at y = 30 mm and at y = 150 mm, 7 a row, whole on either side of the band.
  EXPECT_EQ(above, 7) << d.message;
  EXPECT_EQ(below, 7) << d.message;
}

TEST(CodedRender, NoMisidentifiedPointCharuco) {
  NoMisidentifiedPoint(*ParseTargetSpec("charuco:8x6:30:22:DICT_4X4_50"), kIdentityRenders, "charuco_renders");
}

TEST(CodedRender, NoMisidentifiedPointAprilGrid) {
  NoMisidentifiedPoint(*ParseTargetSpec("aprilgrid:6x6:30:0.3"), kIdentityRenders, "aprilgrid_renders");
}

}  // namespace
}  // namespace p4pcal
