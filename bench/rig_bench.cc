// SPDX-License-Identifier: Apache-2.0
// Rigs (calibration/rig.h, analysis/triangulate.h) against what a user would otherwise run in
// OpenCV, on the same input in the same binary. Names:
//   Calibrate/p4pcal/stereo13: CalibrateRig on OpenCV's stereo sample's own corners (13 pairs,
//     findChessboardCorners + cornerSubPix 11 x 11): both cameras' calibrations, the joint solve and
//     its covariance;
//   Calibrate/opencv/stereo13: cv::calibrateCamera of each camera, then cv::stereoCalibrate with
//     CALIB_USE_INTRINSIC_GUESS (the same problem; no uncertainty);
//   Triangulate/p4pcal/1e5: 1e5 points of a 2-camera rig with their full covariance (both parts);
//   Triangulate/opencv/1e5: cv::undistortPoints of both cameras' pixels, then cv::triangulatePoints
//     (linear, no covariance).
// Each first checks its result against the other's outside the timed loop.
#include <benchmark/benchmark.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <random>
#include <string>
#include <vector>

#include <Eigen/Geometry>
#include <opencv2/calib3d.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "p4pcal/analysis/triangulate.h"
#include "p4pcal/base/camera.h"
#include "p4pcal/calibration/rig.h"
#include "p4pcal/formats/target_spec.h"

namespace {

using namespace p4pcal;

struct Stereo {
  std::vector<std::vector<cv::Point3f>> object;
  std::vector<std::vector<cv::Point2f>> left, right;
  std::vector<RigCamera> cameras;
  PlanarTarget target;
};

std::vector<cv::Point2f> Corners(const std::string& file) {
  const cv::Mat image = cv::imread(file, cv::IMREAD_GRAYSCALE);
  std::vector<cv::Point2f> corners;
  if (image.empty() || !cv::findChessboardCorners(image, cv::Size(9, 6), corners,
                                                  cv::CALIB_CB_ADAPTIVE_THRESH | cv::CALIB_CB_NORMALIZE_IMAGE)) {
    return {};
  }
  cv::cornerSubPix(image, corners, cv::Size(11, 11), cv::Size(-1, -1),
                   cv::TermCriteria(cv::TermCriteria::COUNT + cv::TermCriteria::EPS, 30, 0.01));
  return corners;
}

const Stereo& GetStereo() {
  static const Stereo s = [] {
    Stereo s;
    s.target = ParseTargetSpec("checkerboard:9x6:25").value();
    s.cameras = {{"left", 640, 480, {}, {}, {}}, {"right", 640, 480, {}, {}, {}}};
    const std::string dir = std::string(P4PCAL_SOURCE_DIR) + "/data/opencv-stereo-9x6/";
    for (const char* frame : {"01", "02", "03", "04", "05", "06", "07", "08", "09", "11", "12", "13", "14"}) {
      const std::vector<cv::Point2f> a = Corners(dir + "left" + frame + ".jpg"), b = Corners(dir + "right" + frame + ".jpg");
      if (a.empty() || b.empty()) continue;
      s.object.emplace_back();
      for (const Eigen::Vector2d& p : s.target.points_mm) s.object.back().emplace_back(p(0), p(1), 0.f);
      s.left.push_back(a);
      s.right.push_back(b);
      for (int c = 0; c < 2; ++c) {
        CalibrationView v;
        v.name = std::string(c == 0 ? "left" : "right") + frame;
        for (const cv::Point2f& p : c == 0 ? a : b) v.pixels_px.emplace_back(p.x, p.y);
        s.cameras[c].views.push_back(v);
        s.cameras[c].frames.push_back(frame);
      }
    }
    return s;
  }();
  return s;
}

// OpenCV: both cameras alone, then stereoCalibrate from them; T.
cv::Mat OpenCvStereo(const Stereo& s, double* rms) {
  cv::Mat k1, d1, k2, d2, r, t, e, f;
  std::vector<cv::Mat> rv, tv;
  cv::calibrateCamera(s.object, s.left, cv::Size(640, 480), k1, d1, rv, tv);
  cv::calibrateCamera(s.object, s.right, cv::Size(640, 480), k2, d2, rv, tv);
  *rms = cv::stereoCalibrate(s.object, s.left, s.right, k1, d1, k2, d2, cv::Size(640, 480), r, t, e, f,
                             cv::CALIB_USE_INTRINSIC_GUESS);
  return t;
}

double Milliseconds(std::chrono::steady_clock::time_point from) {
  return 1e3 * std::chrono::duration<double>(std::chrono::steady_clock::now() - from).count();
}

void BM_RigP4pcal(benchmark::State& state) {
  const Stereo& s = GetStereo();
  {
    const auto first = std::chrono::steady_clock::now();
    const RigCalibration rig = CalibrateRig(s.target, s.cameras).value();
    state.counters["first_call_ms"] = Milliseconds(first);
    double rms = 0;
    const cv::Mat t = OpenCvStereo(s, &rms);
    // OpenCV's default stop (30 iterations or 1e-6) may leave it short of the minimum: 0.01 mm.
    for (int i = 0; i < 3; ++i) {
      if (std::abs(rig.camera_from_reference[1].translation_mm(i) - t.at<double>(i)) > 0.01) {
        std::fprintf(stderr, "rig_bench: p4pcal's T differs from OpenCV's in %d\n", i);
        std::abort();
      }
    }
  }
  for (auto _ : state) benchmark::DoNotOptimize(CalibrateRig(s.target, s.cameras).ok());
}

void BM_RigOpenCv(benchmark::State& state) {
  const Stereo& s = GetStereo();
  double rms = 0;
  {
    const auto first = std::chrono::steady_clock::now();
    OpenCvStereo(s, &rms);
    state.counters["first_call_ms"] = Milliseconds(first);
  }
  for (auto _ : state) benchmark::DoNotOptimize(OpenCvStereo(s, &rms));
}

// The stereo sample's rig and 1e5 points in front of it (0.4-3 m, inside both images), their exact
// pixels.
struct Points {
  RigCalibration rig;
  std::vector<RigObservation> observations;
  std::vector<Eigen::Vector3d> truth;
};

const Points& GetPoints() {
  static const Points p = [] {
    Points p;
    p.rig = CalibrateRig(GetStereo().target, GetStereo().cameras).value();
    std::mt19937_64 rng(3);
    std::uniform_real_distribution<double> unit(-1, 1), depth(400, 3000);
    while (p.truth.size() < 100000) {
      const double z = depth(rng);
      const Eigen::Vector3d x(unit(rng) * 0.3 * z, unit(rng) * 0.25 * z, z);
      Eigen::Vector2d px[2];
      bool inside = true;
      for (int c = 0; c < 2; ++c) {
        inside = inside && PixelFromCamera(p.rig.intrinsics[c], p.rig.camera_from_reference[c].Apply(x), &px[c]) &&
                 px[c](0) > 0 && px[c](1) > 0 && px[c](0) < 639 && px[c](1) < 479;
      }
      if (!inside) continue;
      const std::string name = std::to_string(p.truth.size());
      p.truth.push_back(x);
      for (int c = 0; c < 2; ++c) p.observations.push_back({name, p.rig.names[c], px[c]});
    }
    return p;
  }();
  return p;
}

cv::Mat OpenCvTriangulate(const Points& p) {
  std::vector<cv::Point2f> image[2];
  for (size_t i = 0; i < p.observations.size(); ++i) {
    image[i % 2].emplace_back(static_cast<float>(p.observations[i].pixel_px(0)), static_cast<float>(p.observations[i].pixel_px(1)));
  }
  cv::Mat projection[2];
  std::vector<cv::Point2f> normalized[2];
  for (int c = 0; c < 2; ++c) {
    const Intrinsics& camera = p.rig.intrinsics[c];
    const cv::Matx33d k(camera.fx_px, 0, camera.cx_px, 0, camera.fy_px, camera.cy_px, 0, 0, 1);
    const std::vector<double> d = {camera.distortion.k1, camera.distortion.k2, camera.distortion.p1, camera.distortion.p2,
                                   camera.distortion.k3};
    cv::undistortPoints(image[c], normalized[c], k, d);
    const Pose& pose = p.rig.camera_from_reference[c];
    projection[c] = cv::Mat(3, 4, CV_64F);
    for (int i = 0; i < 3; ++i) {
      for (int j = 0; j < 3; ++j) projection[c].at<double>(i, j) = pose.rotation(i, j);
      projection[c].at<double>(i, 3) = pose.translation_mm(i);
    }
  }
  cv::Mat points;
  cv::triangulatePoints(projection[0], projection[1], normalized[0], normalized[1], points);
  return points;
}

void BM_TriangulateP4pcal(benchmark::State& state) {
  const Points& p = GetPoints();
  {
    const auto first = std::chrono::steady_clock::now();
    const Triangulation t = Triangulate(p.rig, p.observations).value();
    state.counters["first_call_ms"] = Milliseconds(first);
    // Exact pixels: the truth to the solve's convergence (1e-6 mm).
    for (size_t i = 0; i < p.truth.size(); ++i) {
      if ((t.points[i].position_mm - p.truth[i]).norm() > 1e-6) {
        std::fprintf(stderr, "rig_bench: point %zu is not where its exact pixels put it\n", i);
        std::abort();
      }
    }
  }
  for (auto _ : state) benchmark::DoNotOptimize(Triangulate(p.rig, p.observations).ok());
  state.SetItemsProcessed(state.iterations() * static_cast<long long>(p.truth.size()));
}

void BM_TriangulateOpenCv(benchmark::State& state) {
  const Points& p = GetPoints();
  {
    // undistortPoints' float pixels and iterations: 0.1 mm at 3 m.
    const cv::Mat x = OpenCvTriangulate(p);
    for (int i = 0; i < x.cols; ++i) {
      const Eigen::Vector3d point(x.at<float>(0, i) / x.at<float>(3, i), x.at<float>(1, i) / x.at<float>(3, i),
                                  x.at<float>(2, i) / x.at<float>(3, i));
      if ((point - p.truth[i]).norm() > 0.1) {
        std::fprintf(stderr, "rig_bench: OpenCV's point %d is %.3g mm off\n", i, (point - p.truth[i]).norm());
        std::abort();
      }
    }
  }
  for (auto _ : state) benchmark::DoNotOptimize(OpenCvTriangulate(p).rows);
  state.SetItemsProcessed(state.iterations() * static_cast<long long>(p.truth.size()));
}

}  // namespace

BENCHMARK(BM_RigP4pcal)->Name("Calibrate/p4pcal/stereo13")->Unit(benchmark::kMillisecond);
BENCHMARK(BM_RigOpenCv)->Name("Calibrate/opencv/stereo13")->Unit(benchmark::kMillisecond);
BENCHMARK(BM_TriangulateP4pcal)->Name("Triangulate/p4pcal/1e5")->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_TriangulateOpenCv)->Name("Triangulate/opencv/1e5")->Unit(benchmark::kMillisecond)->UseRealTime();

BENCHMARK_MAIN();
