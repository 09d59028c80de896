// SPDX-License-Identifier: Apache-2.0
// Per-call cost of p4pcal's estimators against OpenCV's solvePnP on the same points, and
// Monte Carlo throughput. Names: Pose/<method>/<target>, target in {square4, grid9x6};
// Simulate/<estimator>/threads:<T>; Design/seed_square: `p4pcal design`'s search on the seed's case
// (91 squares, Monte Carlo confirmation included); Lens/<model>/<p4pcal|opencv>: projection of 1000 points off
// the axis up to 89 deg (cv::fisheye's field) per call. Run with --benchmark_format=json for
// machine output.
#include <benchmark/benchmark.h>

#include <random>
#include <vector>

#include <opencv2/calib3d.hpp>

#include "p4pcal/analysis/budget.h"
#include "p4pcal/analysis/design.h"
#include "p4pcal/analysis/design_search.h"
#include "p4pcal/analysis/simulate.h"
#include "p4pcal/base/camera.h"
#include "p4pcal/base/lens_models.h"
#include "p4pcal/base/pose.h"
#include "p4pcal/base/target.h"
#include "p4pcal/estimators/closed_form.h"
#include "p4pcal/estimators/covariance.h"
#include "p4pcal/estimators/estimator.h"
#include "p4pcal/estimators/refine.h"
#include "p4pcal/formats/design_file.h"

namespace {

using namespace p4pcal;

struct Scene {
  Intrinsics camera;
  PlanarTarget target;
  std::vector<std::vector<Eigen::Vector2d>> observations;  // noisy, 0.3 px
  std::vector<cv::Point3d> object_cv;
  std::vector<std::vector<cv::Point2d>> image_cv;
  cv::Matx33d k_cv;
};

// The seed camera at (30, 5, 5) deg, T = (100, 100, 2000) mm; 64 noise draws to cycle through.
Scene MakeScene(bool grid, bool ippe_square_order = false) {
  const SystemDesign seed = SeedDesign();
  Scene s;
  s.camera = seed.camera;
  s.target = grid ? MakeCheckerboardTarget(9, 6, 50).value() : seed.target;
  if (ippe_square_order) {
    // OpenCV's IPPE_SQUARE order: (-a, a), (a, a), (a, -a), (-a, -a) = seed points 4, 3, 2, 1.
    std::swap(s.target.points_mm[0], s.target.points_mm[3]);
    std::swap(s.target.points_mm[1], s.target.points_mm[2]);
  }
  const Pose truth = Pose::FromAttitude(Attitude::FromDegrees(30, 5, 5), seed.translation_mm);
  const std::vector<Eigen::Vector2d> pixels = ProjectTarget(s.camera, truth, s.target).value();
  std::mt19937_64 rng(42);
  std::normal_distribution<double> noise(0, 0.3);
  for (int i = 0; i < 64; ++i) {
    auto noisy = pixels;
    for (auto& p : noisy) p += Eigen::Vector2d(noise(rng), noise(rng));
    s.observations.push_back(noisy);
    std::vector<cv::Point2d> cv_points;
    for (const auto& p : noisy) cv_points.emplace_back(p(0), p(1));
    s.image_cv.push_back(cv_points);
  }
  for (const auto& p : s.target.points_mm) s.object_cv.emplace_back(p(0), p(1), 0.0);
  s.k_cv = cv::Matx33d(s.camera.fx_px, 0, s.camera.cx_px, 0, s.camera.fy_px, s.camera.cy_px, 0, 0, 1);
  return s;
}

const Scene& GetScene(int target, bool ippe_square_order = false) {
  static const Scene scenes[3] = {MakeScene(false), MakeScene(true), MakeScene(false, true)};
  return scenes[ippe_square_order ? 2 : target];
}

// The benchmarked call's result against the reference path, outside the timed loop: the same
// pose (1e-9) and, with the covariance, ceres::Covariance's (1e-9 relative), so that speed never
// silently changes an answer.
bool MatchesReference(const Scene& s, const EstimatorOptions& options, const std::vector<Eigen::Vector2d>& obs) {
  const StatusOr<PoseEstimate> fast = EstimatePose(s.camera, s.target, obs, options);
  const ClosedFormSolution closed =
      SolveClosedForm(ClosedFormVariantOf(options.estimator), s.target, NormalizedFromPixels(s.camera, obs).value()).value();
  Pose reference = closed.camera_from_target;
  if (options.estimator == Estimator::kRefined) {
    reference = RefinePose(s.camera, s.target, obs, {NearestRotation(closed.camera_from_target.rotation), closed.camera_from_target.translation_mm})
                    .value().camera_from_target;
  }
  if (!fast.ok() || (fast->camera_from_target.rotation - reference.rotation).norm() > 1e-9 ||
      (fast->camera_from_target.translation_mm - reference.translation_mm).norm() > 1e-9 * reference.translation_mm.norm()) {
    return false;
  }
  if (!options.covariance) return true;
  const PoseCovariance ceres_cov =
      ComputePoseCovariance(s.camera, s.target, obs, reference, 0.3, CovarianceMethod::kCeres).value();
  return fast->covariance && (fast->covariance->quantities - ceres_cov.quantities).norm() < 1e-9 * ceres_cov.quantities.norm();
}

void BM_P4pcal(benchmark::State& state, Estimator estimator, bool covariance, int target) {
  const Scene& s = GetScene(target);
  EstimatorOptions options = EstimatorOptionsFor(estimator);
  options.covariance = covariance;
  options.refine.pixel_sigma_px = 0.3;
  if (!MatchesReference(s, options, s.observations[0])) {
    state.SkipWithError("the result differs from the reference path");
    return;
  }
  size_t i = 0;
  for (auto _ : state) {
    StatusOr<PoseEstimate> e = EstimatePose(s.camera, s.target, s.observations[i++ % s.observations.size()], options);
    benchmark::DoNotOptimize(e);
  }
}

void BM_OpenCv(benchmark::State& state, int flags, int target) {
  const Scene& s = GetScene(target, flags == cv::SOLVEPNP_IPPE_SQUARE);
  size_t i = 0;
  cv::Mat rvec, tvec;
  for (auto _ : state) {
    cv::solvePnP(s.object_cv, s.image_cv[i++ % s.image_cv.size()], s.k_cv, cv::noArray(), rvec,
                 tvec, false, flags);
    benchmark::DoNotOptimize(rvec.data);
  }
}

void BM_OpenCvRefineLm(benchmark::State& state, int target) {
  const Scene& s = GetScene(target);
  size_t i = 0;
  for (auto _ : state) {
    const auto& image = s.image_cv[i++ % s.image_cv.size()];
    cv::Mat rvec, tvec;
    cv::solvePnP(s.object_cv, image, s.k_cv, cv::noArray(), rvec, tvec, false, cv::SOLVEPNP_IPPE);
    cv::solvePnPRefineLM(s.object_cv, image, s.k_cv, cv::noArray(), rvec, tvec);
    benchmark::DoNotOptimize(rvec.data);
  }
}

void BM_Simulate(benchmark::State& state, Estimator estimator) {
  SystemDesign design = SeedDesign();
  design.attitudes = {design.attitudes[5]};
  design.estimators = {estimator};
  design.errors = {};
  design.errors.image_noise_px = 0.3;
  SimulateOptions options;
  options.trials = 2000;
  options.run.threads = static_cast<int>(state.range(0));
  for (auto _ : state) benchmark::DoNotOptimize(Simulate(design, options));
  // Trials per row: image_noise, target_points and total run `trials`, the three systematic 1.
  state.SetItemsProcessed(state.iterations() * (3 * options.trials + 3));
}

// The budget of a target of `side` x `side` points over the seed square's 450 mm extent (n = 4:
// the seed square itself), one attitude: linear in n (sensitivity.h); Google Benchmark fits the
// O(n) coefficient (Budget/<estimator>_BigO) and its RMS.
void BM_Budget(benchmark::State& state, Estimator estimator) {
  const SystemDesign seed = SeedDesign();
  const int side = static_cast<int>(state.range(0));
  const PlanarTarget target = side == 2 ? seed.target : MakeCheckerboardTarget(side, side, 450.0 / (side - 1)).value();
  const Pose pose = Pose::FromAttitude(seed.attitudes[5], seed.translation_mm);
  if (!ComputeBudget(estimator, seed.camera, target, pose, seed.errors).ok()) {
    state.SkipWithError("budget failed");
    return;
  }
  for (auto _ : state) benchmark::DoNotOptimize(ComputeBudget(estimator, seed.camera, target, pose, seed.errors));
  state.SetComplexityN(target.size());
}

// The seed's case of docs/design.md: the square's side over 200-800 mm in 10 mm steps against
// 0.022, 0.165, 0.165 deg (the seed's worst, rounded up), with its Monte Carlo of 10 000 trials per attitude and estimator, one thread.
void BM_DesignSeed(benchmark::State& state) {
  DesignSearchOptions options;
  options.vary = {DesignVariable::Parse("target.side_mm=200:800:10").value()};
  options.requirement = PoseRequirement::Parse("0.022,0.165,0.165").value();
  const DesignBuilder build = DesignTextBuilder(SeedDesignYaml(), "seed", {"target.side_mm"});
  for (auto _ : state) {
    StatusOr<DesignSearchResult> r = SearchDesigns(build, options);
    if (!r.ok() || !r->met) {
      state.SkipWithError("the seed's case was not met");
      return;
    }
  }
}

void Register() {
  benchmark::RegisterBenchmark("Design/seed_square", BM_DesignSeed)->Unit(benchmark::kMillisecond)->UseRealTime();
  for (Estimator e : {Estimator::kClosedForm, Estimator::kRefined}) {
    benchmark::RegisterBenchmark((std::string("Budget/") + EstimatorName(e)).c_str(), BM_Budget, e)
        ->ArgName("side")->Arg(2)->Arg(4)->Arg(10)->Arg(30)->Arg(100)->Complexity(benchmark::oN)
        ->Unit(benchmark::kMillisecond);
  }
  const char* targets[2] = {"square4", "grid9x6"};
  for (int t = 0; t < 2; ++t) {
    const std::string suffix = std::string("/") + targets[t];
    benchmark::RegisterBenchmark(("Pose/paper" + suffix).c_str(), BM_P4pcal, Estimator::kPaper, false, t);
    benchmark::RegisterBenchmark(("Pose/closed_form" + suffix).c_str(), BM_P4pcal, Estimator::kClosedForm, false, t);
    benchmark::RegisterBenchmark(("Pose/refined" + suffix).c_str(), BM_P4pcal, Estimator::kRefined, false, t);
    benchmark::RegisterBenchmark(("Pose/refined_cov" + suffix).c_str(), BM_P4pcal, Estimator::kRefined, true, t);
    if (t == 0) {
      benchmark::RegisterBenchmark(("Pose/opencv_ippe_square" + suffix).c_str(), BM_OpenCv,
                                   static_cast<int>(cv::SOLVEPNP_IPPE_SQUARE), t);
    }
    benchmark::RegisterBenchmark(("Pose/opencv_ippe" + suffix).c_str(), BM_OpenCv, static_cast<int>(cv::SOLVEPNP_IPPE), t);
    benchmark::RegisterBenchmark(("Pose/opencv_sqpnp" + suffix).c_str(), BM_OpenCv, static_cast<int>(cv::SOLVEPNP_SQPNP), t);
    benchmark::RegisterBenchmark(("Pose/opencv_iterative" + suffix).c_str(), BM_OpenCv, static_cast<int>(cv::SOLVEPNP_ITERATIVE), t);
    benchmark::RegisterBenchmark(("Pose/opencv_refine_lm" + suffix).c_str(), BM_OpenCvRefineLm, t);
  }
  for (Estimator e : {Estimator::kPaper, Estimator::kRefined}) {
    benchmark::RegisterBenchmark((std::string("Simulate/") + EstimatorName(e)).c_str(), BM_Simulate, e)
        ->ArgName("threads")->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond)->UseRealTime();
  }
}

// 1000 points 0.2-5 m away, up to 89 deg off the axis, and the real fisheye set's kb4 intrinsics
// (data/fisheye-chessboard-9x6-left/README.md) and a double-sphere lens.
const std::vector<Eigen::Vector3d>& LensPoints() {
  static const std::vector<Eigen::Vector3d> points = [] {
    std::mt19937_64 rng(20);
    std::uniform_real_distribution<double> theta(0, 89 * kPi / 180), phi(-kPi, kPi), depth(0.2, 5);
    std::vector<Eigen::Vector3d> p;
    for (int i = 0; i < 1000; ++i) {
      const double t = theta(rng), f = phi(rng);
      p.push_back(depth(rng) * Eigen::Vector3d(std::sin(t) * std::cos(f), std::sin(t) * std::sin(f), std::cos(t)));
    }
    return p;
  }();
  return points;
}
const double kKb4[kKb4Parameters] = {227.438, 226.608, 471.412, 305.757, 0.02538, -0.02553, 0.02230, -0.00797};
const double kDs[kDsParameters] = {313.2, 313.0, 480.1, 301.7, -0.18, 0.59};

void BM_LensP4pcal(benchmark::State& state, int model) {
  const std::vector<Eigen::Vector3d>& points = LensPoints();
  std::vector<Eigen::Vector2d> pixels(points.size());
  const double max_theta = Kb4MaxTheta(kKb4);
  for (auto _ : state) {
    for (size_t i = 0; i < points.size(); ++i) {
      if (model == 0) ProjectKb4(kKb4, points[i], max_theta, &pixels[i]);
      else ProjectDs(kDs, points[i], &pixels[i]);
    }
    benchmark::DoNotOptimize(pixels.data());
  }
  state.SetItemsProcessed(state.iterations() * points.size());
}

void BM_LensOpenCvFisheye(benchmark::State& state) {
  std::vector<cv::Point3d> points;
  for (const Eigen::Vector3d& p : LensPoints()) points.emplace_back(p(0), p(1), p(2));
  const cv::Matx33d k(kKb4[0], 0, kKb4[2], 0, kKb4[1], kKb4[3], 0, 0, 1);
  const cv::Vec4d d(kKb4[4], kKb4[5], kKb4[6], kKb4[7]);
  std::vector<cv::Point2d> pixels;
  for (auto _ : state) {
    cv::fisheye::projectPoints(points, pixels, cv::Vec3d::all(0), cv::Vec3d::all(0), k, d);
    benchmark::DoNotOptimize(pixels.data());
  }
  state.SetItemsProcessed(state.iterations() * points.size());
}

void RegisterLens() {
  benchmark::RegisterBenchmark("Lens/kb4/p4pcal", BM_LensP4pcal, 0)->Unit(benchmark::kMicrosecond);
  benchmark::RegisterBenchmark("Lens/kb4/opencv_fisheye_projectPoints", BM_LensOpenCvFisheye)->Unit(benchmark::kMicrosecond);
  benchmark::RegisterBenchmark("Lens/ds/p4pcal", BM_LensP4pcal, 1)->Unit(benchmark::kMicrosecond);
}

}  // namespace

int main(int argc, char** argv) {
  RegisterLens();
  Register();
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
