// SPDX-License-Identifier: Apache-2.0
// Intrinsic calibration, the solve alone (detection excluded), against cv::calibrateCamera on
// the same corners with the same model (opencv5: OpenCV's default flags). Names:
//   Calibrate/<p4pcal|opencv|opencv_extended>/<left13|synthetic120|fisheye29>
// left13: the real 9x6 set's corners (p4pcal's detector); synthetic120: 120 views of a 9x6
// board by a 1280x960 camera with distortion, 0.3 px noise; fisheye29: the real fisheye set's
// corners (p4pcal's detector), p4pcal's kb4 against cv::fisheye::calibrate (FIX_SKEW,
// RECOMPUTE_EXTRINSIC; opencv_extended: the same, it has no standard deviations to add). p4pcal's time includes its
// covariance and projection-uncertainty grids (counter `uncertainty_share`); OpenCV's
// calibrateCamera returns no uncertainty, calibrateCameraExtended its standard deviations.
// Every p4pcal result is checked against OpenCV's outside the timed loop.
#include <benchmark/benchmark.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <limits>
#include <random>
#include <string>
#include <utility>
#include <vector>

#include <opencv2/calib3d.hpp>
#include <opencv2/imgcodecs.hpp>

#include "p4pcal/base/camera.h"
#include "p4pcal/base/pose.h"
#include "p4pcal/base/target.h"
#include "p4pcal/calibration/calibrate.h"
#include "p4pcal/calibration/next_view.h"
#include "p4pcal/vision/detect.h"

namespace {

using namespace p4pcal;

struct Set {
  bool fisheye = false;
  PlanarTarget board;
  int width = 0, height = 0;
  std::vector<CalibrationView> views;
  std::vector<std::vector<cv::Point3f>> object;
  std::vector<std::vector<cv::Point2f>> image;
};

void FillOpenCv(Set* s) {
  for (const CalibrationView& v : s->views) {
    s->object.emplace_back();
    s->image.emplace_back();
    for (int i = 0; i < s->board.size(); ++i) {
      s->object.back().emplace_back(s->board.points_mm[i](0), s->board.points_mm[i](1), 0.f);
      s->image.back().emplace_back(v.pixels_px[i](0), v.pixels_px[i](1));
    }
  }
}

Set RealSet(const std::string& name, double square_mm, int width, int height) {
  Set s;
  s.board = MakeCheckerboardTarget(9, 6, square_mm).value();
  s.width = width;
  s.height = height;
  std::vector<std::string> files;
  for (const auto& e : std::filesystem::directory_iterator(std::string(P4PCAL_SOURCE_DIR) + "/data/" + name)) {
    if (e.path().extension() == ".jpg") files.push_back(e.path().string());
  }
  std::sort(files.begin(), files.end());
  for (const std::string& f : files) {
    const Detection d = DetectTarget(cv::imread(f, cv::IMREAD_GRAYSCALE), s.board);
    if (d.status == DetectionStatus::kOk) s.views.push_back({f, d.pixels, {}, DetectionStatus::kOk, ""});
  }
  FillOpenCv(&s);
  return s;
}

Set Synthetic(int count) {
  Set s;
  s.board = MakeCheckerboardTarget(9, 6, 30).value();
  Intrinsics camera;
  camera.fx_px = 1000;
  camera.fy_px = 1002;
  camera.cx_px = 645.3;
  camera.cy_px = 478.1;
  camera.width_px = s.width = 1280;
  camera.height_px = s.height = 960;
  camera.distortion = {-0.25, 0.08, 0.0008, -0.0005, -0.01};
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> tilt(-35, 35), spin(-30, 30), depth(500, 900), unit(-1, 1);
  std::normal_distribution<double> noise(0, 0.3);
  while (static_cast<int>(s.views.size()) < count) {
    const double z = depth(rng);
    const Pose pose{(Eigen::AngleAxisd(tilt(rng) * M_PI / 180, Eigen::Vector3d::UnitX()) *
                     Eigen::AngleAxisd(tilt(rng) * M_PI / 180, Eigen::Vector3d::UnitY()) *
                     Eigen::AngleAxisd(spin(rng) * M_PI / 180, Eigen::Vector3d::UnitZ()))
                        .toRotationMatrix(),
                    Eigen::Vector3d(unit(rng) * 0.45 * z * 1.28, unit(rng) * 0.45 * z * 0.96, z)};
    StatusOr<std::vector<Eigen::Vector2d>> px = ProjectTarget(camera, pose, s.board);
    if (!px.ok()) continue;
    bool inside = true;
    for (Eigen::Vector2d& p : *px) {
      inside = inside && p(0) > 20 && p(1) > 20 && p(0) < 1259 && p(1) < 939;
      p += Eigen::Vector2d(noise(rng), noise(rng));
    }
    if (inside) s.views.push_back({"synthetic", *px, {}, DetectionStatus::kOk, ""});
  }
  FillOpenCv(&s);
  return s;
}

Set Fisheye29() {
  Set s = RealSet("fisheye-chessboard-9x6-left", 24.23, 960, 600);
  s.fisheye = true;
  return s;
}

const Set& GetSet(int which) {
  static const Set sets[3] = {RealSet("opencv-chessboard-9x6-left", 25, 640, 480), Synthetic(120), Fisheye29()};
  return sets[which];
}

CalibrateOptions OptionsFor(const Set& s) {
  CalibrateOptions o;
  if (s.fisheye) o.model = CameraModel::kKb4;
  return o;
}

double OpenCv(const Set& s, cv::Mat* k, cv::Mat* dist, bool extended) {
  if (s.fisheye) {
    std::vector<cv::Vec3d> rvecs, tvecs;
    return cv::fisheye::calibrate(s.object, s.image, cv::Size(s.width, s.height), *k, *dist, rvecs, tvecs,
                                  cv::fisheye::CALIB_FIX_SKEW | cv::fisheye::CALIB_RECOMPUTE_EXTRINSIC);
  }
  std::vector<cv::Mat> rvecs, tvecs;
  if (!extended) return cv::calibrateCamera(s.object, s.image, cv::Size(s.width, s.height), *k, *dist, rvecs, tvecs);
  cv::Mat sd_i, sd_e, errors;
  return cv::calibrateCamera(s.object, s.image, cv::Size(s.width, s.height), *k, *dist, rvecs, tvecs, sd_i, sd_e,
                             errors);
}

void BM_P4pcal(benchmark::State& state, int set) {
  const Set& s = GetSet(set);
  // Outside the timed loop: the same minimum as OpenCV (whose default stop is 30 iterations:
  // it may stop a little short, so the RMS agrees to 1e-5 relative, the intrinsics well within
  // a standard deviation).
  {
    const auto first = std::chrono::steady_clock::now();
    const Calibration c = Calibrate(s.board, s.width, s.height, s.views, OptionsFor(s)).value();
    state.counters["first_call_ms"] = 1e3 * std::chrono::duration<double>(std::chrono::steady_clock::now() - first).count();
    cv::Mat k, d;
    const double rms = OpenCv(s, &k, &d, false);
    if (std::abs(c.rms_px - rms) > 1e-5 * rms || std::abs(c.camera.fx_px - k.at<double>(0, 0)) > c.StdDev()(0)) {
      std::fprintf(stderr, "calibrate_bench: p4pcal (rms %.9g, fx %.9g) differs from OpenCV (rms %.9g, fx %.9g)\n",
                   c.rms_px, c.camera.fx_px, rms, k.at<double>(0, 0));
      std::abort();
    }
  }
  double total = 0, uncertainty = 0;
  for (auto _ : state) {
    const StatusOr<Calibration> c = Calibrate(s.board, s.width, s.height, s.views, OptionsFor(s));
    benchmark::DoNotOptimize(c.ok());
    total += c->solve_seconds + c->uncertainty_seconds;
    uncertainty += c->uncertainty_seconds;
  }
  state.counters["uncertainty_share"] = uncertainty / total;
}

void BM_OpenCv(benchmark::State& state, int set) {
  const Set& s = GetSet(set);
  {
    const auto first = std::chrono::steady_clock::now();
    cv::Mat k, d;
    OpenCv(s, &k, &d, false);
    state.counters["first_call_ms"] = 1e3 * std::chrono::duration<double>(std::chrono::steady_clock::now() - first).count();
  }
  for (auto _ : state) {
    cv::Mat k, d;
    benchmark::DoNotOptimize(OpenCv(s, &k, &d, false));
  }
}

void BM_OpenCvExtended(benchmark::State& state, int set) {
  const Set& s = GetSet(set);
  for (auto _ : state) {
    cv::Mat k, d;
    benchmark::DoNotOptimize(OpenCv(s, &k, &d, true));
  }
}

// 1000 feasible candidate poses of left13's board for its calibrated camera: tilted up to 45 deg,
// 250-700 mm away, every point inside the image.
std::vector<Pose> Candidates(const Set& s, const Intrinsics& camera) {
  std::mt19937_64 rng(21);
  std::uniform_real_distribution<double> tilt(-45, 45), spin(-180, 180), depth(250, 700), unit(-1, 1);
  std::vector<Pose> poses;
  while (poses.size() < 1000) {
    const double z = depth(rng);
    const Pose pose{(Eigen::AngleAxisd(tilt(rng) * M_PI / 180, Eigen::Vector3d::UnitX()) *
                     Eigen::AngleAxisd(tilt(rng) * M_PI / 180, Eigen::Vector3d::UnitY()) *
                     Eigen::AngleAxisd(spin(rng) * M_PI / 180, Eigen::Vector3d::UnitZ()))
                        .toRotationMatrix(),
                    Eigen::Vector3d(unit(rng) * 0.3 * z - 100, unit(rng) * 0.3 * z - 60, z)};
    StatusOr<std::vector<Eigen::Vector2d>> px = ProjectTarget(camera, pose, s.board);
    if (!px.ok()) continue;
    bool inside = true;
    for (const Eigen::Vector2d& p : *px) inside = inside && p(0) > 5 && p(1) > 5 && p(0) < s.width - 6 && p(1) < s.height - 6;
    if (inside) poses.push_back(pose);
  }
  return poses;
}

// next-view after the calibration of left13 (13 views of the 9 x 6 board), one thread: its planner
// built, 1000 candidate poses scored and the best found.
void BM_NextView(benchmark::State& state) {
  const Set& s = GetSet(0);
  const CalibrateOptions options = OptionsFor(s);
  const Calibration c = Calibrate(s.board, s.width, s.height, s.views, options).value();
  const std::vector<Pose> candidates = Candidates(s, c.camera);
  auto run = [&] {
    const NextViewPlanner planner = NextViewPlanner::Create(c).value();
    double best = std::numeric_limits<double>::infinity();
    for (const Pose& pose : candidates) best = std::min(best, planner.WithPose(pose).value().objective);
    return best;
  };
  {
    const auto first = std::chrono::steady_clock::now();
    benchmark::DoNotOptimize(run());
    state.counters["first_call_ms"] = 1e3 * std::chrono::duration<double>(std::chrono::steady_clock::now() - first).count();
  }
  for (auto _ : state) benchmark::DoNotOptimize(run());
  state.SetItemsProcessed(state.iterations() * 1000);
}

// `p4pcal next-view`'s search for the same calibration: SuggestViews' defaults (1000 poses
// sampled, the best 8 refined by 60 steps each); counters: how many were feasible and scored.
void BM_NextViewSearch(benchmark::State& state) {
  const Set& s = GetSet(0);
  const CalibrateOptions options = OptionsFor(s);
  const Calibration c = Calibrate(s.board, s.width, s.height, s.views, options).value();
  ViewSuggestions last;
  for (auto _ : state) {
    const NextViewPlanner planner = NextViewPlanner::Create(c).value();
    last = SuggestViews(planner, FeasiblePoses(), 5).value();
  }
  state.counters["feasible"] = last.feasible;
  state.counters["scored"] = last.scored;
}

// What a user would otherwise do to score a candidate frame: cv::calibrateCamera (the extended
// form, for its standard deviations) of left13 with the frame added; 10 candidates (left13's own
// views again) per iteration, items/s is candidates/s.
void BM_NextViewByRecalibration(benchmark::State& state) {
  const Set& s = GetSet(0);
  for (auto _ : state) {
    for (int k = 0; k < 10; ++k) {
      std::vector<std::vector<cv::Point3f>> object = s.object;
      std::vector<std::vector<cv::Point2f>> image = s.image;
      object.push_back(s.object[0]);
      image.push_back(s.image[(k + 1) % s.image.size()]);
      cv::Mat camera, distortion, sd_i, sd_e, errors;
      std::vector<cv::Mat> rvecs, tvecs;
      benchmark::DoNotOptimize(cv::calibrateCamera(object, image, cv::Size(s.width, s.height), camera, distortion, rvecs,
                                                   tvecs, sd_i, sd_e, errors));
    }
  }
  state.SetItemsProcessed(state.iterations() * 10);
}

}  // namespace

int main(int argc, char** argv) {
  const std::pair<const char*, void (*)(benchmark::State&, int)> methods[] = {
      {"p4pcal", BM_P4pcal}, {"opencv", BM_OpenCv}, {"opencv_extended", BM_OpenCvExtended}};
  const char* sets[] = {"left13", "synthetic120", "fisheye29"};
  for (const auto& [method, function] : methods) {
    for (int set = 0; set < 3; ++set) {
      benchmark::RegisterBenchmark((std::string("Calibrate/") + method + "/" + sets[set]).c_str(),
                                   [function = function, set](benchmark::State& state) { function(state, set); })
          ->Unit(benchmark::kMillisecond);
    }
  }
  benchmark::RegisterBenchmark("NextView/1000", BM_NextView)->Unit(benchmark::kMillisecond);
  benchmark::RegisterBenchmark("NextView/search", BM_NextViewSearch)->Unit(benchmark::kMillisecond);
  benchmark::RegisterBenchmark("NextView/opencv_recalibrate_10", BM_NextViewByRecalibration)->Unit(benchmark::kMillisecond);
  benchmark::Initialize(&argc, argv);
  benchmark::RunSpecifiedBenchmarks();
  return 0;
}
