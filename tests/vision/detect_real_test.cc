// SPDX-License-Identifier: Apache-2.0
// Detection never finds fewer views than the bare OpenCV call with its default parameters, on
// the real sets in data/ and on rendered views with clutter and noise (issue 8, section 5).
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <random>
#include <string>
#include <vector>

#include <opencv2/calib3d.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "p4pcal/base/camera.h"
#include "p4pcal/base/pose.h"
#include "p4pcal/base/target.h"
#include "p4pcal/formats/camera_file.h"
#include "p4pcal/vision/detect.h"
#include "p4pcal/vision/image_pose.h"
#include "p4pcal/vision/render.h"
#include "test_cli.h"
#include "test_scenes.h"
#include "../src/vision/detect_internal.h"

namespace p4pcal {
namespace {

std::vector<std::string> Images(const std::string& set) {
  std::vector<std::string> files;
  for (const auto& e : std::filesystem::directory_iterator(std::string(P4PCAL_SOURCE_DIR) + "/data/" + set)) {
    if (e.path().extension() == ".jpg") files.push_back(e.path().string());
  }
  std::sort(files.begin(), files.end());
  return files;
}

bool BareOpenCv(const cv::Mat& gray, const PlanarTarget& target) {
  std::vector<cv::Point2f> points;
  const cv::Size size(target.cols, target.rows);
  switch (target.type) {
    case TargetType::kCheckerboard: return cv::findChessboardCorners(gray, size, points);
    case TargetType::kCircles: return cv::findCirclesGrid(gray, size, points, cv::CALIB_CB_SYMMETRIC_GRID);
    case TargetType::kAsymmetricCircles: return cv::findCirclesGrid(gray, size, points, cv::CALIB_CB_ASYMMETRIC_GRID);
    default: return false;
  }
}

TEST(DetectReal, NeverFewerViewsThanBareOpenCvOnTheRealSets) {
  const std::pair<const char*, PlanarTarget> sets[] = {
      {"circles-asym-4x11-left", MakeAsymmetricCirclesTarget(4, 11, 20, false).value()},
      {"opencv-chessboard-9x6-left", MakeCheckerboardTarget(9, 6, 25, false).value()},
      {"fisheye-chessboard-9x6-left", MakeCheckerboardTarget(9, 6, 24.23, false).value()}};
  for (const auto& [set, target] : sets) {
    int ours = 0, bare = 0;
    for (const std::string& f : Images(set)) {
      const cv::Mat gray = cv::imread(f, cv::IMREAD_GRAYSCALE);
      const bool b = BareOpenCv(gray, target);
      const bool o = DetectTarget(gray, target).status == DetectionStatus::kOk;
      EXPECT_TRUE(o || !b) << f << ": OpenCV finds it, p4pcal does not";
      ours += o;
      bare += b;
    }
    std::printf("%s: p4pcal %d, bare OpenCV %d views\n", set, ours, bare);
    EXPECT_GE(ours, bare) << set;
  }
  // The whole pose pipeline on the circle set (the failure: 17 of 25).
  const Intrinsics camera =
      LoadCameraFile(std::string(P4PCAL_SOURCE_DIR) + "/data/circles-asym-4x11-left/camera.yaml").value();
  const std::vector<ImagePose> poses = EstimateImagePoses(Images("circles-asym-4x11-left"), camera,
                                                          MakeAsymmetricCirclesTarget(4, 11, 20, false).value(), {});
  const int ok = static_cast<int>(std::count_if(poses.begin(), poses.end(),
                                                [](const ImagePose& p) { return p.ok(); }));
  EXPECT_EQ(ok, 25);
}

// Rendered circle grids with sensor noise and clutter (small dark specks and large dark shapes
// around the plate, as hands and background give): p4pcal finds every view the bare call finds.
TEST(DetectReal, NeverFewerViewsThanBareOpenCvOnClutteredRenders) {
  Intrinsics camera = Intrinsics::FromFocalLength(8, 4.8, 4.8, 639.5, 479.5, 1280, 960);
  const PlanarTarget grids[] = {MakeAsymmetricCirclesTarget(4, 11, 20).value(), MakeCirclesTarget(7, 5, 30).value()};
  std::mt19937_64 rng = testing::MakeRng("ClutteredCircleGrids");
  std::uniform_real_distribution<double> u(-1, 1);
  for (const PlanarTarget& grid : grids) {
    int ours = 0, bare = 0;
    for (int i = 0; i < 12; ++i) {
      const Pose pose = Pose::FromAttitude(Attitude::FromDegrees(20 * u(rng), 30 * u(rng), 30 * u(rng)),
                                           {30 * u(rng), 30 * u(rng), 700});
      RenderOptions options;
      options.blur_sigma_px = 0.8;
      options.noise_dn = 4;
      options.seed = 50 + i;
      StatusOr<RenderedImage> r = RenderTarget(camera, grid, pose, options);
      ASSERT_TRUE(r.ok()) << r.status().message();
      cv::Mat image = r->image;
      for (int k = 0; k < 40; ++k) {  // specks of 2-4 px anywhere, and a few large dark blobs near the edges
        const cv::Point c(static_cast<int>(640 + 630 * u(rng)), static_cast<int>(480 + 470 * u(rng)));
        cv::circle(image, c, k < 36 ? 1 + k % 3 : 40, cv::Scalar(20), cv::FILLED);
      }
      const bool b = BareOpenCv(image, grid);
      const bool o = DetectTarget(image, grid).status == DetectionStatus::kOk;
      EXPECT_TRUE(o || !b) << TargetTypeName(grid.type) << " view " << i;
      ours += o;
      bare += b;
    }
    std::printf("%s rendered with clutter: p4pcal %d, bare OpenCV %d of 12\n", TargetTypeName(grid.type), ours, bare);
    EXPECT_GE(ours, bare);
    EXPECT_GT(bare, 0);  // the scene is one OpenCV can solve at all
  }
}

// The classic chessboard detector tries OpenCV's cheapest binarisation (flags 0) before its
// default flags: the corners must not depend on which of the two found the board. On every real
// view, and on the same views darkened towards the right (a gradient that defeats the global
// threshold on some), p4pcal's corners equal those refined from OpenCV's default-flag result.
// Tolerance 1e-3 px: both refinements end with the same windows (those of the refined grid) and
// stop at a 1e-4 px step of cornerSubPix's fixed-point iteration, a few steps from its fixed
// point. (Windows from the coarse corners alone, which differ by a pixel or so, change an integer
// half-window on some corners and the corner by up to 0.04 px: this test's first failure.)
TEST(DetectReal, ChessboardCornersDoNotDependOnWhichBinarisationFoundThem) {
  const PlanarTarget board = MakeCheckerboardTarget(9, 6, 25).value();
  const cv::Size size(board.cols, board.rows);
  int default_only = 0, views = 0;
  double worst = 0;
  for (const std::string& f : Images("opencv-chessboard-9x6-left")) {
    const cv::Mat original = cv::imread(f, cv::IMREAD_GRAYSCALE);
    for (const double darkening : {0.0, 0.85}) {
      cv::Mat gray = original.clone();
      for (int x = 0; x < gray.cols; ++x) {
        const double s = darkening * x / (gray.cols - 1);
        gray.col(x).convertTo(gray.col(x), CV_8U, 1 - s, 40 * s);
      }
      std::vector<cv::Point2f> reference, quick;
      if (!cv::findChessboardCorners(gray, size, reference)) continue;
      default_only += !cv::findChessboardCorners(gray, size, quick, 0);
      internal::RefineChessboardCorners(gray, board.cols, board.rows, DetectOptions{}, &reference);
      internal::CanonicalOrder(board.cols, board.rows, &reference);
      const Detection d = DetectTarget(gray, board);
      ASSERT_EQ(d.status, DetectionStatus::kOk) << f << " darkening " << darkening << ": " << d.message;
      ASSERT_EQ(d.MethodText(), "classic") << f;  // found at full resolution
      ++views;
      for (size_t i = 0; i < reference.size(); ++i) {
        const double e = (d.pixels[i] - Eigen::Vector2d(reference[i].x, reference[i].y)).norm();
        worst = std::max(worst, e);
        EXPECT_LT(e, 1e-3) << f << " darkening " << darkening << " corner " << i + 1;
      }
    }
  }
  std::printf("%d views, %d found only by the default flags, worst corner difference %.2g px\n", views,
              default_only, worst);
  EXPECT_EQ(views, 26);
  EXPECT_GT(default_only, 0);  // the fallback is exercised
}

// The batch detector on two threads gives, image for image, what one thread gives (and runs
// under ThreadSanitizer in CI: make tsan); progress counts rise to the total.
TEST(DetectReal, ThreadsKeepOrderAndResults) {
  const std::vector<std::string> files = Images("opencv-chessboard-9x6-left");
  const PlanarTarget board = MakeCheckerboardTarget(9, 6, 25).value();
  std::vector<int> progress;
  const std::vector<Detection> one = DetectTargetInFiles(files, board, {}, 1);
  const std::vector<Detection> two =
      DetectTargetInFiles(files, board, {}, {2, [&](int done, int total) { progress.push_back(done * 1000 + total); }});
  ASSERT_EQ(one.size(), files.size());
  ASSERT_EQ(two.size(), files.size());
  for (size_t i = 0; i < files.size(); ++i) {
    EXPECT_EQ(one[i].status, two[i].status) << files[i];
    EXPECT_EQ(one[i].pixels, two[i].pixels) << files[i];
  }
  ASSERT_FALSE(progress.empty());
  for (size_t i = 0; i < progress.size(); ++i) {
    EXPECT_EQ(progress[i] % 1000, static_cast<int>(files.size()));
    if (i > 0) {
      EXPECT_GT(progress[i], progress[i - 1]);
    }
  }
  EXPECT_EQ(progress.back() / 1000, static_cast<int>(files.size()));
}

// PNGs are decoded by libpng itself (for its messages): 8- and 16-bit, gray and colour files of one
// image give OpenCV's gray values (16-bit reduced to the high byte, colour by cvtColor of equal
// channels) and so the same corners, to the bit.
TEST(DetectReal, PngDepthsAndColoursDecodeAlike) {
  const auto dir = testing::TempDir("png_depths");
  const cv::Mat gray = cv::imread(Images("opencv-chessboard-9x6-left")[0], cv::IMREAD_GRAYSCALE);
  cv::Mat wide, colour, wide_colour;
  gray.convertTo(wide, CV_16U, 257.0);
  cv::cvtColor(gray, colour, cv::COLOR_GRAY2BGR);
  cv::cvtColor(wide, wide_colour, cv::COLOR_GRAY2BGR);
  const PlanarTarget board = MakeCheckerboardTarget(9, 6, 25).value();
  std::vector<Detection> found;
  for (const auto& [name, image] : {std::pair{"gray8", gray}, {"gray16", wide}, {"bgr8", colour}, {"bgr16", wide_colour}}) {
    const std::string path = (dir / (std::string(name) + ".png")).string();
    ASSERT_TRUE(cv::imwrite(path, image)) << name;
    found.push_back(DetectTargetInFile(path, board, {}));
    ASSERT_EQ(found.back().status, DetectionStatus::kOk) << name << ": " << found.back().message;
  }
  const Detection direct = DetectTarget(gray, board);
  for (const Detection& d : found) EXPECT_EQ(d.pixels, direct.pixels);
}

}  // namespace
}  // namespace p4pcal

namespace p4pcal {
namespace {

// Issue 19, section 3: chessboards at full sensor resolution, where OpenCV 4.6's
// findChessboardCorners finds nothing (opencv 23558: left01 scaled to 4096 x 3072, 3.4 s; 6016 x
// 4016, 7.2 s). The real view scaled up is found, its corners where the 640 x 480 ones scale to.
// In px of the 640 x 480 image: the two measure the same corner through windows 6-9 times as
// many px wide on an interpolated copy, so they differ by the small image's corner noise, a part
// of the 0.15-0.23 px RMS that this set's views fit to (detect.h): every corner within 0.3 px
// (observed at most 0.21 px) and their RMS within 0.1 px (observed 0.08 px).
TEST(DetectReal, ChessboardAtFullSensorResolution) {
  const PlanarTarget board = MakeCheckerboardTarget(9, 6, 25, false).value();
  const cv::Mat small = cv::imread(std::string(P4PCAL_SOURCE_DIR) + "/data/opencv-chessboard-9x6-left/left01.jpg",
                                   cv::IMREAD_GRAYSCALE);
  const Detection reference = DetectTarget(small, board);
  ASSERT_EQ(reference.status, DetectionStatus::kOk) << reference.message;
  for (const cv::Size size : {cv::Size(4096, 3072), cv::Size(6016, 4016)}) {
    cv::Mat large;
    cv::resize(small, large, size, 0, 0, cv::INTER_CUBIC);
    const Detection d = DetectTarget(large, board);
    ASSERT_EQ(d.status, DetectionStatus::kOk) << size << ": " << d.message;
    const double sx = static_cast<double>(size.width) / small.cols, sy = static_cast<double>(size.height) / small.rows;
    double sum_sq = 0;
    for (int i = 0; i < board.size(); ++i) {
      const Eigen::Vector2d back((d.pixels[i](0) + 0.5) / sx - 0.5, (d.pixels[i](1) + 0.5) / sy - 0.5);
      EXPECT_LT((back - reference.pixels[i]).norm(), 0.3) << size << " corner " << i;
      sum_sq += (back - reference.pixels[i]).squaredNorm();
    }
    const double rms = std::sqrt(sum_sq / board.size());
    std::printf("%dx%d: corners %.3f px (of 640x480) RMS from the 640x480 ones\n", size.width, size.height, rms);
    EXPECT_LT(rms, 0.1);
  }
}

// Renders at 640 x 480 and 8192 x 6144 of the same scene (the focal length and the blur in px
// scaled with the image): the corner RMS against truth, in px of each image, no worse at the
// large size than at the small one (within the RMS's own sampling spread, about 10 % for 54
// corners: 1 / sqrt(2 x 54)).
TEST(DetectReal, ChessboardRenderAt8192x6144AsAccurateAsAt640x480) {
  const PlanarTarget board = MakeCheckerboardTarget(9, 6, 25, false).value();
  const Pose pose = Pose::FromAttitude(Attitude::FromDegrees(10, 20, -25), {-100, -60, 600});
  double rms[2] = {0, 0};
  int k = 0;
  for (const double scale : {1.0, 12.8}) {
    Intrinsics camera;
    camera.fx_px = camera.fy_px = 700 * scale;
    camera.width_px = static_cast<int>(640 * scale);
    camera.height_px = static_cast<int>(480 * scale);
    camera.cx_px = (camera.width_px - 1) / 2.0;
    camera.cy_px = (camera.height_px - 1) / 2.0;
    RenderOptions options;
    options.blur_sigma_px = 0.7 * std::max(1.0, scale / 4);  // a lens that does not resolve the finer pixels
    options.noise_dn = 2;
    options.supersampling = 4;
    const RenderedImage r = RenderTarget(camera, board, pose, options).value();
    const Detection d = DetectTarget(r.image, board);
    ASSERT_EQ(d.status, DetectionStatus::kOk) << camera.width_px << ": " << d.message;
    double sum_sq = 0;
    for (int i = 0; i < board.size(); ++i) {
      double best = 1e30;  // the detector's numbering is its own (detect.h): nearest true corner
      for (int j = 0; j < board.size(); ++j) best = std::min(best, (d.pixels[i] - r.truth_px[j]).squaredNorm());
      sum_sq += best;
    }
    rms[k++] = std::sqrt(sum_sq / board.size());
    std::printf("%dx%d render: corner RMS %.4f px\n", camera.width_px, camera.height_px, rms[k - 1]);
  }
  EXPECT_LE(rms[1], 1.1 * rms[0]);
}

}  // namespace
}  // namespace p4pcal
