// SPDX-License-Identifier: Apache-2.0
// Detection per image against the bare OpenCV functions, and batch throughput of the pose
// pipeline. Names: Cold/<target>/p4pcal (the first call in the process), Detect/<target>/
// <p4pcal|opencv_...>, Batch/pose/threads:<T>, Batch/seed_square_pose/threads:<T> against
// Batch/seed_square_opencv_blobs.
#include <benchmark/benchmark.h>

#include <opencv2/aruco.hpp>
#include <opencv2/aruco/charuco.hpp>
#include <opencv2/calib3d.hpp>
#include <opencv2/features2d.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "p4pcal/analysis/design.h"
#include "p4pcal/base/camera.h"
#include "p4pcal/base/pose.h"
#include "p4pcal/base/target.h"
#include "p4pcal/formats/camera_file.h"
#include "p4pcal/formats/design_file.h"
#include "p4pcal/formats/target_spec.h"
#include "p4pcal/vision/detect.h"
#include "p4pcal/vision/image_pose.h"
#include "p4pcal/vision/render.h"

namespace {

using namespace p4pcal;

const std::string kSet = P4PCAL_SOURCE_DIR "/data/opencv-chessboard-9x6-left";

struct Images {
  cv::Mat chessboard;  // real, 640x480
  cv::Mat circles;     // rendered 7x5 circles, 1280x960, 40 deg tilt
  cv::Mat square;      // rendered seed square, 4096x4096
  PlanarTarget board, grid, seed_square;
};

const Images& Get() {
  static const Images images = [] {
    Images im;
    im.chessboard = cv::imread(kSet + "/left01.jpg", cv::IMREAD_GRAYSCALE);
    im.board = MakeCheckerboardTarget(9, 6, 25, false).value();
    Intrinsics c;
    c.fx_px = c.fy_px = 1400;
    c.cx_px = 639.5;
    c.cy_px = 479.5;
    c.width_px = 1280;
    c.height_px = 960;
    im.grid = MakeCirclesTarget(7, 5, 30).value();
    RenderOptions o;
    o.blur_sigma_px = 0.7;
    o.noise_dn = 2;
    im.circles = RenderTarget(c, im.grid, Pose::FromAttitude(Attitude::FromDegrees(10, 40, 5), {0, 0, 600}), o)->image;
    const SystemDesign seed = SeedDesign();
    im.seed_square = MakeSquareTarget(450, 40).value();
    im.square = RenderTarget(seed.camera, im.seed_square, Pose::FromAttitude(Attitude::FromDegrees(30, 5, 5), seed.translation_mm), o)->image;
    return im;
  }();
  return images;
}

void BM_P4pcal(benchmark::State& state, int which) {
  const Images& im = Get();
  const cv::Mat& image = which == 0 ? im.chessboard : which == 1 ? im.circles : im.square;
  const PlanarTarget& target = which == 0 ? im.board : which == 1 ? im.grid : im.seed_square;
  // Outside the timed loop: the detection succeeds with every point, or the figure means nothing.
  const Detection check = DetectTarget(image, target);
  if (check.status != DetectionStatus::kOk || static_cast<int>(check.pixels.size()) != target.size()) {
    state.SkipWithError(("detection failed: " + check.message).c_str());
    return;
  }
  for (auto _ : state) benchmark::DoNotOptimize(DetectTarget(image, target));
}

// The first detection in the process, apart (OpenCV's lazy initialisation, first allocations).
void BM_Cold(benchmark::State& state, int which) {
  const Images& im = Get();
  const cv::Mat& image = which == 0 ? im.chessboard : which == 1 ? im.circles : im.square;
  const PlanarTarget& target = which == 0 ? im.board : which == 1 ? im.grid : im.seed_square;
  for (auto _ : state) benchmark::DoNotOptimize(DetectTarget(image, target));
}

void BM_OpenCvChessboard(benchmark::State& state, bool sb) {
  const Images& im = Get();
  for (auto _ : state) {
    std::vector<cv::Point2f> corners;
    if (sb) {
      cv::findChessboardCornersSB(im.chessboard, cv::Size(9, 6), corners);
    } else {
      cv::findChessboardCorners(im.chessboard, cv::Size(9, 6), corners, cv::CALIB_CB_ADAPTIVE_THRESH | cv::CALIB_CB_NORMALIZE_IMAGE);
      cv::cornerSubPix(im.chessboard, corners, cv::Size(11, 11), cv::Size(-1, -1),
                       cv::TermCriteria(cv::TermCriteria::EPS + cv::TermCriteria::COUNT, 30, 0.001));
    }
    benchmark::DoNotOptimize(corners.data());
  }
}

void BM_OpenCvCircles(benchmark::State& state) {
  const Images& im = Get();
  for (auto _ : state) {
    std::vector<cv::Point2f> centres;
    cv::findCirclesGrid(im.circles, cv::Size(7, 5), centres);
    benchmark::DoNotOptimize(centres.data());
  }
}

void BM_OpenCvBlobs(benchmark::State& state) {
  const Images& im = Get();
  cv::SimpleBlobDetector::Params params;
  params.blobColor = 255;
  params.maxArea = 1e6;
  const auto detector = cv::SimpleBlobDetector::create(params);
  for (auto _ : state) {
    std::vector<cv::KeyPoint> blobs;
    detector->detect(im.square, blobs);
    benchmark::DoNotOptimize(blobs.data());
  }
}

const std::string kSeedSet = P4PCAL_SOURCE_DIR "/data/seed-square-table4";

// `pose` over the nine 4096 x 4096 seed-square images (decoding included), against nine bare
// blob detections on the decoded images (decoding excluded).
// Coded targets on the real frames in data/ against the OpenCV calls a user would make: ChArUco
// by detectMarkers + interpolateCornersCharuco, AprilGrid by detectMarkers with DICT_APRILTAG_36h11
// and a 2-bit border. And chessboards at 4096 x 3072 and 6016 x 4016 (left01 scaled up) against
// findChessboardCorners (which finds nothing there: opencv 23558).
struct Coded {
  cv::Mat charuco, euroc, tum_vi, chess_4096, chess_6016, charuco_occluded;
  PlanarTarget charuco_target, aprilgrid, board;
};

const Coded& GetCoded() {
  static const Coded coded = [] {
    Coded c;
    c.charuco = cv::imread(P4PCAL_SOURCE_DIR "/data/charuco-5x7-tutorial/img_00.jpg", cv::IMREAD_GRAYSCALE);
    c.charuco_occluded =
        cv::imread(P4PCAL_SOURCE_DIR "/data/charuco-5x7-tutorial/chocclusion_original.jpg", cv::IMREAD_GRAYSCALE);
    c.euroc = cv::imread(P4PCAL_SOURCE_DIR "/data/aprilgrid-6x6-frames/EuRoC.png", cv::IMREAD_GRAYSCALE);
    c.tum_vi = cv::imread(P4PCAL_SOURCE_DIR "/data/aprilgrid-6x6-frames/TUM_VI.png", cv::IMREAD_GRAYSCALE);
    const cv::Mat left01 = cv::imread(kSet + "/left01.jpg", cv::IMREAD_GRAYSCALE);
    cv::resize(left01, c.chess_4096, cv::Size(4096, 3072), 0, 0, cv::INTER_CUBIC);
    cv::resize(left01, c.chess_6016, cv::Size(6016, 4016), 0, 0, cv::INTER_CUBIC);
    c.charuco_target = ParseTargetSpec("charuco:5x7:40:20:DICT_6X6_250").value();
    c.aprilgrid = ParseTargetSpec("aprilgrid:6x6:88:0.3").value();
    c.board = MakeCheckerboardTarget(9, 6, 25, false).value();
    return c;
  }();
  return coded;
}

const cv::Mat& CodedImage(int which) {
  const Coded& c = GetCoded();
  const cv::Mat* images[] = {&c.charuco, &c.euroc, &c.tum_vi, &c.chess_4096, &c.chess_6016, &c.charuco_occluded};
  return *images[which];
}

const PlanarTarget& CodedTarget(int which) {
  const Coded& c = GetCoded();
  return which == 0 || which == 5 ? c.charuco_target : which <= 2 ? c.aprilgrid : c.board;
}

void BM_P4pcalCoded(benchmark::State& state, int which) {
  const Detection check = DetectTarget(CodedImage(which), CodedTarget(which));
  if (check.status != DetectionStatus::kOk) {
    state.SkipWithError(("detection failed: " + check.message).c_str());
    return;
  }
  state.counters["points"] = static_cast<double>(check.ids.size());
  for (auto _ : state) benchmark::DoNotOptimize(DetectTarget(CodedImage(which), CodedTarget(which)));
}

void BM_OpenCvCharuco(benchmark::State& state, int which) {
  const cv::Ptr<cv::aruco::Dictionary> dict = cv::aruco::getPredefinedDictionary(cv::aruco::DICT_6X6_250);
  const cv::Ptr<cv::aruco::CharucoBoard> board = cv::aruco::CharucoBoard::create(5, 7, 40.f, 20.f, dict);
  size_t points = 0;
  for (auto _ : state) {
    std::vector<std::vector<cv::Point2f>> corners;
    std::vector<int> ids;
    cv::aruco::detectMarkers(CodedImage(which), dict, corners, ids);
    std::vector<cv::Point2f> charuco;
    std::vector<int> charuco_ids;
    if (!ids.empty()) cv::aruco::interpolateCornersCharuco(corners, ids, CodedImage(which), board, charuco, charuco_ids);
    points = charuco_ids.size();
    benchmark::DoNotOptimize(charuco.data());
  }
  state.counters["points"] = static_cast<double>(points);
}

void BM_OpenCvAprilGrid(benchmark::State& state, int which) {
  const cv::Ptr<cv::aruco::Dictionary> dict = cv::aruco::getPredefinedDictionary(cv::aruco::DICT_APRILTAG_36h11);
  cv::Ptr<cv::aruco::DetectorParameters> params = cv::aruco::DetectorParameters::create();
  params->markerBorderBits = 2;
  size_t tags = 0;
  for (auto _ : state) {
    std::vector<std::vector<cv::Point2f>> corners;
    std::vector<int> ids;
    cv::aruco::detectMarkers(CodedImage(which), dict, corners, ids, params);
    tags = ids.size();
    benchmark::DoNotOptimize(corners.data());
  }
  state.counters["points"] = static_cast<double>(4 * tags);
}

void BM_OpenCvLargeChessboard(benchmark::State& state, int which) {
  bool found = false;
  for (auto _ : state) {
    std::vector<cv::Point2f> corners;
    found = cv::findChessboardCorners(CodedImage(which), cv::Size(9, 6), corners,
                                      cv::CALIB_CB_ADAPTIVE_THRESH | cv::CALIB_CB_NORMALIZE_IMAGE);
    benchmark::DoNotOptimize(corners.data());
  }
  state.counters["points"] = found ? 54 : 0;
}

void BM_SeedBatch(benchmark::State& state) {
  const Intrinsics camera = LoadCameraFile(kSeedSet + "/camera.yaml").value();
  const std::vector<std::string> images = ExpandImagePaths({kSeedSet}).value();
  ImagePoseOptions options;
  options.run.threads = static_cast<int>(state.range(0));
  options.pixel_sigma_px = 0.3;
  const PlanarTarget square = MakeSquareTarget(450, 40).value();
  for (const ImagePose& p : EstimateImagePoses(images, camera, square, options)) {
    if (!p.ok()) {
      state.SkipWithError((p.image + ": " + p.message).c_str());
      return;
    }
  }
  for (auto _ : state) benchmark::DoNotOptimize(EstimateImagePoses(images, camera, square, options));
  state.SetItemsProcessed(state.iterations() * images.size());
}

void BM_SeedBlobs(benchmark::State& state) {
  std::vector<cv::Mat> decoded;
  for (const std::string& path : ExpandImagePaths({kSeedSet}).value()) decoded.push_back(cv::imread(path, cv::IMREAD_GRAYSCALE));
  cv::SimpleBlobDetector::Params params;
  params.blobColor = 255;
  params.maxArea = 1e6;
  const auto detector = cv::SimpleBlobDetector::create(params);
  for (auto _ : state) {
    for (const cv::Mat& image : decoded) {
      std::vector<cv::KeyPoint> blobs;
      detector->detect(image, blobs);
      benchmark::DoNotOptimize(blobs.data());
    }
  }
  state.SetItemsProcessed(state.iterations() * decoded.size());
}

void BM_Batch(benchmark::State& state) {
  const Intrinsics camera = LoadCameraFile(kSet + "/camera.yaml").value();
  const std::vector<std::string> images = ExpandImagePaths({kSet}).value();
  ImagePoseOptions options;
  options.run.threads = static_cast<int>(state.range(0));
  for (auto _ : state) benchmark::DoNotOptimize(EstimateImagePoses(images, camera, Get().board, options));
  state.SetItemsProcessed(state.iterations() * images.size());
}

BENCHMARK_CAPTURE(BM_Cold, square, 2)->Name("Cold/seed_square/p4pcal")->Iterations(1)->Repetitions(1)->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_Cold, checkerboard, 0)->Name("Cold/checkerboard/p4pcal")->Iterations(1)->Repetitions(1)->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_Cold, circles, 1)->Name("Cold/circles7x5/p4pcal")->Iterations(1)->Repetitions(1)->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_P4pcal, checkerboard, 0)->Name("Detect/checkerboard/p4pcal")->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_OpenCvChessboard, classic, false)->Name("Detect/checkerboard/opencv_classic_subpix11")->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_OpenCvChessboard, sb, true)->Name("Detect/checkerboard/opencv_sb")->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_P4pcal, circles, 1)->Name("Detect/circles7x5/p4pcal")->Unit(benchmark::kMillisecond);
BENCHMARK(BM_OpenCvCircles)->Name("Detect/circles7x5/opencv_findcirclesgrid")->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_P4pcal, square, 2)->Name("Detect/seed_square/p4pcal")->Unit(benchmark::kMillisecond);
BENCHMARK(BM_OpenCvBlobs)->Name("Detect/seed_square/opencv_blobs")->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_P4pcalCoded, charuco, 0)->Name("Detect/charuco/p4pcal")->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_OpenCvCharuco, charuco, 0)->Name("Detect/charuco/opencv_aruco_interpolate")->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_P4pcalCoded, charuco_occluded, 5)->Name("Detect/charuco_occluded/p4pcal")->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_OpenCvCharuco, charuco_occluded, 5)
    ->Name("Detect/charuco_occluded/opencv_aruco_interpolate")
    ->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_P4pcalCoded, euroc, 1)->Name("Detect/aprilgrid_euroc/p4pcal")->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_OpenCvAprilGrid, euroc, 1)->Name("Detect/aprilgrid_euroc/opencv_aruco_2bit")->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_P4pcalCoded, tum_vi, 2)->Name("Detect/aprilgrid_tum_vi/p4pcal")->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_OpenCvAprilGrid, tum_vi, 2)->Name("Detect/aprilgrid_tum_vi/opencv_aruco_2bit")->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_P4pcalCoded, chess4096, 3)->Name("Detect/checkerboard_4096x3072/p4pcal")->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_OpenCvLargeChessboard, chess4096, 3)->Name("Detect/checkerboard_4096x3072/opencv_classic")->Iterations(1)->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_P4pcalCoded, chess6016, 4)->Name("Detect/checkerboard_6016x4016/p4pcal")->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_OpenCvLargeChessboard, chess6016, 4)->Name("Detect/checkerboard_6016x4016/opencv_classic")->Iterations(1)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_SeedBatch)->Name("Batch/seed_square_pose")->ArgName("threads")->Arg(1)->Arg(2)->UseRealTime()->Unit(benchmark::kMillisecond);
BENCHMARK(BM_SeedBlobs)->Name("Batch/seed_square_opencv_blobs")->UseRealTime()->Unit(benchmark::kMillisecond);
BENCHMARK(BM_Batch)->Name("Batch/pose")->ArgName("threads")->Arg(1)->Arg(2)->UseRealTime()->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
