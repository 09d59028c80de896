// SPDX-License-Identifier: Apache-2.0
// The splined model's calibration at the size mrcal's users run it (issue 31): 186 synthetic views
// of a 10 x 10 chessboard (30 mm) by a 6016 x 4016 camera (f 4000 px, opencv5 distortion), 0.3 px
// noise, model splined:3:30:20:80 (1204 intrinsics), board warp, no outlier rejection. Name:
//   Calibrate/p4pcal/splined        (real time: the lean start, the splined solve, the uncertainty)
// mrcal 2.2 (`mrcal-calibrate-cameras`, Python) cannot run in this binary: `--write_corners=FILE`
// writes the same views as mrcal's corners cache and exits, and bench/mrcal_splined.py times mrcal
// on it (make bench does both). Outside the timed loop the fit is checked against the noise: the
// RMS per point within 5 % of 0.3 sqrt(2 (1 - P/N)) px.
#include <benchmark/benchmark.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <random>
#include <string>
#include <vector>

#include <sys/resource.h>

#include "p4pcal/base/camera.h"
#include "p4pcal/base/pose.h"
#include "p4pcal/base/target.h"
#include "p4pcal/calibration/calibrate.h"
#include "p4pcal/formats/corners_file.h"

namespace {

using namespace p4pcal;

constexpr int kViews = 186, kWidth = 6016, kHeight = 4016;
constexpr double kNoisePx = 0.3;

struct Scene {
  PlanarTarget board = MakeCheckerboardTarget(10, 10, 30).value();
  std::vector<CalibrationView> views;
};

// Views tilted up to 40 deg, 800-1600 mm away, every point inside the image.
Scene MakeScene() {
  Scene s;
  Intrinsics camera;
  camera.fx_px = camera.fy_px = 4000;
  camera.cx_px = 3007.5;
  camera.cy_px = 2007.5;
  camera.width_px = kWidth;
  camera.height_px = kHeight;
  camera.distortion = {-0.12, 0.09, 0.0004, -0.0003, -0.02};
  std::mt19937_64 rng(31);
  std::uniform_real_distribution<double> tilt(-40, 40), spin(-180, 180), depth(800, 1600), unit(-1, 1);
  std::normal_distribution<double> noise(0, kNoisePx);
  while (static_cast<int>(s.views.size()) < kViews) {
    const double z = depth(rng);
    const Eigen::Vector3d centre(unit(rng) * 0.35 * z * kWidth / 4000, unit(rng) * 0.35 * z * kHeight / 4000, z);
    const Eigen::Matrix3d r = (Eigen::AngleAxisd(tilt(rng) * M_PI / 180, Eigen::Vector3d::UnitX()) *
                               Eigen::AngleAxisd(tilt(rng) * M_PI / 180, Eigen::Vector3d::UnitY()) *
                               Eigen::AngleAxisd(spin(rng) * M_PI / 180, Eigen::Vector3d::UnitZ()))
                                  .toRotationMatrix();
    const Pose pose{r, centre - r * Eigen::Vector3d(135, 135, 0)};  // the board's centre at `centre`
    StatusOr<std::vector<Eigen::Vector2d>> px = ProjectTarget(camera, pose, s.board);
    if (!px.ok()) continue;
    bool inside = true;
    for (Eigen::Vector2d& p : *px) {
      inside = inside && p(0) > 10 && p(1) > 10 && p(0) < kWidth - 10 && p(1) < kHeight - 10;
      p += Eigen::Vector2d(noise(rng), noise(rng));
    }
    if (inside) s.views.push_back({"frame" + std::to_string(1000 + s.views.size()) + ".png", *px, {}, DetectionStatus::kOk, ""});
  }
  return s;
}

const Scene& GetScene() {
  static const Scene scene = MakeScene();
  return scene;
}

CalibrateOptions SplinedOptions() {
  CalibrateOptions o;
  o.model = CameraModel::kSplined;
  o.splined = SplinedModel{3, 30, 20, 80};
  o.board_warp = true;
  o.outlier_sigma = 0;
  return o;
}

double PeakRssMb() {
  rusage usage{};
  getrusage(RUSAGE_SELF, &usage);
  return usage.ru_maxrss / 1024.0;
}

void BM_Splined(benchmark::State& state) {
  const Scene& s = GetScene();
  {
    const auto first = std::chrono::steady_clock::now();
    const StatusOr<Calibration> c = Calibrate(s.board, kWidth, kHeight, s.views, SplinedOptions());
    state.counters["first_call_ms"] = 1e3 * std::chrono::duration<double>(std::chrono::steady_clock::now() - first).count();
    if (!c.ok()) {
      state.SkipWithError(c.status().message().c_str());
      return;
    }
    // The noise's RMS per point, |r| of two axes, less the parameters the fit absorbs (P counts
    // the knots as the data determine them); 5 %: the sampling spread of an RMS of 37 200
    // residuals is 0.4 %, so a fit short of its minimum, not chance, fails this.
    const double n = 2.0 * kViews * s.board.size();
    const double expected = kNoisePx * std::sqrt(2.0 * (1.0 - c->n_parameters / n));
    if (std::abs(c->rms_px - expected) > 0.05 * expected) {
      std::fprintf(stderr, "splined_bench: RMS %.4f px, expected %.4f px from the noise\n", c->rms_px, expected);
      std::abort();
    }
    state.counters["rms_px"] = c->rms_px;
    state.counters["iterations"] = c->iterations;
  }
  double solve = 0, uncertainty = 0;
  for (auto _ : state) {
    const StatusOr<Calibration> c = Calibrate(s.board, kWidth, kHeight, s.views, SplinedOptions());
    benchmark::DoNotOptimize(c.ok());
    solve += c->solve_seconds;
    uncertainty += c->uncertainty_seconds;
  }
  state.counters["solve_share"] = solve / (solve + uncertainty);
  state.counters["peak_rss_mb"] = PeakRssMb();
}

BENCHMARK(BM_Splined)->Name("Calibrate/p4pcal/splined")->Unit(benchmark::kMillisecond)->UseRealTime()->Iterations(1);

// The scene as mrcal's corners cache (corners_file.h), for bench/mrcal_splined.py.
int WriteCorners(const std::string& path) {
  std::vector<CornersFileImage> images;
  for (const CalibrationView& v : GetScene().views) images.push_back({v.name, true, v});
  std::ofstream out(path);
  out << CornersFileText(images);
  out.close();
  if (!out) {
    std::fprintf(stderr, "splined_bench: cannot write %s\n", path.c_str());
    return 1;
  }
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  const char* flag = "--write_corners=";
  for (int i = 1; i < argc; ++i) {
    if (std::strncmp(argv[i], flag, std::strlen(flag)) == 0) return WriteCorners(argv[i] + std::strlen(flag));
  }
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
