// SPDX-License-Identifier: Apache-2.0
// Fisheye calibration (issue 20): the kb4 (cv::fisheye) and double sphere models through
// Calibrate, against cv::fisheye::calibrate on the real fisheye set, honest uncertainty by Monte
// Carlo on synthetic 190-200 deg lenses, and the two models against each other.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <random>
#include <string>
#include <thread>
#include <vector>

#include <Eigen/Geometry>
#include <opencv2/calib3d.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "p4pcal/analysis/projection_diff.h"
#include "p4pcal/base/camera.h"
#include "p4pcal/base/pose.h"
#include "p4pcal/base/target.h"
#include "p4pcal/calibration/calibrate.h"
#include "p4pcal/vision/detect.h"
#include "p4pcal/vision/render.h"
#include "calibration_scenes.h"
#include "test_scenes.h"

namespace p4pcal {
namespace {

const std::string kFisheyeSet = std::string(P4PCAL_SOURCE_DIR) + "/data/fisheye-chessboard-9x6-left";

std::vector<std::string> FisheyeFiles() {
  std::vector<std::string> files;
  for (const auto& e : std::filesystem::directory_iterator(kFisheyeSet)) {
    if (e.path().extension() == ".jpg") files.push_back(e.path().string());
  }
  std::sort(files.begin(), files.end());
  return files;
}

PlanarTarget FisheyeBoard() { return MakeCheckerboardTarget(9, 6, 24.23).value(); }

// OpenCV's corners of the set, as its README says they were found (adaptive threshold and
// normalisation, cornerSubPix 5 x 5).
std::vector<std::vector<cv::Point2f>> OpenCvCorners() {
  std::vector<std::vector<cv::Point2f>> all;
  for (const std::string& f : FisheyeFiles()) {
    const cv::Mat image = cv::imread(f, cv::IMREAD_GRAYSCALE);
    std::vector<cv::Point2f> corners;
    if (!cv::findChessboardCorners(image, cv::Size(9, 6), corners,
                                   cv::CALIB_CB_ADAPTIVE_THRESH | cv::CALIB_CB_NORMALIZE_IMAGE)) {
      continue;
    }
    cv::cornerSubPix(image, corners, cv::Size(5, 5), cv::Size(-1, -1),
                     cv::TermCriteria(cv::TermCriteria::EPS + cv::TermCriteria::COUNT, 30, 0.0001));
    all.push_back(corners);
  }
  return all;
}

std::vector<CalibrationView> AsViews(const std::vector<std::vector<cv::Point2f>>& corners) {
  std::vector<CalibrationView> views;
  for (size_t v = 0; v < corners.size(); ++v) {
    CalibrationView view{"view" + std::to_string(v + 1), {}, {}, DetectionStatus::kOk, ""};
    for (const cv::Point2f& p : corners[v]) view.pixels_px.emplace_back(p.x, p.y);
    views.push_back(view);
  }
  return views;
}

CalibrateOptions Model(CameraModel model) {
  CalibrateOptions o;
  o.model = model;
  o.uncertainty_grid_cols = 8;
  o.uncertainty_grid_rows = 5;
  return o;
}

struct CvFisheye {
  cv::Matx33d k;
  cv::Vec4d d;
  double rms = 0;
};

// cv::fisheye::calibrate as the set's README ran it (FIX_SKEW, RECOMPUTE_EXTRINSIC), iterated to
// its tightest criterion.
CvFisheye CvFisheyeCalibrate(const PlanarTarget& board, const std::vector<std::vector<cv::Point2f>>& corners) {
  std::vector<std::vector<cv::Point3d>> object(corners.size());
  std::vector<std::vector<cv::Point2d>> image(corners.size());
  for (size_t v = 0; v < corners.size(); ++v) {
    for (const Eigen::Vector2d& p : board.points_mm) object[v].emplace_back(p(0), p(1), 0.0);
    for (const cv::Point2f& p : corners[v]) image[v].emplace_back(p.x, p.y);
  }
  CvFisheye r;
  std::vector<cv::Vec3d> rvecs, tvecs;
  r.rms = cv::fisheye::calibrate(object, image, cv::Size(960, 600), r.k, r.d, rvecs, tvecs,
                                 cv::fisheye::CALIB_FIX_SKEW | cv::fisheye::CALIB_RECOMPUTE_EXTRINSIC,
                                 cv::TermCriteria(cv::TermCriteria::COUNT + cv::TermCriteria::EPS, 1000, 1e-15));
  return r;
}

// Same corners as cv::fisheye::calibrate: both minimise the same sum of squared reprojection
// errors over the same kb4 model, so p4pcal's RMS is no worse (1e-9 relative: both converge to
// 1e-15 steps) and each intrinsic agrees within 0.1 of its standard deviation, unless p4pcal's
// cost is lower there (then OpenCV stopped short of the minimum: the test says so).
TEST(FisheyeCalibrate, Kb4MatchesCvFisheyeOnTheRealSet) {
  const PlanarTarget board = FisheyeBoard();
  const std::vector<std::vector<cv::Point2f>> corners = OpenCvCorners();
  ASSERT_EQ(corners.size(), 29u);
  const CvFisheye cv = CvFisheyeCalibrate(board, corners);
  const StatusOr<Calibration> ours = Calibrate(board, 960, 600, AsViews(corners), Model(CameraModel::kKb4));
  ASSERT_TRUE(ours.ok()) << ours.status().message();
  std::printf("RMS p4pcal %.6f px, cv::fisheye %.6f px (start %s)\n", ours->rms_px, cv.rms, ours->start.c_str());
  EXPECT_LE(ours->rms_px, cv.rms * (1 + 1e-9));
  const bool lower = ours->rms_px < cv.rms * (1 - 1e-6);
  const double theirs[8] = {cv.k(0, 0), cv.k(1, 1), cv.k(0, 2), cv.k(1, 2), cv.d[0], cv.d[1], cv.d[2], cv.d[3]};
  const IntrinsicParameters p = ours->camera.Parameters();
  const Eigen::VectorXd sd = ours->StdDev();
  ASSERT_EQ(ours->parameters.size(), 8u);
  for (int i = 0; i < 8; ++i) {
    const int k = ours->parameters[i];
    const double gap = std::abs(p[k] - theirs[i]) / sd(i);
    std::printf("%-3s p4pcal %.6g +- %.3g, cv::fisheye %.6g: %.3f sigma apart\n", IntrinsicParameterName(k), p[k], sd(i),
                theirs[i], gap);
    if (!lower) {
      EXPECT_LT(gap, 0.1) << IntrinsicParameterName(k);
    }
  }
  if (lower) std::printf("p4pcal's cost is lower than cv::fisheye's: OpenCV stopped short of the minimum\n");
  EXPECT_EQ(ours->views.size(), 29u);
  for (const CalibratedView& v : ours->views) EXPECT_TRUE(v.used) << v.name << ": " << v.message;
}

// p4pcal's own detection of the set: every view OpenCV finds, and a kb4 calibration as good.
TEST(FisheyeCalibrate, OwnDetectionsCalibrateEveryView) {
  const PlanarTarget board = FisheyeBoard();
  std::vector<CalibrationView> views;
  for (const std::string& f : FisheyeFiles()) {
    const Detection d = DetectTarget(cv::imread(f, cv::IMREAD_GRAYSCALE), board);
    EXPECT_EQ(d.status, DetectionStatus::kOk) << f;
    if (d.status == DetectionStatus::kOk) views.push_back({f, d.pixels, {}, DetectionStatus::kOk, ""});
  }
  ASSERT_EQ(views.size(), 29u);
  const StatusOr<Calibration> c = Calibrate(board, 960, 600, views, Model(CameraModel::kKb4));
  ASSERT_TRUE(c.ok()) << c.status().message();
  int used = 0;
  for (const CalibratedView& v : c->views) used += v.used ? 1 : 0;
  EXPECT_EQ(used, 29);
  std::printf("own detections: RMS %.4f px, fx %.3f +- %.3f\n", c->rms_px, c->camera.fx_px, c->StdDev()(0));
  // The corners' noise is a fraction of a pixel: a fit several times worse is a wrong model or start.
  EXPECT_LT(c->rms_px, 0.5);
}

// The double sphere and kb4 models on the same real corners: the double-sphere paper reports the
// two as equally accurate on real fisheye lenses; within 5 % of each other's RMS here. Where they
// disagree is what projection_diff reports: within the board's reach, far below a pixel.
TEST(FisheyeCalibrate, DoubleSphereAndKb4AgreeOnTheRealSet) {
  const PlanarTarget board = FisheyeBoard();
  const std::vector<CalibrationView> views = AsViews(OpenCvCorners());
  const StatusOr<Calibration> kb4 = Calibrate(board, 960, 600, views, Model(CameraModel::kKb4));
  const StatusOr<Calibration> ds = Calibrate(board, 960, 600, views, Model(CameraModel::kDs));
  ASSERT_TRUE(kb4.ok()) << kb4.status().message();
  ASSERT_TRUE(ds.ok()) << ds.status().message();
  std::printf("RMS kb4 %.5f px, ds %.5f px; ds xi %.4f alpha %.4f\n", kb4->rms_px, ds->rms_px, ds->camera.distortion.xi,
              ds->camera.distortion.alpha);
  EXPECT_NEAR(ds->rms_px, kb4->rms_px, 0.05 * kb4->rms_px);
  // This lens's best double sphere is at xi = 0, the model's singular point: xi is held there,
  // and the result says so (calibrate.h, `note`).
  std::printf("note: %s\n", ds->note.c_str());
  EXPECT_NE(ds->note.find("xi held at 0"), std::string::npos) << ds->note;
  EXPECT_FALSE(ds->free[4]);
  EXPECT_EQ(IntrinsicParameterName(4, ds->camera.lens), std::string("xi"));
  EXPECT_EQ(ds->Info().intrinsics_names[5], "alpha");
}

// A synthetic fisheye lens and views of a board spread over its field, up to `max_theta_deg`
// off the axis (the board's centre), facing the camera within 35 deg, at 250-600 mm.
std::vector<Pose> FieldViews(const Intrinsics& camera, const PlanarTarget& board, int count, double max_theta_deg,
                             std::mt19937_64& rng) {
  std::uniform_real_distribution<double> unit(0, 1), tilt(-35, 35), spin(-180, 180), depth(250, 600);
  Eigen::Vector2d centre = Eigen::Vector2d::Zero();
  for (const Eigen::Vector2d& p : board.points_mm) centre += p / board.size();
  std::vector<Pose> poses;
  while (static_cast<int>(poses.size()) < count) {
    // Directions uniform in theta (not in solid angle), so that the rim is reached.
    const double theta = unit(rng) * max_theta_deg * M_PI / 180, phi = unit(rng) * 2 * M_PI;
    const Eigen::Vector3d direction(std::sin(theta) * std::cos(phi), std::sin(theta) * std::sin(phi), std::cos(theta));
    // The board faces back along the direction, then tilts and spins.
    const Eigen::Matrix3d facing = Eigen::Quaterniond::FromTwoVectors(Eigen::Vector3d::UnitZ(), direction).toRotationMatrix();
    const Eigen::Matrix3d r = facing * Eigen::AngleAxisd(tilt(rng) * M_PI / 180, Eigen::Vector3d::UnitX()) *
                              Eigen::AngleAxisd(tilt(rng) * M_PI / 180, Eigen::Vector3d::UnitY()) *
                              Eigen::AngleAxisd(spin(rng) * M_PI / 180, Eigen::Vector3d::UnitZ());
    const Eigen::Vector3d t = direction * depth(rng) - r * Eigen::Vector3d(centre(0), centre(1), 0.0);
    const Pose pose{r, t};
    StatusOr<std::vector<Eigen::Vector2d>> px = ProjectTarget(camera, pose, board);
    if (!px.ok()) continue;
    bool inside = true;
    for (const Eigen::Vector2d& p : *px) {
      inside = inside && p(0) > 10 && p(1) > 10 && p(0) < camera.width_px - 11 && p(1) < camera.height_px - 11;
    }
    if (inside) poses.push_back(pose);
  }
  return poses;
}

// A kb4 lens of a 200 deg circle (100 deg off the axis images at theta_d 1.75 rad, r = 506 px at
// f 290 px: past the 480 px half-height of its 1280 x 960 frame, inside the 640 px half-width),
// and a double sphere lens whose 100 deg images at r = 423 px.
Intrinsics Kb4Lens() {
  Intrinsics c;
  c.lens = LensModel::kKannalaBrandt;
  c.fx_px = 290.0;
  c.fy_px = 290.6;
  c.cx_px = 641.3;
  c.cy_px = 478.2;
  c.width_px = 1280;
  c.height_px = 960;
  c.distortion.k1 = 0.021;
  c.distortion.k2 = -0.011;
  c.distortion.k3 = 0.0032;
  c.distortion.k4 = -0.0006;
  return c;
}

Intrinsics DsLens(double xi = -0.27, double alpha = 0.57) {
  Intrinsics c;
  c.lens = LensModel::kDoubleSphere;
  c.fx_px = 250.0 * (1 + xi);  // 250 px on the axis, where the lens images as f / (1 + xi)
  c.fy_px = c.fx_px + 0.4;
  c.cx_px = 641.3;
  c.cy_px = 478.2;
  c.width_px = 1280;
  c.height_px = 960;
  c.distortion.xi = xi;
  c.distortion.alpha = alpha;
  return c;
}

// Honest uncertainty: Monte Carlo over 400 calibrations of 20 views at 0.3 px, points up to 95 deg
// off the axis. The relative standard error of a standard deviation from M = 400 samples is
// 1 / sqrt(2 M) = 3.5 %, so 10 % is 2.8 standard errors; the mean NEES of a d-vector has standard
// error sqrt(2 d / M), 10 % of d is 0.1 sqrt(M d / 2) = 3.5 (d 6) to 4 (d 8) of them. Each trial's
// truth is recovered within 3 sigma per parameter in 99.7 % of the trials (at most 1.5 % miss here).
void CheckMonteCarlo(const Intrinsics& lens, CameraModel model, const std::string& name) {
  testing::Scene scene;
  scene.camera = lens;
  scene.board = testing::Grid(9, 6, 30);
  std::mt19937_64 rng = testing::MakeRng(name + "Views");
  scene.poses = FieldViews(lens, scene.board, 20, 95, rng);
  CalibrateOptions options = Model(model);
  options.uncertainty_grid_cols = options.uncertainty_grid_rows = 2;
  const int trials = testing::kSanitized ? 16 : 400;  // the Release suite's statistics need 400
  const std::vector<Calibration> runs = testing::MonteCarlo(scene, trials, 0.3, options, name);
  const std::vector<int> parameters = ModelParameters(model);
  const int n = static_cast<int>(parameters.size());
  const IntrinsicParameters truth = lens.Parameters();
  Eigen::VectorXd mean = Eigen::VectorXd::Zero(n), square = Eigen::VectorXd::Zero(n), reported = Eigen::VectorXd::Zero(n);
  double nees = 0;
  int outside_3_sigma = 0;
  for (const Calibration& c : runs) {
    const IntrinsicParameters estimate = c.camera.Parameters();
    Eigen::VectorXd e(n);
    Eigen::MatrixXd covariance(n, n);
    for (int i = 0; i < n; ++i) {
      e(i) = estimate[parameters[i]] - truth[parameters[i]];
      for (int j = 0; j < n; ++j) covariance(i, j) = c.covariance(parameters[i], parameters[j]);
    }
    const Eigen::VectorXd sd = c.StdDev();
    for (int i = 0; i < n; ++i) outside_3_sigma += std::abs(e(i)) > 3 * sd(i) ? 1 : 0;
    mean += e;
    square += e.cwiseProduct(e);
    reported += sd;
    nees += e.dot(covariance.ldlt().solve(e));
  }
  if (testing::kSanitized) return;
  mean /= trials;
  const Eigen::VectorXd spread = (square / trials - mean.cwiseProduct(mean)).cwiseSqrt();
  reported /= trials;
  for (int i = 0; i < n; ++i) {
    const char* p = IntrinsicParameterName(parameters[i], lens.lens);
    std::printf("%s %-5s spread / reported %.3f, mean error %.3g sigma\n", name.c_str(), p, spread(i) / reported(i),
                mean(i) / reported(i));
    EXPECT_NEAR(spread(i), reported(i), 0.10 * reported(i)) << p;
  }
  std::printf("%s mean NEES %.3f (dimension %d); %d of %d values beyond 3 sigma\n", name.c_str(), nees / trials, n,
              outside_3_sigma, n * trials);
  EXPECT_NEAR(nees / trials, n, 0.10 * n);
  EXPECT_LE(outside_3_sigma, 0.015 * n * trials);
}

TEST(FisheyeCalibrate, Kb4UncertaintyMatchesMonteCarlo) { CheckMonteCarlo(Kb4Lens(), CameraModel::kKb4, "FisheyeKb4"); }

// The double sphere of the order of the lenses of its paper (xi -0.27, alpha 0.57). Nearer xi = 0
// its likelihood has two branches (below): with xi -0.18 the other branch (xi +0.21) fits the
// noise-free views to 0.032 px, and at 0.3 px noise it wins about 4 % of the trials; here it is at
// 0.115 px, 6 standard deviations of the cost difference away.
TEST(FisheyeCalibrate, DoubleSphereUncertaintyMatchesMonteCarlo) {
  CheckMonteCarlo(DsLens(), CameraModel::kDs, "FisheyeDs");
}

// The double sphere's two branches: from xi = 0 alone the solve may end on either (calibrate.h);
// from three starts the truth is found (noise-free: to rounding), and where the other branch's
// cost is within the noise of it the result says so.
TEST(FisheyeCalibrate, DoubleSphereFindsTheRightBranchAndSaysWhenItCannot) {
  const Intrinsics lens = DsLens(-0.18, 0.59);
  testing::Scene scene{lens, testing::Grid(9, 6, 30), {}};
  std::mt19937_64 rng = testing::MakeRng("FisheyeDsBranches");
  scene.poses = FieldViews(lens, scene.board, 20, 95, rng);
  std::vector<CalibrationView> exact_views;
  for (const Pose& pose : scene.poses) exact_views.push_back({"v", testing::Pixels(lens, pose, scene.board), {}, DetectionStatus::kOk, ""});
  const StatusOr<Calibration> exact = Calibrate(scene.board, 1280, 960, exact_views, Model(CameraModel::kDs));
  ASSERT_TRUE(exact.ok()) << exact.status().message();
  EXPECT_NEAR(exact->camera.distortion.xi, -0.18, 1e-6);
  EXPECT_NEAR(exact->camera.fx_px, lens.fx_px, 1e-4);
  EXPECT_EQ(exact->note, "");
  const StatusOr<Calibration> noisy = Calibrate(scene.board, 1280, 960, testing::NoisyViews(scene, 0.3, rng), Model(CameraModel::kDs));
  ASSERT_TRUE(noisy.ok()) << noisy.status().message();
  std::printf("0.3 px: xi %.4f, note: %s\n", noisy->camera.distortion.xi, noisy->note.c_str());
  EXPECT_NE(noisy->note.find("a second double sphere fit"), std::string::npos) << noisy->note;
}

// The views reach past 90 deg off the axis, where no pinhole-normalised coordinate exists: the
// start and the solve work on the camera-frame points (PixelFromCamera).
TEST(FisheyeCalibrate, ViewsPastNinetyDegreesAreUsed) {
  const Intrinsics lens = Kb4Lens();
  const PlanarTarget board = testing::Grid(9, 6, 30);
  std::mt19937_64 rng = testing::MakeRng("FisheyePastNinety");
  std::vector<Pose> poses = FieldViews(lens, board, 12, 60, rng);
  // Two views whose boards reach 92-100 deg off the axis, one on each side.
  for (double side : {1.0, -1.0}) {
    const Eigen::Vector3d direction(side * std::sin(1.6), 0.0, std::cos(1.6));
    const Eigen::Matrix3d r = Eigen::Quaterniond::FromTwoVectors(Eigen::Vector3d::UnitZ(), direction).toRotationMatrix();
    poses.push_back({r, direction * 350.0});
  }
  testing::Scene scene{lens, board, poses};
  std::vector<CalibrationView> views = testing::NoisyViews(scene, 0.2, rng);
  int past_ninety = 0;
  for (int v = 12; v < 14; ++v) {
    for (const Eigen::Vector2d& p : board.points_mm) past_ninety += poses[v].Apply({p(0), p(1), 0})(2) < 0 ? 1 : 0;
  }
  ASSERT_GT(past_ninety, 10);  // the scene is what it says
  const StatusOr<Calibration> c = Calibrate(board, 1280, 960, views, Model(CameraModel::kKb4));
  ASSERT_TRUE(c.ok()) << c.status().message();
  for (const CalibratedView& v : c->views) EXPECT_TRUE(v.used) << v.name << ": " << v.message;
  const IntrinsicParameters truth = lens.Parameters(), got = c->camera.Parameters();
  const Eigen::VectorXd sd = c->StdDev();
  for (size_t i = 0; i < c->parameters.size(); ++i) {
    const int k = c->parameters[i];
    EXPECT_LT(std::abs(got[k] - truth[k]), 4 * sd(i)) << IntrinsicParameterName(k);  // 4 sigma: 8 values, p < 5e-4
  }
}

// Rendered fisheye images (blur, sensor noise) with known kb4 and ds intrinsics: p4pcal's
// detection, then calibration; every intrinsic within 3 reported sigma of the truth. The views
// reach 80 deg off the axis (the chessboard detector's reach on boards this curved); a view
// the detector misses is left out (at least 10 of 14 kept, 6 of 10 under the sanitizers). (With the views of the seed name
// "FisheyeRenderDs", OpenCV's findChessboardCorners spent 50 s on view 4, which it then found:
// OpenCV's detector, not the lens, and not what this test is about.)
void CheckRendered(const Intrinsics& lens, CameraModel model, const std::string& name) {
  const PlanarTarget board = testing::Grid(9, 6, 30);
  std::mt19937_64 rng = testing::MakeRng(name);
  // 10 under the sanitizers (test_scenes.h): the same paths, at a third less of their slowest test.
  const int count = testing::kSanitized ? 10 : 14;
  const std::vector<Pose> poses = FieldViews(lens, board, count, 80, rng);
  std::vector<CalibrationView> views;
  for (size_t i = 0; i < poses.size(); ++i) {
    RenderOptions options;
    options.blur_sigma_px = 0.7;
    options.noise_dn = 2.0;
    options.seed = 200 + i;
    const RenderedImage r = RenderTarget(lens, board, poses[i], options).value();
    const Detection d = DetectTarget(r.image, board);
    if (d.status == DetectionStatus::kOk) views.push_back({"render" + std::to_string(i), d.pixels, {}, DetectionStatus::kOk, ""});
  }
  std::printf("%s: %zu of %zu renders detected\n", name.c_str(), views.size(), poses.size());
  ASSERT_GE(static_cast<int>(views.size()), count - 4);
  const StatusOr<Calibration> c = Calibrate(board, lens.width_px, lens.height_px, views, Model(model));
  ASSERT_TRUE(c.ok()) << c.status().message();
  const IntrinsicParameters truth = lens.Parameters(), estimate = c->camera.Parameters();
  const Eigen::VectorXd sd = c->StdDev();
  for (size_t i = 0; i < c->parameters.size(); ++i) {
    const int k = c->parameters[i];
    EXPECT_LT(std::abs(estimate[k] - truth[k]), 3 * sd(i)) << IntrinsicParameterName(k, lens.lens) << " " << estimate[k]
                                                           << " +- " << sd(i) << ", truth " << truth[k];
  }
  std::printf("%s: RMS %.4f px\n", name.c_str(), c->rms_px);
  EXPECT_LT(c->rms_px, 0.1);  // the renders' corners are found to a few hundredths of a pixel
}

TEST(FisheyeCalibrate, RenderedKb4ImagesRecoverTheTruth) { CheckRendered(Kb4Lens(), CameraModel::kKb4, "FisheyeRenderKb4"); }

TEST(FisheyeCalibrate, RenderedDoubleSphereImagesRecoverTheTruth) {
  CheckRendered(DsLens(), CameraModel::kDs, "FisheyeRenderDoubleSphere");
}

// The fisheye models refuse what they do not have, naming it.
TEST(FisheyeCalibrate, OptionsNameTheModelsParameters) {
  CalibrateOptions o = Model(CameraModel::kDs);
  o.fix = {"k1"};
  ASSERT_FALSE(o.Validate().ok());
  EXPECT_NE(o.Validate().message().find("not a parameter of the ds model (fx fy cx cy xi alpha)"), std::string::npos)
      << o.Validate().message();
  o.fix = {"alpha"};
  EXPECT_TRUE(o.Validate().ok()) << o.Validate().message();
  o = Model(CameraModel::kKb4);
  o.fix = {"p1"};
  EXPECT_FALSE(o.Validate().ok());
  o.initial = DsLens();
  o.fix.clear();
  ASSERT_FALSE(o.Validate().ok());
  EXPECT_NE(o.Validate().message().find("double_sphere lens: the kb4 model is a kannala_brandt lens"), std::string::npos)
      << o.Validate().message();
}

}  // namespace
}  // namespace p4pcal
