// SPDX-License-Identifier: Apache-2.0
// Intrinsic calibration: against OpenCV on the real chessboard set, honest uncertainty by Monte
// Carlo, rendered images with known intrinsics, a wide-angle rational lens, and bad input.
#include <algorithm>
#include <cmath>
#include <filesystem>
#include <limits>
#include <random>
#include <string>
#include <thread>
#include <vector>

#include <Eigen/Eigenvalues>
#include <ceres/rotation.h>
#include <gtest/gtest.h>
#include <opencv2/calib3d.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "p4pcal/base/camera.h"
#include "p4pcal/base/pose.h"
#include "p4pcal/base/target.h"
#include "p4pcal/calibration/calibrate.h"
#include "p4pcal/estimators/covariance.h"
#include "p4pcal/estimators/estimator.h"
#include "p4pcal/estimators/refine.h"
#include "p4pcal/formats/camera_file.h"
#include "p4pcal/vision/detect.h"
#include "p4pcal/vision/render.h"
#include "calibration_scenes.h"
#include "test_scenes.h"

namespace p4pcal {
namespace {

using testing::MonteCarlo;
using testing::NoisyViews;
using testing::RandomViews;
using testing::RealFiles;
using testing::RealViews;
using testing::Scene;
using testing::SyntheticCamera;
using testing::kRealSet;

struct OpenCvResult {
  cv::Mat k, dist, std_intrinsics;
  double rms = 0;
};

OpenCvResult OpenCvCalibrate(const PlanarTarget& board, const std::vector<std::vector<cv::Point2f>>& image,
                             cv::Size size, int flags) {
  std::vector<std::vector<cv::Point3f>> object(image.size());
  for (auto& o : object) {
    for (const Eigen::Vector2d& p : board.points_mm) o.emplace_back(p(0), p(1), 0.f);
  }
  OpenCvResult r;
  r.k = cv::Mat::eye(3, 3, CV_64F);  // a unit aspect ratio for CALIB_FIX_ASPECT_RATIO
  cv::Mat std_extrinsics, per_view;
  std::vector<cv::Mat> rvecs, tvecs;
  r.rms = cv::calibrateCamera(object, image, size, r.k, r.dist, rvecs, tvecs, r.std_intrinsics, std_extrinsics,
                              per_view, flags, cv::TermCriteria(cv::TermCriteria::COUNT + cv::TermCriteria::EPS, 1000, 1e-15));
  return r;
}

std::vector<std::vector<cv::Point2f>> AsOpenCv(const std::vector<CalibrationView>& views) {
  std::vector<std::vector<cv::Point2f>> image;
  for (const CalibrationView& v : views) {
    image.emplace_back();
    for (const Eigen::Vector2d& p : v.pixels_px) image.back().emplace_back(p(0), p(1));
  }
  return image;
}

struct OpenCvCase {
  const char* name;
  int flags;
  CalibrateOptions options;
};

CalibrateOptions Options(CameraModel model, bool aspect = false, bool pp = false, bool tangent = false) {
  CalibrateOptions o;
  o.model = model;
  o.fix_aspect_ratio = aspect;
  o.fix_principal_point = pp;
  o.zero_tangent = tangent;
  return o;
}

// Same corners, same model and flags as cv::calibrateCamera (Debian's OpenCV 4.6). Its
// standard deviations divide the residual sum by N - P instead of 2N - P (OpenCV issue
// 19803): corrected by sqrt((2N - P) / (N - P)). Tolerances: the two solvers converge to the
// same minimum (both to 1e-15 relative steps), so the values agree far inside 0.1 of a standard
// deviation and the standard deviations to far better than 5 % (the same J^T J at the same point).
TEST(Calibrate, MatchesOpenCvOnTheRealSetForEveryModelAndFlag) {
  const PlanarTarget board = testing::Grid(9, 6, 25);
  const std::vector<CalibrationView> views = RealViews(board);
  ASSERT_EQ(views.size(), 13u);
  const std::vector<OpenCvCase> cases = {
      {"opencv5", 0, Options(CameraModel::kOpenCv5)},
      {"opencv4", cv::CALIB_FIX_K3, Options(CameraModel::kOpenCv4)},
      {"pinhole", cv::CALIB_FIX_K1 | cv::CALIB_FIX_K2 | cv::CALIB_FIX_K3 | cv::CALIB_ZERO_TANGENT_DIST,
       Options(CameraModel::kPinhole)},
      {"opencv8", cv::CALIB_RATIONAL_MODEL, Options(CameraModel::kOpenCv8)},
      {"fix aspect", cv::CALIB_FIX_ASPECT_RATIO, Options(CameraModel::kOpenCv5, true)},
      {"fix principal point", cv::CALIB_FIX_PRINCIPAL_POINT, Options(CameraModel::kOpenCv5, false, true)},
      {"zero tangent", cv::CALIB_ZERO_TANGENT_DIST, Options(CameraModel::kOpenCv5, false, false, true)},
  };
  for (const OpenCvCase& k : cases) {
    SCOPED_TRACE(k.name);
    const StatusOr<Calibration> c = Calibrate(board, 640, 480, views, k.options);
    ASSERT_TRUE(c.ok()) << c.status().message();
    const OpenCvResult cv = OpenCvCalibrate(board, AsOpenCv(views), cv::Size(640, 480), k.flags);
    const int n = c->n_points, p = c->n_parameters;
    const double correction = std::sqrt((2.0 * n - p) / (n - p));
    const IntrinsicParameters ours = c->camera.Parameters();
    const Eigen::VectorXd sd = c->StdDev();
    for (size_t i = 0; i < c->parameters.size(); ++i) {
      const int index = c->parameters[i];
      const double theirs = index < 4 ? cv.k.at<double>(index == 0 || index == 2 ? 0 : 1, index < 2 ? index : 2)
                                      : cv.dist.at<double>(index - 4);
      // With a fixed aspect ratio OpenCV estimates fy (fx follows), p4pcal fx (fy follows).
      const int cv_index = k.options.fix_aspect_ratio && index == 0 ? 1 : index;
      const double cv_sd = cv.std_intrinsics.at<double>(cv_index) / correction;
      SCOPED_TRACE(IntrinsicParameterName(index));
      if (cv_sd == 0) {  // held by both
        EXPECT_FALSE(c->free[i] && !(k.options.fix_aspect_ratio && index == 1));
        EXPECT_NEAR(ours[index], theirs, 1e-9 * (1 + std::abs(theirs)));
        continue;
      }
      EXPECT_LT(std::abs(ours[index] - theirs), 0.1 * cv_sd);
      EXPECT_NEAR(sd(i), cv_sd, 0.05 * cv_sd);
    }
    EXPECT_NEAR(c->rms_px, cv.rms, 1e-6 * cv.rms);
  }
}

// The whole pipeline against OpenCV's: findChessboardCorners + cornerSubPix (OpenCV's sample
// window, 11 x 11) + calibrateCamera. p4pcal's detections must fit no worse.
TEST(Calibrate, OwnDetectionsFitNoWorseThanOpenCvsPipeline) {
  const PlanarTarget board = testing::Grid(9, 6, 25);
  std::vector<std::vector<cv::Point2f>> opencv;
  for (const std::string& f : RealFiles()) {
    const cv::Mat image = cv::imread(f, cv::IMREAD_GRAYSCALE);
    std::vector<cv::Point2f> corners;
    if (!cv::findChessboardCorners(image, cv::Size(9, 6), corners)) continue;
    cv::cornerSubPix(image, corners, cv::Size(11, 11), cv::Size(-1, -1),
                     cv::TermCriteria(cv::TermCriteria::EPS + cv::TermCriteria::COUNT, 30, 0.0001));
    opencv.push_back(corners);
  }
  const OpenCvResult cv = OpenCvCalibrate(board, opencv, cv::Size(640, 480), 0);
  const Calibration ours = Calibrate(board, 640, 480, RealViews(board)).value();
  EXPECT_LE(ours.rms_px, cv.rms);
  EXPECT_GE(ours.views.size(), opencv.size());
}

// Honest uncertainty, by Monte Carlo over 1000 calibrations (12 views, Gaussian 0.3 px). The
// relative standard error of a standard deviation from M samples is 1 / sqrt(2 M) = 2.2 %, so
// 10 % is 4.5 standard errors; the mean NEES of a 9-vector has standard error sqrt(2 * 9 / M) =
// 0.13, 10 % of 9 is 6.7 of them. The first-order covariance's own error at 0.3 px is far below.
TEST(Calibrate, ReportedUncertaintyMatchesMonteCarlo) {
  Scene scene;
  scene.camera = SyntheticCamera();
  scene.board = testing::Grid(9, 6, 30);
  std::mt19937_64 rng = testing::MakeRng("CalibrateMonteCarloViews");
  scene.poses = RandomViews(scene.camera, scene.board, 12, 35, 500, 900, rng);
  const Pose probe = RandomViews(scene.camera, scene.board, 1, 30, 600, 800, rng).front();
  const std::vector<Eigen::Vector2d> probe_px = testing::Pixels(scene.camera, probe, scene.board);
  CalibrateOptions options;
  options.uncertainty_grid_cols = 4;
  options.uncertainty_grid_rows = 3;
  options.working_range_mm = 700;
  // 100 under the sanitizers (test_scenes.h): the same paths; the statistics below are the
  // Release suite's, whose tolerances are derived for 1000.
  const int trials = testing::kSanitized ? 100 : 1000;
  const std::vector<Calibration> runs = MonteCarlo(scene, trials, 0.3, options, "CalibrateMonteCarlo");

  const IntrinsicParameters truth = scene.camera.Parameters();
  const int n = 9;
  Eigen::VectorXd mean = Eigen::VectorXd::Zero(n), square = Eigen::VectorXd::Zero(n), reported = Eigen::VectorXd::Zero(n);
  double nees = 0;
  // The probe view: its attitude estimated with each calibration's camera from the same pixels.
  Eigen::Vector3d probe_mean = Eigen::Vector3d::Zero(), probe_square = Eigen::Vector3d::Zero(),
                  probe_predicted = Eigen::Vector3d::Zero();
  // Projection of the grid's points at 700 mm held in the views' frames (calibrate.h).
  const ProjectionUncertainty& grid0 = runs[0].projection_uncertainty[0];
  const int cells = static_cast<int>(grid0.pixels_px.size());
  std::vector<Eigen::Vector2d> q_mean(cells, Eigen::Vector2d::Zero());
  std::vector<Eigen::Matrix2d> q_square(cells, Eigen::Matrix2d::Zero());
  std::vector<double> q_predicted(cells, 0.0);
  const std::vector<std::vector<Eigen::Vector3d>> in_views = testing::PointsInViews(scene, grid0.pixels_px, 700.0);
  for (const Calibration& c : runs) {
    const IntrinsicParameters estimate = c.camera.Parameters();
    Eigen::VectorXd e(n);
    for (int i = 0; i < n; ++i) e(i) = estimate[i] - truth[i];
    mean += e;
    square += e.cwiseProduct(e);
    reported += c.StdDev();
    nees += e.dot(c.covariance.topLeftCorner(n, n).ldlt().solve(e));
    const PoseEstimate pose = EstimatePose(c.camera, scene.board, probe_px, EstimatorOptionsFor(Estimator::kRefined)).value();
    const Eigen::Vector3d a(pose.attitude.azimuth_rad, pose.attitude.pitch_rad, pose.attitude.roll_rad);
    probe_mean += a;
    probe_square += a.cwiseProduct(a);
    const Pose at = pose.camera_from_target;
    probe_predicted += PropagateIntrinsicsCovariance(c.camera, scene.board, at, c.covariance).value().diagonal().head<3>();
    for (int cell = 0; cell < cells; ++cell) {
      const Eigen::Vector3d p = testing::MeanOverViews(c, in_views[cell]);
      const Eigen::Vector2d q = PixelFromNormalized(c.camera, Eigen::Vector2d(p(0) / p(2), p(1) / p(2)));
      q_mean[cell] += q;
      q_square[cell] += q * q.transpose();
      q_predicted[cell] += c.projection_uncertainty[0].sigma_px[cell];
    }
  }
  if (testing::kSanitized) return;
  double mean_sigma = 0;
  for (const Calibration& c : runs) mean_sigma += c.sigma_px / trials;
  std::printf("mean estimated pixel sigma %.4f px (0.3 simulated)\n", mean_sigma);
  mean /= trials;
  const Eigen::VectorXd spread = (square / trials - mean.cwiseProduct(mean)).cwiseSqrt();
  reported /= trials;
  for (int i = 0; i < n; ++i) {
    std::printf("%s spread / reported %.3f\n", IntrinsicParameterName(i), spread(i) / reported(i));
    EXPECT_NEAR(spread(i), reported(i), 0.10 * reported(i)) << IntrinsicParameterName(i);
    EXPECT_LT(std::abs(mean(i)), 4 * reported(i) / std::sqrt(trials) + 1e-3 * reported(i)) << IntrinsicParameterName(i);
  }
  std::printf("mean NEES %.3f (dimension %d)\n", nees / trials, n);
  EXPECT_NEAR(nees / trials, n, 0.10 * n);
  probe_mean /= trials;
  const Eigen::Vector3d probe_spread = (probe_square / trials - probe_mean.cwiseProduct(probe_mean)).cwiseSqrt();
  const Eigen::Vector3d probe_sigma = (probe_predicted / trials).cwiseSqrt();
  for (int q = 0; q < 3; ++q) {
    std::printf("probe angle %d: spread / propagated %.3f\n", q, probe_spread(q) / probe_sigma(q));
    EXPECT_NEAR(probe_spread(q), probe_sigma(q), 0.10 * probe_sigma(q)) << "angle " << q;
  }
  for (int cell = 0; cell < cells; ++cell) {
    const Eigen::Vector2d m = q_mean[cell] / trials;
    const Eigen::Matrix2d cov = q_square[cell] / trials - m * m.transpose();
    const double worst = std::sqrt(Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d>(cov).eigenvalues()(1));
    std::printf("projection cell %d: spread %.4f px, predicted %.4f px\n", cell, worst, q_predicted[cell] / trials);
    EXPECT_NEAR(worst, q_predicted[cell] / trials, 0.10 * q_predicted[cell] / trials) << "cell " << cell;
  }
}

// Rendered images (blur, sensor noise) of a distorted camera: detection, then calibration; every
// intrinsic within 3 reported sigma of the truth.
TEST(Calibrate, RenderedImagesRecoverTheTruth) {
  Intrinsics camera = SyntheticCamera();
  const PlanarTarget board = testing::Grid(9, 6, 30);
  std::mt19937_64 rng = testing::MakeRng("CalibrateRendered");
  const std::vector<Pose> poses = RandomViews(camera, board, 12, 35, 500, 900, rng);
  std::vector<CalibrationView> views;
  for (size_t i = 0; i < poses.size(); ++i) {
    RenderOptions options;
    options.blur_sigma_px = 0.7;
    options.noise_dn = 2.0;
    options.seed = 100 + i;
    const RenderedImage r = RenderTarget(camera, board, poses[i], options).value();
    const Detection d = DetectTarget(r.image, board);
    ASSERT_EQ(d.status, DetectionStatus::kOk) << i;
    views.push_back({"render" + std::to_string(i), d.pixels, {}, DetectionStatus::kOk, ""});
  }
  const Calibration c = Calibrate(board, camera.width_px, camera.height_px, views).value();
  const IntrinsicParameters truth = camera.Parameters(), estimate = c.camera.Parameters();
  const Eigen::VectorXd sd = c.StdDev();
  for (int i = 0; i < 9; ++i) EXPECT_LT(std::abs(estimate[i] - truth[i]), 3 * sd(i)) << IntrinsicParameterName(i);
  EXPECT_LT(c.rms_px, 0.1);
}

// A 100-degree wide-angle lens with the rational model: from the closed-form start the solve
// reaches the same minimum as from the truth (the global one: its cost is that of the noise).
TEST(Calibrate, WideAngleRationalModelReachesTheGlobalMinimum) {
  Intrinsics camera;
  camera.width_px = 1920;
  camera.height_px = 1080;
  camera.fx_px = camera.fy_px = 960.0 / std::tan(50.0 * M_PI / 180.0);  // 100 deg horizontal field
  camera.cx_px = 962.4;
  camera.cy_px = 537.9;
  camera.distortion = {0.1, 0.01, 0.0003, -0.0002, 0.0, 0.5, 0.02, 0.0};  // strong barrel, monotonic
  Scene scene{camera, testing::Grid(11, 8, 40), {}};
  std::mt19937_64 rng = testing::MakeRng("CalibrateWideAngle");
  scene.poses = RandomViews(camera, scene.board, 20, 40, 300, 900, rng);
  const std::vector<CalibrationView> views = NoisyViews(scene, 0.3, rng);
  CalibrateOptions options;
  options.model = CameraModel::kOpenCv8;
  const StatusOr<Calibration> closed = Calibrate(scene.board, 1920, 1080, views, options);
  ASSERT_TRUE(closed.ok()) << closed.status().message();
  const Calibration& from_closed_form = *closed;
  options.initial = camera;
  const StatusOr<Calibration> truth = Calibrate(scene.board, 1920, 1080, views, options);
  ASSERT_TRUE(truth.ok()) << truth.status().message();
  const Calibration& from_truth = *truth;
  EXPECT_EQ(from_truth.start, "given");
  EXPECT_NEAR(from_closed_form.rms_px, from_truth.rms_px, 1e-6 * from_truth.rms_px);
  // The noise's RMS per point is 0.3 sqrt(2) sqrt((2N - P) / 2N) px at the global minimum.
  EXPECT_NEAR(from_closed_form.sigma_px, 0.3, 0.3 * 0.05);
  // And the starts of OpenCV's calibrateCamera: reported for comparison, not asserted.
  const OpenCvResult cv = OpenCvCalibrate(scene.board, AsOpenCv(views), cv::Size(1920, 1080), cv::CALIB_RATIONAL_MODEL);
  std::printf("wide angle RMS: p4pcal %.4f px (start %s), from truth %.4f px, OpenCV %.4f px\n", from_closed_form.rms_px,
              from_closed_form.start.c_str(), from_truth.rms_px, cv.rms);
}

TEST(Calibrate, DegenerateAndBadInputAreErrorsNamingTheCause) {
  const Intrinsics camera = SyntheticCamera();
  const PlanarTarget board = testing::Grid(9, 6, 30);
  // Every view parallel to the image plane: the focal length is not observable.
  std::vector<CalibrationView> parallel;
  for (int v = 0; v < 6; ++v) {
    const Pose pose{Eigen::AngleAxisd(0.3 * v, Eigen::Vector3d::UnitZ()).toRotationMatrix(),
                    Eigen::Vector3d(-40.0 + 15 * v, 20.0 - 8 * v, 600.0 + 40 * v)};
    parallel.push_back({"p" + std::to_string(v), testing::Pixels(camera, pose, board), {}, DetectionStatus::kOk, ""});
  }
  StatusOr<Calibration> c = Calibrate(board, 1280, 960, parallel);
  ASSERT_FALSE(c.ok());
  EXPECT_NE(c.status().message().find("fx"), std::string::npos) << c.status().message();
  EXPECT_NE(c.status().message().find("degenerate"), std::string::npos) << c.status().message();

  std::mt19937_64 rng = testing::MakeRng("CalibrateBadInput");
  Scene scene{camera, board, RandomViews(camera, board, 5, 35, 500, 900, rng)};
  std::vector<CalibrationView> views = NoisyViews(scene, 0.3, rng);
  // Fewer than 3 usable views.
  std::vector<CalibrationView> two(views.begin(), views.begin() + 2);
  two.push_back({"missing", {}, {}, DetectionStatus::kNotFound, "no board"});
  c = Calibrate(board, 1280, 960, two);
  ASSERT_FALSE(c.ok());
  EXPECT_NE(c.status().message().find("at least 3"), std::string::npos) << c.status().message();
  // Collinear points: only the first row of each view used.
  std::vector<CalibrationView> rows = views;
  for (CalibrationView& v : rows) {
    v.relative_sigma.assign(board.size(), 0.0);
    for (int i = 0; i < 9; ++i) v.relative_sigma[i] = 1.0;
  }
  c = Calibrate(board, 1280, 960, rows);
  ASSERT_FALSE(c.ok());
  EXPECT_NE(c.status().message().find("collinear"), std::string::npos) << c.status().message();
  // Every parameter held.
  CalibrateOptions held;
  held.model = CameraModel::kPinhole;
  held.fix = {"fx", "fy", "cx", "cy"};
  c = Calibrate(board, 1280, 960, views, held);
  ASSERT_FALSE(c.ok());
  EXPECT_NE(c.status().message().find("held fixed"), std::string::npos) << c.status().message();
  // Names that are no parameter of the model.
  CalibrateOptions wrong;
  wrong.model = CameraModel::kOpenCv4;
  wrong.fix = {"k3"};
  EXPECT_NE(Calibrate(board, 1280, 960, views, wrong).status().message().find("no such parameter"), std::string::npos);
  wrong.fix = {"f"};
  EXPECT_NE(Calibrate(board, 1280, 960, views, wrong).status().message().find("not a parameter"), std::string::npos);
}

// Gross outliers are dropped, reported per view, and the result is the clean data's.
TEST(Calibrate, OutlierRejectionDropsGrossErrors) {
  const Intrinsics camera = SyntheticCamera();
  const PlanarTarget board = testing::Grid(9, 6, 30);
  std::mt19937_64 rng = testing::MakeRng("CalibrateOutliers");
  Scene scene{camera, board, RandomViews(camera, board, 12, 35, 500, 900, rng)};
  const std::vector<CalibrationView> clean = NoisyViews(scene, 0.3, rng);
  std::vector<CalibrationView> dirty = clean;
  dirty[2].pixels_px[7] += Eigen::Vector2d(6, -4);
  dirty[5].pixels_px[30] += Eigen::Vector2d(-5, 5);
  dirty[9].pixels_px[0] += Eigen::Vector2d(8, 0);
  CalibrateOptions options;
  options.outlier_sigma = 5;  // a 0.3 px Gaussian passes 5 sigma (chi2, 2 dof) with p = 4e-6
  const Calibration c = Calibrate(board, 1280, 960, dirty, options).value();
  EXPECT_EQ(c.n_outliers, 3);
  EXPECT_EQ(c.views[2].outliers, std::vector<int>{7});
  EXPECT_EQ(c.views[5].outliers, std::vector<int>{30});
  EXPECT_EQ(c.views[9].outliers, std::vector<int>{0});
  EXPECT_NE(c.views[2].message.find("points 8"), std::string::npos) << c.views[2].message;
  // The same as leaving those three points out: the same data, so the same minimum (both
  // solves converge to relative steps of 1e-12, far inside a thousandth of a sigma).
  std::vector<CalibrationView> masked = dirty;
  for (auto [view, point] : {std::pair{2, 7}, {5, 30}, {9, 0}}) {
    masked[view].relative_sigma.assign(board.size(), 1.0);
    masked[view].relative_sigma[point] = 0.0;
  }
  const Calibration reference = Calibrate(board, 1280, 960, masked).value();
  const IntrinsicParameters a = c.camera.Parameters(), b = reference.camera.Parameters();
  const Eigen::VectorXd sd = reference.StdDev();
  for (int i = 0; i < 9; ++i) EXPECT_LT(std::abs(a[i] - b[i]), 1e-3 * sd(i)) << IntrinsicParameterName(i);
  EXPECT_EQ(c.n_points, reference.n_points);
  // Without rejection the outliers pull the solution by several sigma.
  const Calibration polluted = Calibrate(board, 1280, 960, dirty).value();
  EXPECT_GT(polluted.rms_px, 1.2 * c.rms_px);
  EXPECT_LT(c.rms_px, 0.5);
}

// A view no start can pose (issue 19): its points are the board's image through the plane of a
// camera that looks along the board (turned 70 deg, 100 mm from it), those imaging inside the
// image kept, so that some lie behind the camera: every pose that reproduces them puts a point
// behind it. The calibration failed to start ("degenerate set of views"); now the view is not
// used, its listing says why, and the rest calibrate to what they give without it (the same
// data: the same minimum, within a thousandth of a sigma).
TEST(Calibrate, AViewWithoutAStartPoseIsDroppedNamingWhy) {
  const Intrinsics camera = SyntheticCamera();
  const PlanarTarget board = MakeCheckerboardTarget(9, 6, 25, /*centered=*/false).value();  // X 0..200 mm
  std::mt19937_64 rng = testing::MakeRng("CalibrateNoStartPose");
  Scene scene{camera, board, RandomViews(camera, board, 8, 40, 300, 700, rng)};
  const std::vector<CalibrationView> good = NoisyViews(scene, 0.2, rng);
  std::vector<CalibrationView> views = good;
  CalibrationView through{"through_the_plane", {}, {}, DetectionStatus::kOk, ""};
  const Pose along = Pose::FromAttitude(Attitude::FromDegrees(0, 0, 70), Eigen::Vector3d(-30, -60, 100));
  int behind = 0, in_front = 0;
  for (const Eigen::Vector2d& xy : board.points_mm) {
    const Eigen::Vector3d x = along.Apply(Eigen::Vector3d(xy(0), xy(1), 0));
    Eigen::Vector2d p = PixelFromNormalized(camera, x.head<2>() / x(2));
    if (p(0) > 0 && p(1) > 0 && p(0) < camera.width_px - 1 && p(1) < camera.height_px - 1) {
      ++(x(2) < 0 ? behind : in_front);
    } else {
      p.setConstant(std::numeric_limits<double>::quiet_NaN());  // not seen
    }
    through.pixels_px.push_back(p);
  }
  ASSERT_GE(behind, 4);
  ASSERT_GE(in_front, 4);
  views.push_back(through);
  const StatusOr<Calibration> c = Calibrate(board, camera.width_px, camera.height_px, views);
  ASSERT_TRUE(c.ok()) << c.status().message();
  ASSERT_EQ(c->views.size(), views.size());
  EXPECT_FALSE(c->views.back().used);
  EXPECT_STREQ(c->views.back().StatusName(), "not_used");
  EXPECT_NE(c->views.back().message.find("no start pose"), std::string::npos) << c->views.back().message;
  const Calibration reference = Calibrate(board, camera.width_px, camera.height_px, good).value();
  const IntrinsicParameters a = c->camera.Parameters(), b = reference.camera.Parameters();
  const Eigen::VectorXd sd = reference.StdDev();
  for (int i = 0; i < 9; ++i) EXPECT_LT(std::abs(a[i] - b[i]), 1e-3 * sd(i)) << IntrinsicParameterName(i);
  EXPECT_EQ(c->n_points, reference.n_points);
}

// Issue 30: a view whose ids are mislabelled but that a start can still pose (ids shuffled) was
// used and pulled the solve to an RMS of 41-60 px. It is left out at the start, naming why, and
// the rest calibrate as they do without it (the same data: within a thousandth of a sigma). (A
// board numbered in mirror, as one seen through its plane, is a reflection of the board: an
// affine map, so a pose of the board seen from behind reproduces it exactly; residuals cannot
// tell it, and it is no error of the geometry.)
TEST(Calibrate, MislabelledViewsAreLeftOutAtTheStart) {
  const Intrinsics camera = SyntheticCamera();
  const PlanarTarget board = MakeCheckerboardTarget(9, 6, 25).value();
  std::mt19937_64 rng = testing::MakeRng("CalibrateMislabelled");
  Scene scene{camera, board, RandomViews(camera, board, 10, 40, 300, 700, rng)};
  const std::vector<CalibrationView> good = NoisyViews(scene, 0.2, rng);
  std::vector<CalibrationView> views = good;
  for (int k = 0; k < 2; ++k) {
    CalibrationView shuffled = good[k];
    shuffled.name = "shuffled" + std::to_string(k);
    std::shuffle(shuffled.pixels_px.begin(), shuffled.pixels_px.end(), rng);
    views.push_back(shuffled);
  }
  const StatusOr<Calibration> c = Calibrate(board, camera.width_px, camera.height_px, views);
  ASSERT_TRUE(c.ok()) << c.status().message();
  for (size_t v = good.size(); v < views.size(); ++v) {
    EXPECT_FALSE(c->views[v].used) << views[v].name;
    EXPECT_NE(c->views[v].message.find("its points fit no pose of the board at the start"), std::string::npos)
        << views[v].name << ": " << c->views[v].message;
  }
  EXPECT_LT(c->rms_px, 0.3);  // the views' own noise, 0.2 px
  const Calibration reference = Calibrate(board, camera.width_px, camera.height_px, good).value();
  const IntrinsicParameters a = c->camera.Parameters(), b = reference.camera.Parameters();
  const Eigen::VectorXd sd = reference.StdDev();
  for (int i = 0; i < 9; ++i) EXPECT_LT(std::abs(a[i] - b[i]), 1e-3 * sd(i)) << IntrinsicParameterName(i);
}

// A bowed board (mrcal's model, 1.5 mm and -0.8 mm): the fit recovers it within 3 sigma and
// lowers the RMS; without the warp the camera absorbs it.
TEST(Calibrate, BoardWarpIsFittedAndReported) {
  const Intrinsics camera = SyntheticCamera();
  PlanarTarget board = testing::Grid(9, 6, 30);
  std::mt19937_64 rng = testing::MakeRng("CalibrateWarp");
  const std::vector<Pose> poses = RandomViews(camera, board, 12, 35, 500, 900, rng);
  const double kx = 1.5, ky = -0.8;
  std::normal_distribution<double> noise(0, 0.2);
  std::vector<CalibrationView> views;
  for (const Pose& pose : poses) {
    std::vector<Eigen::Vector2d> px;
    for (const Eigen::Vector2d& p : board.points_mm) {
      const double xr = p(0) / 120.0, yr = p(1) / 75.0;  // the centred 9x6 board spans +-120 x +-75 mm
      const Eigen::Vector3d x = pose.Apply(Eigen::Vector3d(p(0), p(1), kx * (1 - xr * xr) + ky * (1 - yr * yr)));
      px.push_back(PixelFromNormalized(camera, Eigen::Vector2d(x(0) / x(2), x(1) / x(2))) +
                   Eigen::Vector2d(noise(rng), noise(rng)));
    }
    views.push_back({"warped", px, {}, DetectionStatus::kOk, ""});
  }
  CalibrateOptions options;
  options.board_warp = true;
  const Calibration c = Calibrate(board, 1280, 960, views, options).value();
  EXPECT_LT(std::abs(c.board_warp_mm(0) - kx), 3 * std::sqrt(c.board_warp_covariance(0, 0)));
  EXPECT_LT(std::abs(c.board_warp_mm(1) - ky), 3 * std::sqrt(c.board_warp_covariance(1, 1)));
  EXPECT_LT(c.rms_px, c.rms_without_warp_px);
  EXPECT_EQ(c.n_parameters, 9 + 2 + 6 * 12);
}

// The record written with the camera reads back through cv::FileStorage and p4pcal's reader.
TEST(Calibrate, CameraFileCarriesTheCovariance) {
  const PlanarTarget board = testing::Grid(9, 6, 25);
  const Calibration c = Calibrate(board, 640, 480, RealViews(board)).value();
  const CameraCalibrationInfo info = c.Info();
  const std::string text = OpenCvCameraYaml(c.camera, &info);
  cv::FileStorage fs(text, cv::FileStorage::READ | cv::FileStorage::MEMORY);
  cv::Mat k, d, cov;
  fs["camera_matrix"] >> k;
  fs["distortion_coefficients"] >> d;
  fs["intrinsics_covariance"] >> cov;
  EXPECT_EQ(k.at<double>(0, 0), c.camera.fx_px);
  EXPECT_EQ(d.total(), 5u);
  EXPECT_EQ(cov.rows, 9);
  EXPECT_EQ(static_cast<int>(fs["n_views"]), 13);
  EXPECT_EQ(static_cast<std::string>(fs["model"]), "opencv5");
  const CameraFile back = ParseCameraFileWithCalibration(text, "cam.yaml").value();
  ASSERT_TRUE(back.calibration.has_value());
  EXPECT_EQ(back.calibration->FullCovariance(), c.covariance);
  EXPECT_EQ(back.camera.Parameters(), c.camera.Parameters());
}

}  // namespace
}  // namespace p4pcal
