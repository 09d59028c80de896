// SPDX-License-Identifier: Apache-2.0
// A rig's calibration (rig.h): OpenCV's stereoCalibrate on its own stereo sample, the joint
// covariance against Monte Carlo, and the rigs whose poses the frames cannot determine.
#include "p4pcal/calibration/rig.h"

#include <algorithm>
#include <cmath>
#include <random>
#include <string>
#include <thread>
#include <vector>

#include <Eigen/Geometry>
#include <gtest/gtest.h>
#include <opencv2/calib3d.hpp>
#include <opencv2/core/persistence.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "p4pcal/analysis/rig_verdict.h"
#include "p4pcal/analysis/triangulate.h"
#include "p4pcal/formats/rig_file.h"
#include "p4pcal/formats/target_spec.h"
#include "calibration_scenes.h"
#include "rig_scenes.h"
#include "test_scenes.h"

namespace p4pcal {
namespace {

using testing::MakeRng;

const std::string kStereo = std::string(P4PCAL_SOURCE_DIR) + "/data/opencv-stereo-9x6/";

// The corners of OpenCV's stereo_calib.cpp: findChessboardCorners (adaptive threshold, normalised)
// and cornerSubPix 11 x 11 (30 iterations or 0.01 px).
std::vector<cv::Point2f> SampleCorners(const std::string& file) {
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

CalibrationView ViewOf(const std::string& name, const std::vector<cv::Point2f>& corners) {
  CalibrationView v;
  v.name = name;
  for (const cv::Point2f& p : corners) v.pixels_px.emplace_back(p.x, p.y);
  return v;
}

// Every intrinsic free from each camera's own calibration, outliers and warp off: the problem
// cv::stereoCalibrate with CALIB_USE_INTRINSIC_GUESS solves (5 distortion coefficients, one board
// pose per pair), so both must reach the same minimum. OpenCV is given a tight criterion (300
// iterations or a step of 1e-12) so that its stop is not what differs; the floors are the issue's:
// T within 0.01 mm (1e-4 of the 83 mm baseline), rotation within 0.001 deg, RMS no worse (to 1e-6 px,
// the rounding of a converged RMS).
struct StereoSample {
  std::vector<std::vector<cv::Point3f>> object;
  std::vector<std::vector<cv::Point2f>> left, right;
  RigCamera l{"left", 640, 480, {}, {}, {}}, r{"right", 640, 480, {}, {}, {}};
};

StereoSample LoadStereoSample() {
  StereoSample sample;
  auto& [object, left, right, l, r] = sample;
  std::vector<cv::Point3f> board;
  for (int i = 0; i < 6; ++i) {
    for (int j = 0; j < 9; ++j) board.emplace_back(25.0f * j, 25.0f * i, 0.0f);
  }
  for (const char* frame : {"01", "02", "03", "04", "05", "06", "07", "08", "09", "11", "12", "13", "14"}) {
    const std::vector<cv::Point2f> a = SampleCorners(kStereo + "left" + frame + ".jpg");
    const std::vector<cv::Point2f> b = SampleCorners(kStereo + "right" + frame + ".jpg");
    if (a.empty() || b.empty()) continue;  // as stereo_calib.cpp: a pair is used when both are found
    object.push_back(board);
    left.push_back(a);
    right.push_back(b);
    l.views.push_back(ViewOf(std::string("left") + frame, a));
    l.frames.push_back(frame);
    r.views.push_back(ViewOf(std::string("right") + frame, b));
    r.frames.push_back(frame);
  }
  return sample;
}

TEST(RigTest, MatchesOpenCvStereoCalibrateOnItsSample) {
  StereoSample sample = LoadStereoSample();
  auto& [object, left, right, l, r] = sample;
  ASSERT_GE(object.size(), 10u);
  const cv::Size size(640, 480);
  cv::Mat k1, d1, k2, d2, rotation, t, e, f;
  std::vector<cv::Mat> rv, tv;
  cv::calibrateCamera(object, left, size, k1, d1, rv, tv);
  cv::calibrateCamera(object, right, size, k2, d2, rv, tv);
  const double opencv_rms =
      cv::stereoCalibrate(object, left, right, k1, d1, k2, d2, size, rotation, t, e, f, cv::CALIB_USE_INTRINSIC_GUESS,
                          cv::TermCriteria(cv::TermCriteria::COUNT + cv::TermCriteria::EPS, 300, 1e-12));
  const StatusOr<PlanarTarget> target = ParseTargetSpec("checkerboard:9x6:25");
  ASSERT_TRUE(target.ok());
  const StatusOr<RigCalibration> rig = CalibrateRig(*target, {l, r});
  ASSERT_TRUE(rig.ok()) << rig.status().message();
  const Pose& right_from_left = rig->camera_from_reference[1];
  for (int i = 0; i < 3; ++i) EXPECT_NEAR(right_from_left.translation_mm(i), t.at<double>(i), 0.01) << i;
  Eigen::Matrix3d opencv_rotation;
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 3; ++j) opencv_rotation(i, j) = rotation.at<double>(i, j);
  }
  const double angle_deg = Eigen::AngleAxisd(opencv_rotation.transpose() * right_from_left.rotation).angle() * 180 / M_PI;
  EXPECT_LT(angle_deg, 0.001);
  EXPECT_LE(rig->rms_px, opencv_rms + 1e-6);
  EXPECT_EQ(rig->shared_frames(0, 1), static_cast<int>(object.size()));
  // The baseline's sigma is a fraction of a millimetre (the joint solve: t_z's about 0.135
  // mm): finite and positive, and far below the 83 mm it measures.
  EXPECT_GT(rig->BaselineStdDev(1), 0.0);
  EXPECT_LT(rig->BaselineStdDev(1), 1.0);
  // The rig file reads back as written: cameras, poses and the joint covariance to the 16 digits
  // FileStorage writes (1e-12 relative).
  const StatusOr<RigCalibration> read = ParseRigFile(RigYaml(*rig), "rig.yaml");
  ASSERT_TRUE(read.ok()) << read.status().message();
  EXPECT_EQ(read->names, rig->names);
  EXPECT_EQ(read->parameter_names, rig->parameter_names);
  EXPECT_LT((read->covariance - rig->covariance).norm(), 1e-12 * rig->covariance.norm());
  EXPECT_LT((read->camera_from_reference[1].translation_mm - right_from_left.translation_mm).norm(), 1e-12 * 100);
  EXPECT_EQ(read->intrinsics[1].Parameters(), rig->intrinsics[1].Parameters());
  std::printf("p4pcal T = (%.4f, %.4f, %.4f) mm, RMS %.4f px; OpenCV T = (%.4f, %.4f, %.4f), RMS %.4f; baseline %.3f +- %.4f mm\n",
              right_from_left.translation_mm(0), right_from_left.translation_mm(1), right_from_left.translation_mm(2),
              rig->rms_px, t.at<double>(0), t.at<double>(1), t.at<double>(2), opencv_rms, rig->Baseline(1),
              rig->BaselineStdDev(1));
}

// A detector may label a checkerboard's corners either way round (a half turn maps the corners onto
// each other, point k onto point 53 - k), and p4pcal's classic detector does so on this set (left02's
// first corner is at the bottom, right02's at the top). The right camera's views of three frames
// relabelled so: the rig is the same, to the solve's convergence (1e-6 mm and deg).
TEST(RigTest, AViewLabelledTheOtherWayRoundIsTheSameRig) {
  StereoSample sample = LoadStereoSample();
  const PlanarTarget target = ParseTargetSpec("checkerboard:9x6:25").value();
  const RigCalibration as_is = CalibrateRig(target, {sample.l, sample.r}).value();
  for (int v : {1, 4, 9}) std::reverse(sample.r.views[v].pixels_px.begin(), sample.r.views[v].pixels_px.end());
  const StatusOr<RigCalibration> turned = CalibrateRig(target, {sample.l, sample.r});
  ASSERT_TRUE(turned.ok()) << turned.status().message();
  EXPECT_NEAR(turned->rms_px, as_is.rms_px, 1e-9);
  EXPECT_LT((turned->camera_from_reference[1].translation_mm - as_is.camera_from_reference[1].translation_mm).norm(), 1e-6);
  EXPECT_LT(Eigen::AngleAxisd(turned->camera_from_reference[1].rotation.transpose() * as_is.camera_from_reference[1].rotation)
                    .angle() * 180 / M_PI, 1e-6);
}

// Monte Carlo of `trials` rigs: for every camera but the reference, each of its pose's six
// parameters (rotation vector, translation) spreads over the trials as the RMS of its reported
// sigma says, and the pose's NEES (e^T C^-1 e, C each trial's own covariance) averages 6.
//   Tolerances from the trials' count M: a sample standard deviation's relative standard error is
// 1 / sqrt(2 (M - 1)), the mean NEES's sqrt(2 * 6 / M) / 6 (chi^2 with 6 degrees of freedom); each
// check allows three of them (at M = 450: 10 % for the spread, 6 % for the NEES).
void ExpectHonest(const testing::RigScene& scene, const std::vector<RigCalibration>& runs) {
  const double m = static_cast<double>(runs.size());
  const double spread_tolerance = 3.0 / std::sqrt(2.0 * (m - 1)), nees_tolerance = 3.0 * std::sqrt(2.0 * 6 / m) / 6;
  for (size_t c = 1; c < scene.cameras.size(); ++c) {
    const Pose& truth = scene.camera_from_reference[c];
    const Eigen::Vector3d truth_rvec = RvecFromRotation(truth.rotation);
    Vector6d sum = Vector6d::Zero(), sum_sq = Vector6d::Zero(), variance = Vector6d::Zero();
    double nees = 0;
    for (const RigCalibration& r : runs) {
      const Pose& p = r.camera_from_reference[c];
      Vector6d e;
      e << RvecFromRotation(p.rotation) - truth_rvec, p.translation_mm - truth.translation_mm;
      sum += e;
      sum_sq += e.cwiseProduct(e);
      const Matrix6d cov = r.PoseCovariance(static_cast<int>(c));
      variance += cov.diagonal();
      nees += e.dot(cov.ldlt().solve(e));
    }
    const Vector6d mean = sum / m, spread = ((sum_sq - m * mean.cwiseProduct(mean)) / (m - 1)).cwiseSqrt();
    const Vector6d reported = (variance / m).cwiseSqrt();
    for (int i = 0; i < 6; ++i) {
      EXPECT_NEAR(spread(i) / reported(i), 1.0, spread_tolerance) << "camera " << c << " parameter " << i;
    }
    EXPECT_NEAR(nees / m / 6, 1.0, nees_tolerance) << "camera " << c;
    std::printf("camera %zu: spread / sigma = %.3f %.3f %.3f %.3f %.3f %.3f, NEES %.3f (of 6)\n", c, spread(0) / reported(0),
                spread(1) / reported(1), spread(2) / reported(2), spread(3) / reported(3), spread(4) / reported(4),
                spread(5) / reported(5), nees / m);
  }
}

// The Monte Carlo's trials: 450 meet the 10 % on a spread at three standard errors
// (ExpectHonest); a sanitized build checks the same with its wider tolerances.
const int kTrials = testing::kSanitized ? 40 : 450;

// testing::TwoCameraScene: two opencv5 cameras, 15 frames, 0.3 px.
TEST(RigTest, TwoCameraCovarianceMatchesMonteCarlo) {
  const testing::RigScene scene = testing::TwoCameraScene();
  ExpectHonest(scene, testing::RigMonteCarlo(scene, kTrials, 0.3, {}, "rig_two"));
}

// Three pinhole cameras in a row, 200 mm apart; the outer two share no frame (12 frames with the
// middle one each): their poses are joined through it.
TEST(RigTest, ThreeCamerasWithoutACommonFrameMatchMonteCarlo) {
  std::mt19937_64 rng = MakeRng("rig_three_scene");
  testing::RigScene scene;
  scene.board = testing::Grid(9, 6, 30);
  Intrinsics pinhole = testing::SyntheticCamera();
  pinhole.distortion = {};
  scene.cameras = {pinhole, pinhole, pinhole};
  scene.camera_from_reference = {Pose{}, testing::CameraAt(200, 0), testing::CameraAt(400, 0)};
  scene.AddFrames(12, 0, {0, 1}, rng);
  scene.AddFrames(12, 2, {1, 2}, rng);
  CalibrateOptions options;
  options.model = CameraModel::kPinhole;
  const std::vector<RigCalibration> runs = testing::RigMonteCarlo(scene, kTrials, 0.3, options, "rig_three");
  EXPECT_EQ(runs[0].shared_frames(0, 2), 0);
  ExpectHonest(scene, runs);
}

// Four kb4 (fisheye model) cameras at the corners of a 200 mm square, the right pair turned 4 deg
// in; frames shared around the square only (0-1, 1-3, 3-2, 2-0; 7 each, 28 in all), so that the
// diagonals 0-3 and 1-2 share none: every pose is joined through the sides.
TEST(RigTest, FourFisheyeCamerasAroundASquareMatchMonteCarlo) {
  std::mt19937_64 rng = MakeRng("rig_four_scene");
  testing::RigScene scene;
  scene.board = testing::Grid(9, 6, 30);
  Intrinsics kb4 = testing::SyntheticCamera();
  kb4.lens = LensModel::kKannalaBrandt;
  kb4.distortion = {};
  kb4.distortion.k1 = 0.05;
  kb4.distortion.k2 = -0.01;
  kb4.distortion.k3 = 0.002;
  kb4.distortion.k4 = -0.0005;
  scene.cameras = {kb4, kb4, kb4, kb4};
  scene.cameras[3].fx_px = scene.cameras[3].fy_px = 990;
  const Pose below = {Eigen::Matrix3d::Identity(), Eigen::Vector3d(0, -200, 0)};
  scene.camera_from_reference = {Pose{}, testing::CameraAt(200, 4), below, testing::Compose(testing::CameraAt(200, 4), below)};
  for (const auto& [host, other] : std::vector<std::pair<int, int>>{{0, 1}, {1, 3}, {3, 2}, {2, 0}}) {
    scene.AddFrames(7, host, {host, other}, rng);
  }
  CalibrateOptions options;
  options.model = CameraModel::kKb4;
  const std::vector<RigCalibration> runs = testing::RigMonteCarlo(scene, kTrials, 0.3, options, "rig_four");
  EXPECT_EQ(runs[0].shared_frames(0, 3), 0);
  EXPECT_EQ(runs[0].shared_frames(1, 2), 0);
  ExpectHonest(scene, runs);
}

// Extrinsics from known intrinsics: each camera first calibrated alone on its own 15 views
// (independent noise per trial), its intrinsics and covariance then a prior for a rig of 6 frames.
// Over the whole procedure's trials the poses' spread matches the prior's sigmas (ExpectHonest's
// tolerances); held exactly instead, the sigmas are conditional: smaller than that spread (by more
// than three standard errors of the spread) and labelled so.
TEST(RigTest, IntrinsicsPriorIsHonestAndHoldingThemIsConditional) {
  std::mt19937_64 rng = MakeRng("rig_prior_scene");
  testing::RigScene scene = testing::TwoCameraScene();
  scene.reference_from_target.resize(6);
  scene.seen_by.resize(6);
  std::vector<testing::Scene> alone(2);
  for (int c = 0; c < 2; ++c) {
    alone[c] = {scene.cameras[c], scene.board, testing::RandomViews(scene.cameras[c], scene.board, 15, 40, 500, 1000, rng)};
  }
  const int trials = kTrials;
  std::vector<RigCalibration> with_prior(trials), held(trials);
  auto work = [&](int first) {
    for (int m = first; m < trials; m += 2) {
      std::mt19937_64 noise = MakeRng("rig_prior", m);
      std::vector<RigCamera> cameras = scene.Noisy(0.3, noise);
      for (int c = 0; c < 2; ++c) {
        const Calibration own = Calibrate(scene.board, 1280, 960, testing::NoisyViews(alone[c], 0.3, noise)).value();
        cameras[c].prior = own.camera;
        cameras[c].prior_covariance = own.covariance;
      }
      with_prior[m] = CalibrateRig(scene.board, cameras).value();
      RigOptions hold;
      hold.hold_intrinsics = true;
      held[m] = CalibrateRig(scene.board, cameras, hold).value();
    }
  };
  std::thread other(work, 1);
  work(0);
  other.join();
  ExpectHonest(scene, with_prior);
  EXPECT_TRUE(held[0].conditional);
  EXPECT_NE(held[0].note.find("conditional"), std::string::npos);
  const Pose& truth = scene.camera_from_reference[1];
  Vector6d sum = Vector6d::Zero(), sum_sq = Vector6d::Zero(), variance = Vector6d::Zero();
  for (const RigCalibration& r : held) {
    Vector6d e;
    e << RvecFromRotation(r.camera_from_reference[1].rotation) - RvecFromRotation(truth.rotation),
        r.camera_from_reference[1].translation_mm - truth.translation_mm;
    sum += e, sum_sq += e.cwiseProduct(e), variance += r.PoseCovariance(1).diagonal();
  }
  const double m = trials;
  const Vector6d spread = ((sum_sq - sum.cwiseProduct(sum) / m) / (m - 1)).cwiseSqrt(), reported = (variance / m).cwiseSqrt();
  std::printf("held: spread / conditional sigma = %.3f %.3f %.3f %.3f %.3f %.3f\n", spread(0) / reported(0),
              spread(1) / reported(1), spread(2) / reported(2), spread(3) / reported(3), spread(4) / reported(4),
              spread(5) / reported(5));
  for (int i = 0; i < 6; ++i) EXPECT_GT(spread(i) / reported(i), 1 + 3 / std::sqrt(2 * (m - 1))) << i;
}

// A name the rig file cannot key (cv::FileStorage: a letter or _ first; no ',' or '+') is refused
// before any work, naming it.
TEST(RigTest, ANameTheRigFileCannotHoldIsRefused) {
  const testing::RigScene scene = testing::TwoCameraScene();
  std::mt19937_64 rng = MakeRng("rig_names");
  for (const char* name : {"1left", "le,ft", "l+ft", ""}) {
    std::vector<RigCamera> cameras = scene.Noisy(0.3, rng);
    cameras[0].name = name;
    const StatusOr<RigCalibration> rig = CalibrateRig(scene.board, cameras);
    ASSERT_FALSE(rig.ok()) << name;
    EXPECT_EQ(rig.status().message().rfind("camera 1: camera name '" + std::string(name) + "': letters, digits", 0), 0u)
        << rig.status().message();
  }
  EXPECT_TRUE(CheckRigCameraName("cam_0-left").ok());
}

// A camera's centre covariance (Jets through -R^T t) against central differences of the centre in
// the pose's six parameters: the same Jacobian to 1e-7 of its scale (h = 1e-6 rad and mm, the
// difference's error O(h^2) relative to a unit-sized second derivative).
TEST(RigTest, CentreCovarianceMatchesFiniteDifferences) {
  RigCalibration rig;
  rig.names = {"a", "b"};
  const Pose b = {Eigen::AngleAxisd(0.4, Eigen::Vector3d(0.3, -1, 0.2).normalized()).toRotationMatrix(), Eigen::Vector3d(-150, 8, 30)};
  rig.camera_from_reference = {Pose{}, b};
  rig.parameter_names = {"b.rx", "b.ry", "b.rz", "b.tx", "b.ty", "b.tz"};
  Eigen::Matrix<double, 6, 6> m = Eigen::Matrix<double, 6, 6>::Random();
  rig.covariance = m * m.transpose() * 1e-4;
  auto centre = [&](const Vector6d& q) {
    const Eigen::Matrix3d r = RotationFromRvec(q.head<3>());
    return Eigen::Vector3d(-r.transpose() * q.tail<3>());
  };
  Vector6d q;
  q << RvecFromRotation(b.rotation), b.translation_mm;
  Eigen::Matrix<double, 3, 6> j;
  const double h = 1e-6;
  for (int k = 0; k < 6; ++k) {
    Vector6d plus = q, minus = q;
    plus(k) += h, minus(k) -= h;
    j.col(k) = (centre(plus) - centre(minus)) / (2 * h);
  }
  const Eigen::Matrix3d expected = j * rig.covariance * j.transpose();
  EXPECT_LT((rig.CentreCovariance(1) - expected).norm(), 1e-7 * expected.norm());
  EXPECT_LT((rig.Centre(1) - centre(q)).norm(), 1e-12);
  EXPECT_EQ(rig.CentreCovariance(0), Eigen::Matrix3d::Zero());
}

// A camera that shares no frame with the others: its pose is undetermined, and the error names it.
TEST(RigTest, ACameraSharingNoFrameIsNamed) {
  std::mt19937_64 rng = MakeRng("rig_disconnected");
  testing::RigScene scene;
  scene.board = testing::Grid(9, 6, 30);
  scene.cameras = {testing::SyntheticCamera(), testing::SyntheticCamera(), testing::SyntheticCamera()};
  scene.camera_from_reference = {Pose{}, testing::CameraAt(200, 0), testing::CameraAt(400, 0)};
  scene.AddFrames(8, 0, {0, 1}, rng);
  scene.AddFrames(8, 2, {2}, rng);
  const StatusOr<RigCalibration> rig = CalibrateRig(scene.board, scene.Noisy(0.3, rng));
  ASSERT_FALSE(rig.ok());
  EXPECT_EQ(rig.status().kind(), StatusKind::kUndetermined);
  EXPECT_NE(rig.status().message().find("camera cam2 shares no frame"), std::string::npos) << rig.status().message();
}

// Per column of `errors` (one row per trial, centred by its mean), its spread over the RMS of the
// reported sigmas whose squares `variance_sum` sums over the trials.
Eigen::VectorXd SpreadOverSigma(const Eigen::MatrixXd& errors, const Eigen::VectorXd& variance_sum) {
  const double m = static_cast<double>(errors.rows());
  const Eigen::MatrixXd centred = errors.rowwise() - errors.colwise().mean();
  return (centred.colwise().squaredNorm().transpose() / (m - 1)).cwiseSqrt().cwiseQuotient((variance_sum / m).cwiseSqrt());
}

// The rig says a splined camera's rotation is not a result: the verdict's warning, the rig file's
// note; and the file holds the knots and their joint covariance, read back.
void ExpectTheRigSaysWhatItDoesNotDetermine(const PlanarTarget& board, const std::vector<RigCamera>& cameras,
                                            const RigCalibration& rig) {
  ASSERT_EQ(rig.intrinsics[1].lens, LensModel::kSplined);
  EXPECT_GE(rig.ParameterIndex("cam1.knot(4,4).du_y"), 0);
  EXPECT_TRUE(rig.RotationAbsorbedByLens(1));
  const RigVerdict verdict = JudgeRig(board, cameras, rig).value();
  const auto pose = std::find_if(verdict.findings.begin(), verdict.findings.end(),
                                 [](const RigFinding& f) { return f.check == "pose_determination"; });
  ASSERT_NE(pose, verdict.findings.end());
  EXPECT_EQ(pose->severity, Severity::kWarning);
  EXPECT_NE(pose->summary.find("splined lens"), std::string::npos) << pose->summary;
  const std::string yaml = RigYaml(rig);
  cv::FileStorage file(yaml, cv::FileStorage::READ | cv::FileStorage::MEMORY | cv::FileStorage::FORMAT_YAML);
  EXPECT_EQ(static_cast<std::string>(file["cam1"]["pose_note"]), RigCalibration::kRotationAbsorbedNote);
  EXPECT_TRUE(file["cam0"]["pose_note"].empty());
  const RigCalibration read = ParseRigFile(yaml, "rig.yaml").value();
  ASSERT_TRUE(read.intrinsics[1].spline);
  EXPECT_EQ(read.intrinsics[1].spline->knots, rig.intrinsics[1].spline->knots);
  EXPECT_LT((read.covariance - rig.covariance).norm(), 1e-12 * rig.covariance.norm());
}

// The triangulation's derivatives by camera 1's knots against central differences, at pixels the
// rig itself projects `point` to (zero residuals, where the first-order sensitivity is the
// solution's exact derivative). The pixel is linear in the knots and the triangulation smooth: the
// central difference's truncation over h = 1e-4 (0.03 px) is below 1e-9 of a column, its rounding
// (1e-12 of the 1000 mm position, the solve's stop, over 2h) 5e-6 mm per unit, against columns of
// hundreds of mm per unit: 1e-6 of the largest column holds both.
void ExpectKnotDerivativesMatchCentralDifferences(const RigCalibration& rig, const Eigen::Vector3d& point) {
  std::vector<RigObservation> consistent;
  for (int c = 0; c < 2; ++c) {
    Eigen::Vector2d px;
    ASSERT_TRUE(PixelFromCamera(rig.intrinsics[c], rig.camera_from_reference[c].Apply(point), &px));
    consistent.push_back({"p", "cam" + std::to_string(c), px});
  }
  const Triangulation at = Triangulate(rig, consistent).value();
  const std::vector<int> columns = rig.CameraParameterColumns(1);
  const Eigen::MatrixXd& sensitivity = at.points[0].calibration_sensitivity;
  int checked = 0;
  for (size_t k = kNumIntrinsicParameters; k < columns.size(); ++k) {
    if (columns[k] < 0 || sensitivity.col(columns[k]).norm() == 0) continue;
    Eigen::Vector3d moved[2];
    for (int side = 0; side < 2; ++side) {
      RigCalibration copy = rig;
      Eigen::VectorXd parameters = CameraParameterVector(copy.intrinsics[1]);
      parameters(k) += side == 0 ? 1e-4 : -1e-4;
      SetCameraParameterVector(parameters, &copy.intrinsics[1]);
      moved[side] = Triangulate(copy, consistent).value().points[0].position_mm;
    }
    EXPECT_LT((sensitivity.col(columns[k]) - (moved[0] - moved[1]) / 2e-4).norm(), 1e-6 * sensitivity.colwise().norm().maxCoeff())
        << rig.parameter_names[columns[k]];
    ++checked;
  }
  EXPECT_EQ(checked, 2 * 16);  // both corrections of the 16 knots of the point's patch
}

// Per trial, the errors of the triangulated points 0-3 (x, y, z) and of the length p4-p5 (300 mm)
// from `exact` pixels, into `errors`; their reported calibration variances summed into `variance_sum`.
void TriangulationErrors(const std::vector<RigCalibration>& runs, const std::vector<Eigen::Vector3d>& points,
                         const std::vector<RigObservation>& exact, Eigen::MatrixXd* errors, Eigen::VectorXd* variance_sum) {
  const int n = 3 * 4 + 1;
  errors->resize(runs.size(), n);
  *variance_sum = Eigen::VectorXd::Zero(n);
  for (size_t t = 0; t < runs.size(); ++t) {
    const Triangulation tri = Triangulate(runs[t], exact).value();
    for (int i = 0; i < 4; ++i) {
      errors->row(t).segment<3>(3 * i) = tri.points[i].position_mm - points[i];
      variance_sum->segment<3>(3 * i) += tri.points[i].calibration_covariance.diagonal();
    }
    const MeasuredLength length = LengthBetween(tri, "p4", "p5").value();
    (*errors)(t, n - 1) = length.length_mm - 300.0;
    (*variance_sum)(n - 1) += length.calibration_sigma_mm * length.calibration_sigma_mm;
  }
}

// Per trial, camera 1's rotation about z, its centre (x, y, z) and the baseline against the truth;
// their reported variances summed.
void PoseErrors(const testing::RigScene& scene, const std::vector<RigCalibration>& runs, Eigen::MatrixXd* errors,
                Eigen::VectorXd* variance_sum) {
  const Pose& truth = scene.camera_from_reference[1];
  const Eigen::Vector3d truth_centre = -truth.rotation.transpose() * truth.translation_mm;
  const double truth_rz = RvecFromRotation(truth.rotation)(2);
  errors->resize(runs.size(), 5);
  *variance_sum = Eigen::VectorXd::Zero(5);
  for (size_t t = 0; t < runs.size(); ++t) {
    const RigCalibration& r = runs[t];
    errors->row(t) << RvecFromRotation(r.camera_from_reference[1].rotation)(2) - truth_rz,
        (r.Centre(1) - truth_centre).transpose(), r.Baseline(1) - truth_centre.norm();
    (*variance_sum)(0) += r.PoseCovariance(1)(2, 2);
    variance_sum->segment<3>(1) += r.CentreCovariance(1).diagonal();
    (*variance_sum)(4) += std::pow(r.BaselineStdDev(1), 2);
  }
}

// A splined right camera (the default grid) in testing::TwoCameraScene, 200 calibrations: the knots
// join the joint covariance, and what the rig measures is honest. For exact pixels of four points
// (0.5 to 2 m) and of a 300 mm length at 1 m, the spread of the triangulated positions and of the
// length over the trials matches the RMS of the calibration part each trial reports, to three
// standard errors of a spread (1 / sqrt(2 (M - 1)) each: 15 % at M = 200); so do the camera's centre
// and the baseline. Its rotation is not a result, and is said so: a splined lens absorbs a rotation
// of its camera into its knots, and the spread of the rotation about the optical axis is more than
// its reported sigma by more than those three standard errors (measured 2.9 times;
// RigCalibration::RotationAbsorbedByLens).
TEST(RigTest, ASplinedCameraTriangulatesHonestly) {
  const testing::RigScene scene = testing::TwoCameraScene();
  const int trials = 200;
  std::vector<RigCalibration> runs(trials);
  std::vector<RigCamera> first;
  auto work = [&](int start) {
    for (int m = start; m < trials; m += 2) {
      std::mt19937_64 rng = MakeRng("rig_splined", m);
      std::vector<RigCamera> cameras = scene.Noisy(0.3, rng);
      cameras[1].options.model = CameraModel::kSplined;
      runs[m] = CalibrateRig(scene.board, cameras).value();
      if (m == 0) first = cameras;
    }
  };
  std::thread other(work, 1);
  work(0);
  other.join();
  ExpectTheRigSaysWhatItDoesNotDetermine(scene.board, first, runs[0]);
  const std::vector<Eigen::Vector3d> points = {{0, 0, 500}, {100, 50, 1000}, {-150, -80, 2000}, {-50, 30, 800},
                                               {-150, 0, 1000}, {150, 0, 1000}};
  ExpectKnotDerivativesMatchCentralDifferences(runs[0], points[1]);
  std::vector<RigObservation> exact;
  for (size_t i = 0; i < points.size(); ++i) {
    for (int c = 0; c < 2; ++c) {
      Eigen::Vector2d px;
      ASSERT_TRUE(PixelFromCamera(scene.cameras[c], scene.camera_from_reference[c].Apply(points[i]), &px));
      exact.push_back({"p" + std::to_string(i), "cam" + std::to_string(c), px});
    }
  }
  const double tolerance = 3.0 / std::sqrt(2.0 * (trials - 1));
  Eigen::MatrixXd errors;
  Eigen::VectorXd variance_sum;
  TriangulationErrors(runs, points, exact, &errors, &variance_sum);
  const Eigen::VectorXd measured = SpreadOverSigma(errors, variance_sum);
  for (int k = 0; k < measured.size(); ++k) {
    const std::string what = k < 12 ? "point " + std::to_string(k / 3) + " axis " + std::to_string(k % 3) : "length";
    EXPECT_NEAR(measured(k), 1.0, tolerance) << what;
    std::printf("%s: spread / calibration sigma %.3f\n", what.c_str(), measured(k));
  }
  // What the rotation does not move is determined: the camera's centre in the reference's frame and
  // the baseline spread as their reported sigmas say (the same tolerance); the rotation does not.
  PoseErrors(scene, runs, &errors, &variance_sum);
  const Eigen::VectorXd pose = SpreadOverSigma(errors, variance_sum);
  for (int k = 1; k < 5; ++k) {
    const std::string what = k < 4 ? "centre axis " + std::to_string(k - 1) : "baseline";
    EXPECT_NEAR(pose(k), 1.0, tolerance) << what;
    std::printf("%s: spread / sigma %.3f\n", what.c_str(), pose(k));
  }
  std::printf("the pose's rz: spread / sigma %.3f\n", pose(0));
  EXPECT_GT(pose(0), 1.0 + tolerance);
}

}  // namespace
}  // namespace p4pcal
