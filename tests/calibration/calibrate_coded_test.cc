// SPDX-License-Identifier: Apache-2.0
// Calibration from ChArUco views (issue 19, section 4): renders with known intrinsics, views
// that each show part of the board, and the tutorial's real views against OpenCV's
// calibrateCameraCharuco on the same corners.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>
#include <set>
#include <string>
#include <vector>

#include <opencv2/aruco/charuco.hpp>
#include <opencv2/calib3d.hpp>

#include "sanitized.h"
#include "p4pcal/analysis/verdict.h"
#include "p4pcal/base/attitude.h"
#include "p4pcal/base/camera.h"
#include "p4pcal/base/pose.h"
#include "p4pcal/base/target.h"
#include "p4pcal/calibration/calibrate.h"
#include "p4pcal/formats/calibration_views.h"
#include "p4pcal/formats/target_spec.h"
#include "p4pcal/vision/detect.h"
#include "p4pcal/vision/render.h"
#include "test_scenes.h"

namespace p4pcal {
namespace {

#ifdef P4PCAL_SANITIZED
constexpr int kViews = 10;  // the same paths; the sanitizers are 10-20 times slower
#else
constexpr int kViews = 16;
#endif

Intrinsics Camera() {
  Intrinsics c;
  c.fx_px = 1100;
  c.fy_px = 1102;
  c.cx_px = 645.3;
  c.cy_px = 478.1;
  c.width_px = 1280;
  c.height_px = 960;
  c.distortion = {-0.2, 0.07, 0.0008, -0.0005, 0};
  return c;
}

// The fraction of the board's points that image inside the camera (20 px margin).
double InsideFraction(const Intrinsics& camera, const Pose& pose, const PlanarTarget& t) {
  StatusOr<std::vector<Eigen::Vector2d>> px = ProjectTarget(camera, pose, t);
  if (!px.ok()) return 0;
  int inside = 0;
  for (const Eigen::Vector2d& p : *px) {
    inside += p(0) > 20 && p(1) > 20 && p(0) < camera.width_px - 21 && p(1) < camera.height_px - 21;
  }
  return static_cast<double>(inside) / t.size();
}

// kViews renders of `t` tilted 10-35 deg about each in-plane axis, each showing a fraction of the board's points in
// [lo, hi], detected by p4pcal; the views as calibrate takes them.
std::vector<CalibrationView> RenderedViews(const Intrinsics& camera, const PlanarTarget& t, double lo, double hi,
                                           const std::string& name) {
  auto rng = testing::MakeRng(name);
  std::uniform_real_distribution<double> u(-1, 1), depth(450, 800);
  Eigen::Vector2d centre = Eigen::Vector2d::Zero();
  for (const Eigen::Vector2d& p : t.points_mm) centre += p / t.size();
  std::vector<CalibrationView> views;
  while (static_cast<int>(views.size()) < kViews) {
    const double tilt_x = 10 + 25 * std::abs(u(rng)), tilt_y = 10 + 25 * std::abs(u(rng));
    const Eigen::Matrix3d r = (Eigen::AngleAxisd((u(rng) > 0 ? 1 : -1) * tilt_x * M_PI / 180, Eigen::Vector3d::UnitX()) *
                               Eigen::AngleAxisd((u(rng) > 0 ? 1 : -1) * tilt_y * M_PI / 180, Eigen::Vector3d::UnitY()) *
                               Eigen::AngleAxisd(20 * u(rng) * M_PI / 180, Eigen::Vector3d::UnitZ())).toRotationMatrix();
    const double z = depth(rng);
    const Eigen::Vector3d aim(0.55 * u(rng) * z * camera.width_px / camera.fx_px, 0.55 * u(rng) * z * camera.height_px / camera.fy_px, z);
    const Pose pose{r, aim - r * Eigen::Vector3d(centre(0), centre(1), 0)};
    const double inside = InsideFraction(camera, pose, t);
    if (inside < lo || inside > hi) continue;
    RenderOptions options;
    options.blur_sigma_px = 0.7;
    options.noise_dn = 2;
    options.seed = views.size() + 1;
    StatusOr<RenderedImage> image = RenderTarget(camera, t, pose, options);
    if (!image.ok()) continue;
    const Detection d = DetectTarget(image->image, t);
    if (d.status != DetectionStatus::kOk) continue;
    CalibrationView view;
    view.name = name + std::to_string(views.size());
    view.pixels_px = PixelsByTargetPoint(d, t.size());
    views.push_back(view);
  }
  return views;
}

// Each free parameter within 3 of its standard deviations of the truth (the 9 parameters of
// opencv5 all inside by chance with probability 0.976; the detector's bias, 0.025 px RMS on
// these renders, is far below the 0.1-0.3 px that the standard deviations correspond to).
void ExpectTruthWithin3Sigma(const Calibration& c, const Intrinsics& truth) {
  const IntrinsicParameters got = c.camera.Parameters(), want = truth.Parameters();
  const Eigen::VectorXd sd = c.StdDev();
  for (size_t i = 0; i < c.parameters.size(); ++i) {
    if (!c.free[i]) continue;
    const int k = c.parameters[i];
    EXPECT_LT(std::abs(got[k] - want[k]), 3 * sd(i)) << IntrinsicParameterName(k) << " " << got[k] << " +- " << sd(i)
                                                     << ", truth " << want[k];
  }
}

TEST(CalibrateCoded, RenderedCharucoViewsRecoverTheCamera) {
  const Intrinsics camera = Camera();
  const PlanarTarget t = *ParseTargetSpec("charuco:9x7:30:22:DICT_5X5_100");
  const std::vector<CalibrationView> views = RenderedViews(camera, t, 0.999, 1.0, "whole_charuco");
  int seen = 0;
  for (const CalibrationView& v : views) seen += static_cast<int>(std::count_if(v.pixels_px.begin(), v.pixels_px.end(), [](const Eigen::Vector2d& p) { return p.allFinite(); }));
  EXPECT_GE(seen, 0.95 * kViews * t.size());  // a corner refinement cannot take is dropped (detect.h)
  const StatusOr<Calibration> c = Calibrate(t, camera.width_px, camera.height_px, views, CalibrateOptions{});
  ASSERT_TRUE(c.ok()) << c.status().message();
  EXPECT_EQ(c->n_points, seen);
  ExpectTruthWithin3Sigma(*c, camera);
}

// Views showing 30-70 % of the board: the truth within 3 sigma; the calibration counts only the
// points seen, and so does the verdict's coverage.
TEST(CalibrateCoded, PartialViewsRecoverTheCameraAndCountWhatWasSeen) {
  const Intrinsics camera = Camera();
  const PlanarTarget t = *ParseTargetSpec("charuco:12x9:25:18:DICT_5X5_250");
  const std::vector<CalibrationView> views = RenderedViews(camera, t, 0.3, 0.7, "partial_charuco");
  int seen = 0;
  std::set<int> cells;  // the 8 x 6 image cells the seen points fall in
  for (const CalibrationView& v : views) {
    int in_view = 0;
    for (const Eigen::Vector2d& p : v.pixels_px) {
      if (!p.allFinite()) continue;
      ++in_view;
      cells.insert(std::clamp(static_cast<int>(p(1) / camera.height_px * 6), 0, 5) * 8 +
                   std::clamp(static_cast<int>(p(0) / camera.width_px * 8), 0, 7));
    }
    EXPECT_LE(in_view, 0.75 * t.size()) << v.name;  // partial indeed (0.7 of the points inside, a margin)
    seen += in_view;
  }
  const StatusOr<Calibration> c = Calibrate(t, camera.width_px, camera.height_px, views, CalibrateOptions{});
  ASSERT_TRUE(c.ok()) << c.status().message();
  EXPECT_EQ(c->n_points, seen);
  ExpectTruthWithin3Sigma(*c, camera);
  const StatusOr<Verdict> verdict = JudgeCalibration(*c);
  ASSERT_TRUE(verdict.ok()) << verdict.status().message();
  const Finding* coverage = nullptr;
  for (const Finding& f : verdict->findings) {
    if (f.check == VerdictCheck::kCoverage) coverage = &f;
  }
  ASSERT_NE(coverage, nullptr);
  EXPECT_EQ(coverage->figure, 48.0 - cells.size());
}

// The tutorial's real views (p4pcal's corners) against cv::aruco::calibrateCameraCharuco on the
// same corners and ids, k1 k2 only (CALIB_ZERO_TANGENT_DIST | CALIB_FIX_K3: three views of a
// small board determine no more). OpenCV's standard deviations divide the residual sum by N - P
// instead of 2N - P (calibrate_test): corrected. Both solve the same least squares to
// convergence, so the values agree within 0.1 of a standard deviation and the deviations within 5 %.
TEST(CalibrateCoded, TutorialViewsMatchCalibrateCameraCharuco) {
  const PlanarTarget t = *ParseTargetSpec("charuco:5x7:40:20:DICT_6X6_250");
  const std::string dir = std::string(P4PCAL_SOURCE_DIR) + "/data/charuco-5x7-tutorial/";
  const std::vector<std::string> files = {dir + "chocclusion_original.jpg", dir + "img_00.jpg", dir + "img_01.jpg"};
  StatusOr<CalibrationInput> input = CalibrationViewsFromImages(files, t, DetectOptions{}, 1);
  ASSERT_TRUE(input.ok()) << input.status().message();
  std::vector<std::vector<cv::Point2f>> corners;
  std::vector<std::vector<int>> ids;
  for (const CalibrationView& v : input->views) {
    ASSERT_EQ(v.status, DetectionStatus::kOk) << v.name << ": " << v.message;
    corners.emplace_back();
    ids.emplace_back();
    for (int i = 0; i < t.size(); ++i) {
      if (!v.pixels_px[i].allFinite()) continue;
      corners.back().emplace_back(static_cast<float>(v.pixels_px[i](0)), static_cast<float>(v.pixels_px[i](1)));
      ids.back().push_back(i);
    }
  }
  const cv::Ptr<cv::aruco::CharucoBoard> board =
      cv::aruco::CharucoBoard::create(5, 7, 40.f, 20.f, cv::aruco::getPredefinedDictionary(cv::aruco::DICT_6X6_250));
  cv::Mat k = cv::Mat::eye(3, 3, CV_64F), dist, std_intrinsics, std_extrinsics, per_view;
  std::vector<cv::Mat> rvecs, tvecs;
  const double rms = cv::aruco::calibrateCameraCharuco(
      corners, ids, board, cv::Size(input->width_px, input->height_px), k, dist, rvecs, tvecs, std_intrinsics,
      std_extrinsics, per_view, cv::CALIB_ZERO_TANGENT_DIST | cv::CALIB_FIX_K3,
      cv::TermCriteria(cv::TermCriteria::COUNT + cv::TermCriteria::EPS, 1000, 1e-15));
  CalibrateOptions options;
  options.model = CameraModel::kOpenCv4;
  options.zero_tangent = true;
  const StatusOr<Calibration> c = Calibrate(t, input->width_px, input->height_px, input->views, options);
  ASSERT_TRUE(c.ok()) << c.status().message();
  EXPECT_EQ(c->n_points, 64);  // 16 + 24 + 24
  EXPECT_NEAR(c->rms_px, rms, 1e-6 * rms);
  const int n = c->n_points, p = c->n_parameters;
  const double correction = std::sqrt((2.0 * n - p) / (n - p));
  const IntrinsicParameters ours = c->camera.Parameters();
  const Eigen::VectorXd sd = c->StdDev();
  for (size_t i = 0; i < c->parameters.size(); ++i) {
    if (!c->free[i]) continue;
    const int index = c->parameters[i];
    const double theirs = index < 4 ? k.at<double>(index == 0 || index == 2 ? 0 : 1, index < 2 ? index : 2) : dist.at<double>(index - 4);
    const double cv_sd = std_intrinsics.at<double>(index) / correction;
    SCOPED_TRACE(IntrinsicParameterName(index));
    EXPECT_LT(std::abs(ours[index] - theirs), 0.1 * cv_sd);
    EXPECT_NEAR(sd(i), cv_sd, 0.05 * cv_sd);
  }
}

}  // namespace
}  // namespace p4pcal
