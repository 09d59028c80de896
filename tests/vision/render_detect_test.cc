// SPDX-License-Identifier: Apache-2.0
// Rendered images with known truth: the renderer itself, detection accuracy against truth, and
// the honesty of the reported covariance.
#include <gtest/gtest.h>

#include <algorithm>

#include "p4pcal/analysis/design.h"
#include "p4pcal/base/camera.h"
#include "p4pcal/base/pose.h"
#include "p4pcal/base/target.h"
#include "p4pcal/estimators/estimator.h"
#include "p4pcal/vision/detect.h"
#include "p4pcal/vision/image_pose.h"
#include "p4pcal/vision/render.h"

#include <opencv2/imgproc.hpp>
#include "test_cli.h"
#include "test_scenes.h"

namespace p4pcal {
namespace {

// A 1280 x 960 camera with moderate distortion.
Intrinsics TestCamera() {
  Intrinsics c;
  c.fx_px = 1400;
  c.fy_px = 1400;
  c.cx_px = 639.5;
  c.cy_px = 479.5;
  c.width_px = 1280;
  c.height_px = 960;
  c.distortion = {-0.12, 0.05, 0.0005, -0.0003, 0};
  return c;
}

// The imaging conditions: blur 0.7 px, sensor noise 2 DN.
RenderOptions Realistic(uint64_t seed) {
  RenderOptions options;
  options.blur_sigma_px = 0.7;
  options.noise_dn = 2;
  options.seed = seed;
  return options;
}

TEST(Render, AreaCoverageOfAnEdge) {
  // Face-on, no distortion: a checkerboard corner at a known pixel; the pixel straddling a
  // vertical edge by half is the mean of dark and light (area average in DN).
  Intrinsics c = TestCamera();
  c.distortion = {};
  const PlanarTarget board = MakeCheckerboardTarget(3, 3, 10, false).value();
  // Corner 1 at pixel (600, 400) exactly on the pixel's left edge: x = 599.5 + ...
  const double depth = 1400;  // 1 mm = 1 px
  const Pose pose{Eigen::Matrix3d::Identity(), {(599.5 - c.cx_px), (400 - c.cy_px), depth}};
  RenderOptions options;
  const RenderedImage r = RenderTarget(c, board, pose, options).value();
  EXPECT_NEAR(r.truth_px[0](0), 599.5, 1e-9);
  // Pixels left and right of the edge x = 599.5, inside square rows: one dark, one light.
  const int v = 405;
  const int left = r.image.at<unsigned char>(v, 599), right = r.image.at<unsigned char>(v, 600);
  EXPECT_TRUE((left == 30 && right == 220) || (left == 220 && right == 30)) << left << " " << right;
  // Shift by half a pixel: the straddling pixel is the mean, (30 + 220) / 2 = 125.
  const Pose half{Eigen::Matrix3d::Identity(), {(600 - c.cx_px), (400 - c.cy_px), depth}};
  const RenderedImage h = RenderTarget(c, board, half, options).value();
  EXPECT_NEAR(h.image.at<unsigned char>(v, 600), 125, 1);
  EXPECT_FALSE(RenderTarget(c, board, pose, RenderOptions{0}).ok());
}

// Issue acceptance: rendered checkerboards, blur 0.7 px, noise 2 DN, 25 poses: corner RMS error
// against truth <= 0.05 px.
TEST(RenderDetect, CheckerboardCornersWithin005Px) {
  const Intrinsics camera = TestCamera();
  const PlanarTarget board = MakeCheckerboardTarget(9, 6, 25).value();
  auto rng = testing::MakeRng("CheckerboardCornersWithin005Px");
  std::uniform_real_distribution<double> u(-1, 1);
  double sum_sq = 0;
  int n = 0;
  // 5 views under the sanitizers (test_scenes.h), whose threshold is the Release suite's.
  for (int i = 0; i < (testing::kSanitized ? 5 : 25); ++i) {
    const Pose pose = Pose::FromAttitude(Attitude::FromDegrees(20 * u(rng), 30 * u(rng), 30 * u(rng)),
                                         {30 * u(rng), 20 * u(rng), 550 + 100 * u(rng)});
    const RenderedImage r = RenderTarget(camera, board, pose, Realistic(i)).value();
    const Detection d = DetectTarget(r.image, board);
    ASSERT_EQ(d.status, DetectionStatus::kOk) << "view " << i << ": " << d.message;
    for (int k = 0; k < board.size(); ++k) {
      sum_sq += (d.pixels[k] - r.truth_px[k]).squaredNorm();
      ++n;
    }
  }
  const double rms = std::sqrt(sum_sq / n);
  std::printf("checkerboard corner RMS error %.4f px over %d corners\n", rms, n);
  if (!testing::kSanitized) EXPECT_LE(rms, 0.05);
}

struct CircleResult {
  double raw_rms, corrected_rms;
  int found;
};

// Ten views each; three under the sanitizers (test_scenes.h: the same paths, the bias model's
// integration 20 times slower there), whose accuracy thresholds are the Release suite's.
constexpr int kCircleViews = testing::kSanitized ? 3 : 10;

CircleResult CircleGridError(const PlanarTarget& target, CircleCentre method, const std::string& name) {
  const Intrinsics camera = TestCamera();
  auto rng = testing::MakeRng(name);
  std::uniform_real_distribution<double> u(-1, 1);
  double raw = 0, corrected = 0;
  int n = 0, found = 0;
  for (int i = 0; i < kCircleViews; ++i) {
    const double tilt = 30 + 20.0 * i / (kCircleViews - 1);  // 30 to 50 deg
    const Pose pose = Pose::FromAttitude(Attitude::FromDegrees(10 * u(rng), (i % 2 ? 1 : -1) * tilt, 10 * u(rng)),
                                         {20 * u(rng), 20 * u(rng), 600});
    const RenderedImage r = RenderTarget(camera, target, pose, Realistic(i)).value();
    DetectOptions detect;
    detect.circle_centre = method;
    const Detection d = DetectTarget(r.image, target, detect);
    if (d.status != DetectionStatus::kOk) continue;
    ++found;
    const PoseEstimate e = EstimatePose(camera, target, d.pixels, EstimatorOptionsFor(Estimator::kRefined)).value();
    const auto bias = CircleCentreBias(camera, target, e.camera_from_target, method).value();
    for (int k = 0; k < target.size(); ++k) {
      raw += (d.pixels[k] - r.truth_px[k]).squaredNorm();
      corrected += (d.pixels[k] + bias[k] - r.truth_px[k]).squaredNorm();
      ++n;
    }
  }
  return {std::sqrt(raw / n), std::sqrt(corrected / n), found};
}

// Issue acceptance: circle grids at 30-50 deg tilt, centre error <= 0.03 px with the bias
// correction; the uncorrected error is printed. One bias-correction pass from the estimated
// pose (EstimateImagePose iterates to convergence).
TEST(RenderDetect, CircleGridCentresWithBiasCorrection) {
  const PlanarTarget grids[] = {MakeCirclesTarget(7, 5, 30).value(), MakeAsymmetricCirclesTarget(4, 11, 20).value()};
  for (const PlanarTarget& grid : grids) {
    for (CircleCentre method : {CircleCentre::kEllipseFit, CircleCentre::kCentroid}) {
      const CircleResult r = CircleGridError(grid, method, std::string("circles") + TargetTypeName(grid.type));
      std::printf("%s, %s: %d of %d views found; centre RMS %.4f px uncorrected, %.4f px corrected\n",
                  TargetTypeName(grid.type), method == CircleCentre::kCentroid ? "centroid" : "ellipse fit",
                  r.found, kCircleViews, r.raw_rms, r.corrected_rms);
      EXPECT_GE(r.found, kCircleViews - 1);
      if (testing::kSanitized) continue;
      EXPECT_LE(r.corrected_rms, 0.03);
      EXPECT_GT(r.raw_rms, r.corrected_rms);
    }
  }
}

// Issue acceptance: the seed's 4-marker square at the Table 4 attitudes with the Table 1
// camera (4096 x 4096), markers 40 mm, among clutter (extra bright blobs beside the plate):
// marker centre error <= 0.05 px after the bias correction.
TEST(RenderDetect, SeedSquareMarkersAtTable4Attitudes) {
  const SystemDesign seed = testing::Seed();
  const PlanarTarget square = MakeSquareTarget(450, 40).value();
  double sum_sq = 0;
  int n = 0;
  for (size_t i = 0; i < seed.attitudes.size(); ++i) {
    const Pose pose = Pose::FromAttitude(seed.attitudes[i], seed.translation_mm);
    RenderedImage r = RenderTarget(seed.camera, square, pose, Realistic(i)).value();
    // Clutter: bright disks of other sizes, and one of the markers' size far from the plate.
    cv::circle(r.image, cv::Point(300, 300), 30, cv::Scalar(230), -1, cv::LINE_AA);
    cv::circle(r.image, cv::Point(3800, 500), 12, cv::Scalar(230), -1, cv::LINE_AA);
    cv::circle(r.image, cv::Point(600, 3700), 90, cv::Scalar(230), -1, cv::LINE_AA);
    cv::rectangle(r.image, cv::Rect(3500, 3500, 120, 60), cv::Scalar(240), -1);
    const Detection d = DetectTarget(r.image, square);
    ASSERT_EQ(d.status, DetectionStatus::kOk) << "attitude " << i << ": " << d.message;
    const PoseEstimate e = EstimatePose(seed.camera, square, d.pixels, EstimatorOptionsFor(Estimator::kRefined)).value();
    const auto bias = CircleCentreBias(seed.camera, square, e.camera_from_target, DetectOptions{}.circle_centre).value();
    for (int k = 0; k < 4; ++k) {
      sum_sq += (d.pixels[k] + bias[k] - r.truth_px[k]).squaredNorm();
      ++n;
    }
  }
  const double rms = std::sqrt(sum_sq / n);
  std::printf("seed square marker centre RMS error %.4f px over %d markers\n", rms, n);
  EXPECT_LE(rms, 0.05);
}

}  // namespace
}  // namespace p4pcal

#include <opencv2/imgcodecs.hpp>

namespace p4pcal {
namespace {

// Issue acceptance, honest uncertainty: over 120 rendered views with known pose, the 6-DOF
// normalised squared error e^T C^-1 e of `p4pcal pose`'s pipeline (file in, detection, refined
// pose, covariance with the pixel sigma estimated per view) has a mean within 15 % of 6. For a
// correct covariance it is chi-square with 6 degrees of freedom: mean 6, standard error of the
// mean sqrt(12 / 120) = 0.32 (5 %).
TEST(RenderDetect, ReportedCovarianceIsHonest) {
  Intrinsics camera;
  camera.fx_px = camera.fy_px = 800;
  camera.cx_px = 319.5;
  camera.cy_px = 239.5;
  camera.width_px = 640;
  camera.height_px = 480;
  camera.distortion = {-0.1, 0.02, 0, 0, 0};
  const PlanarTarget board = MakeCheckerboardTarget(9, 6, 20).value();
  const auto dir = testing::TempDir("nees");
  auto rng = testing::MakeRng("ReportedCovarianceIsHonest");
  std::uniform_real_distribution<double> u(-1, 1);
  double sum = 0;
  int n = 0;
  std::vector<double> nees;
  // 12 views under the sanitizers (test_scenes.h): the statistics are the Release suite's.
  for (int i = 0; i < (testing::kSanitized ? 12 : 120); ++i) {
    const Pose truth = Pose::FromAttitude(Attitude::FromDegrees(25 * u(rng), 25 * u(rng), 25 * u(rng)),
                                          {15 * u(rng), 10 * u(rng), 450 + 60 * u(rng)});
    const RenderedImage r = RenderTarget(camera, board, truth, Realistic(1000 + i)).value();
    const std::string path = (dir / ("view" + std::to_string(i) + ".png")).string();
    ASSERT_TRUE(cv::imwrite(path, r.image));
    const ImagePose p = EstimateImagePose(path, camera, board, {});
    ASSERT_TRUE(p.ok()) << "view " << i << ": " << p.message;
    ASSERT_TRUE(p.covariance);
    Vector6d truth_q;
    truth_q << truth.attitude().Vector(), truth.translation_mm;
    const Vector6d e = p.estimate.Quantities() - truth_q;
    nees.push_back(e.dot(p.covariance->quantities.ldlt().solve(e)));
    sum += nees.back();
    ++n;
  }
  const double mean = sum / n;
  std::printf("mean 6-DOF normalised squared error %.3f over %d views (6 expected)\n", mean, n);
  if (testing::kSanitized) return;
  EXPECT_NEAR(mean, 6.0, 0.15 * 6.0);
  // The whole distribution, not only its mean: Kolmogorov-Smirnov against chi-square with 6
  // degrees of freedom, CDF 1 - exp(-x/2) (1 + x/2 + x^2/8). At the 1 % level the critical
  // distance for n = 120 is 1.628 / sqrt(120) = 0.149.
  std::sort(nees.begin(), nees.end());
  double ks = 0;
  for (int i = 0; i < n; ++i) {
    const double x = nees[i];
    const double cdf = 1 - std::exp(-x / 2) * (1 + x / 2 + x * x / 8);
    ks = std::max({ks, std::abs(cdf - static_cast<double>(i) / n), std::abs(cdf - static_cast<double>(i + 1) / n)});
  }
  std::printf("Kolmogorov-Smirnov distance to chi-square(6): %.3f (1 %% critical 0.149)\n", ks);
  EXPECT_LT(ks, 1.628 / std::sqrt(n));
}

}  // namespace
}  // namespace p4pcal
