// SPDX-License-Identifier: Apache-2.0
// A Kannala-Brandt (cv::fisheye) camera through Intrinsics (issue 20): the projection primitives,
// pose with its covariance, camera files (OpenCV, ROS, Kalibr), and a start of another lens refused.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>
#include <string>
#include <vector>

#include <Eigen/Geometry>
#include <opencv2/calib3d.hpp>

#include "p4pcal/base/camera.h"
#include "p4pcal/base/lens_models.h"
#include "p4pcal/base/pose.h"
#include "p4pcal/base/target.h"
#include "p4pcal/calibration/calibrate.h"
#include "p4pcal/estimators/covariance.h"
#include "p4pcal/estimators/estimator.h"
#include "p4pcal/formats/camera_file.h"
#include "test_scenes.h"

namespace p4pcal {
namespace {

// The real fisheye set's cv::fisheye::calibrate result (data/fisheye-chessboard-9x6-left/README.md).
Intrinsics Fisheye() {
  Intrinsics c;
  c.lens = LensModel::kKannalaBrandt;
  c.fx_px = 227.438;
  c.fy_px = 226.608;
  c.cx_px = 471.412;
  c.cy_px = 305.757;
  c.width_px = 960;
  c.height_px = 600;
  c.distortion.k1 = 0.02538;
  c.distortion.k2 = -0.02553;
  c.distortion.k3 = 0.02230;
  c.distortion.k4 = -0.00797;
  return c;
}

// PixelFromNormalized is kb4 at (k, 1) (lens_models.h: cv::fisheye's projection there),
// NormalizedFromPixel its inverse, and the Jacobian the derivative (central differences, step
// 1e-6: truncation ~1e-12, rounding ~1e-10 relative).
TEST(FisheyeCamera, PrimitivesAreTheLensModel) {
  const Intrinsics c = Fisheye();
  ASSERT_TRUE(c.Validate().ok());
  const double kb4[kKb4Parameters] = {c.fx_px, c.fy_px, c.cx_px, c.cy_px, 0.02538, -0.02553, 0.02230, -0.00797};
  const cv::Matx33d k_cv(c.fx_px, 0, c.cx_px, 0, c.fy_px, c.cy_px, 0, 0, 1);
  const cv::Vec4d d_cv(kb4[4], kb4[5], kb4[6], kb4[7]);
  for (double deg = 0; deg < 85; deg += 7) {
    const double r = std::tan(deg * kPi / 180);
    const Eigen::Vector2d k(r * std::cos(0.6), r * std::sin(0.6));
    const Eigen::Vector2d pixel = PixelFromNormalized(c, k);
    Eigen::Vector2d expected;
    ASSERT_TRUE(ProjectKb4(kb4, Eigen::Vector3d(k(0), k(1), 1.0), Kb4MaxTheta(kb4), &expected));
    EXPECT_LT((pixel - expected).norm(), 1e-9) << deg;
    std::vector<cv::Point2d> opencv;
    cv::fisheye::projectPoints(std::vector<cv::Point3d>{{k(0), k(1), 1.0}}, opencv, cv::Vec3d::all(0),
                               cv::Vec3d::all(0), k_cv, d_cv);
    EXPECT_LT((pixel - Eigen::Vector2d(opencv[0].x, opencv[0].y)).norm(), 1e-9) << deg;
    const StatusOr<Eigen::Vector2d> back = NormalizedFromPixel(c, pixel);
    ASSERT_TRUE(back.ok()) << back.status().message();
    EXPECT_LT((*back - k).norm(), 1e-10 * (1 + k.norm())) << deg;
    const Eigen::Matrix2d jacobian = PixelFromNormalizedJacobian(c, k);
    for (int axis = 0; axis < 2; ++axis) {
      Eigen::Vector2d h = Eigen::Vector2d::Zero();
      h(axis) = 1e-6;
      const Eigen::Vector2d numeric = (PixelFromNormalized(c, k + h) - PixelFromNormalized(c, k - h)) / 2e-6;
      EXPECT_LT((jacobian.col(axis) - numeric).norm(), 1e-6 * (1 + numeric.norm())) << deg << " " << axis;
    }
  }
  // Zero coefficients are the equidistant lens (r = f theta), not the pinhole.
  Intrinsics equidistant = c;
  equidistant.distortion = {};
  const Eigen::Vector2d at_45 = PixelFromNormalized(equidistant, Eigen::Vector2d(1, 0));
  EXPECT_NEAR(at_45(0), c.cx_px + c.fx_px * kPi / 4, 1e-9);
  Intrinsics tangential = c;
  tangential.distortion.p1 = 1e-3;
  EXPECT_FALSE(tangential.Validate().ok());
}

// The refined pose through camera c recovers `truth` from exact pixels (all inside the image), and
// with 0.3 px noise its reported standard deviations match the spread of 1000 seeded trials (a
// standard deviation's standard error is 1 / sqrt(2000) = 2.2 %: 10 % is 4.5 of them).
void CheckPose(const Intrinsics& c, const PlanarTarget& board, const Pose& truth, double off_axis_deg,
               std::mt19937_64* rng) {
  std::normal_distribution<double> noise(0.0, 0.3);
  const std::vector<Eigen::Vector2d> exact = testing::Pixels(c, truth, board);
  for (const Eigen::Vector2d& p : exact) {
    ASSERT_TRUE(p(0) > 0 && p(1) > 0 && p(0) < c.width_px - 1 && p(1) < c.height_px - 1) << off_axis_deg;
  }
  const PoseEstimate e = EstimatePose(c, board, exact, EstimatorOptionsFor(Estimator::kRefined)).value();
  EXPECT_LT((e.camera_from_target.translation_mm - truth.translation_mm).norm(), 1e-6) << off_axis_deg;
  EXPECT_LT((e.camera_from_target.rotation - truth.rotation).norm(), 1e-9) << off_axis_deg;
  const PoseCovariance reported = ComputePoseCovariance(c, board, exact, truth, 0.3).value();
  Vector6d sum = Vector6d::Zero(), square = Vector6d::Zero();
  const int trials = 1000;
  for (int t = 0; t < trials; ++t) {
    std::vector<Eigen::Vector2d> noisy = exact;
    for (Eigen::Vector2d& p : noisy) p += Eigen::Vector2d(noise(*rng), noise(*rng));
    const PoseEstimate n = EstimatePose(c, board, noisy, EstimatorOptionsFor(Estimator::kRefined)).value();
    Vector6d q;
    q << n.camera_from_target.attitude().Vector(), n.camera_from_target.translation_mm;
    sum += q;
    square += q.cwiseProduct(q);
  }
  const Vector6d mean = sum / trials;
  const Vector6d spread = (square / trials - mean.cwiseProduct(mean)).cwiseSqrt();
  for (int q = 0; q < 6; ++q) {
    EXPECT_NEAR(spread(q), reported.Sigmas()(q), 0.10 * reported.Sigmas()(q)) << off_axis_deg << " quantity " << q;
  }
}

// A board seen 30-65 deg off the axis through the fisheye (CheckPose).
// The same for the equidistant lens (zero coefficients), which a pinhole shortcut would break.
TEST(FisheyeCamera, PoseAndItsCovarianceOffTheAxis) {
  Intrinsics equidistant = Fisheye();
  equidistant.distortion = {};
  const PlanarTarget board = MakeCheckerboardTarget(9, 6, 24.23).value();
  auto rng = testing::MakeRng("FisheyePose");
  for (const Intrinsics& c : {Fisheye(), equidistant})
  for (double off_axis_deg : {30.0, 50.0, 65.0}) {
    const double a = off_axis_deg * kPi / 180;
    const Pose truth = Pose::FromAttitude(Attitude::FromDegrees(10, 20, -15),
                                          Eigen::Vector3d(400 * std::sin(a), 60, 400 * std::cos(a)));
    CheckPose(c, board, truth, off_axis_deg, &rng);
  }
}

// Past the pinhole's reach: a board facing the camera 80 and 100 deg off the axis through the
// equidistant lens (its field is the whole sphere but the back pole). The closed form starts from
// the bearings in a virtual camera looking at the board (estimator.cc); the refined pose recovers
// the truth and its covariance is honest (CheckPose).
TEST(FisheyeCamera, PoseEightyAndHundredDegreesOffTheAxis) {
  Intrinsics c = Fisheye();
  c.distortion = {};
  const PlanarTarget board = MakeCheckerboardTarget(9, 6, 24.23).value();
  auto rng = testing::MakeRng("FisheyePoseWide");
  for (double off_axis_deg : {80.0, 100.0}) {
    const double a = off_axis_deg * kPi / 180;
    const Eigen::Vector3d direction(-std::sin(a), 0.0, std::cos(a));  // to the image's left
    const Eigen::Matrix3d facing =
        Eigen::Quaterniond::FromTwoVectors(Eigen::Vector3d::UnitZ(), direction).toRotationMatrix() *
        Eigen::AngleAxisd(0.35, Eigen::Vector3d(1, 1, 0).normalized()).toRotationMatrix();
    const Pose truth{facing, 400 * direction};
    CheckPose(c, board, truth, off_axis_deg, &rng);
  }
}

// The closed forms' sensitivity is of the estimate they make: through the fisheye, where the
// closed form solves the points' bearings in a virtual pinhole (closed_form_frame.h),
// PoseSensitivity equals central differences of EstimatePose's closed-form quantities, 30 to 100
// deg off the axis. It was the closed form of the camera's own frame on undistorted X / Z: another
// weighting of eq. 8, whose response differs beyond 4 points (its largest error 21 % and 61 % of
// the largest entry at 30 and 65 deg), and which has no X / Z past 90 deg (no sensitivity at 100, an error).
// Exact pixels, step h = 1e-3 px: truncation h^2 / 6 q''' is about 1e-7 of an entry, rounding
// 1e-16 |q| / h about 1e-10 mm; 1e-5 of the largest entry is above both by 100 times.
TEST(FisheyeCamera, ClosedFormSensitivityIsOfTheEstimate) {
  Intrinsics equidistant = Fisheye();
  equidistant.distortion = {};
  const PlanarTarget board = MakeCheckerboardTarget(9, 6, 24.23).value();
  for (Estimator estimator : {Estimator::kClosedForm, Estimator::kPaper})
  for (double off_axis_deg : {30.0, 65.0, 100.0}) {
    const Intrinsics& c = off_axis_deg > 90 ? equidistant : Fisheye();
    const double a = off_axis_deg * kPi / 180;
    const Eigen::Vector3d direction(-std::sin(a), 0.0, std::cos(a));
    const Eigen::Matrix3d facing =
        Eigen::Quaterniond::FromTwoVectors(Eigen::Vector3d::UnitZ(), direction).toRotationMatrix() *
        Eigen::AngleAxisd(0.35, Eigen::Vector3d(1, 1, 0).normalized()).toRotationMatrix();
    const std::vector<Eigen::Vector2d> exact = testing::Pixels(c, {facing, 400 * direction}, board);
    const EstimatorOptions options = EstimatorOptionsFor(estimator);
    const Matrix6Xd s = PoseSensitivity(estimator, c, board, exact).value();
    const double h = 1e-3;
    double worst = 0;
    for (int k = 0; k < 2 * board.size(); ++k) {
      std::vector<Eigen::Vector2d> plus = exact, minus = exact;
      plus[k / 2](k % 2) += h;
      minus[k / 2](k % 2) -= h;
      const Vector6d d = (EstimatePose(c, board, plus, options).value().Quantities() -
                          EstimatePose(c, board, minus, options).value().Quantities()) / (2 * h);
      worst = std::max(worst, (d - s.col(k)).cwiseAbs().maxCoeff());
    }
    EXPECT_LT(worst, 1e-5 * s.cwiseAbs().maxCoeff()) << EstimatorName(estimator) << " " << off_axis_deg << " deg";
  }
}

// Camera files say the lens: OpenCV's YAML with `model: kb4` and cv::fisheye's four coefficients,
// ROS camera_info with `distortion_model: equidistant`; both read back as the same camera.
TEST(FisheyeCamera, CameraFilesCarryTheLens) {
  const Intrinsics c = Fisheye();
  const std::string opencv = OpenCvCameraYaml(c);
  EXPECT_NE(opencv.find("model: kb4"), std::string::npos) << opencv;
  const std::string ros = RosCameraInfoYaml(c, "fisheye").value();
  EXPECT_NE(ros.find("distortion_model: equidistant"), std::string::npos) << ros;
  for (const auto& [text, name] : {std::pair{opencv, "opencv.yaml"}, std::pair{ros, "ros.yaml"}}) {
    const StatusOr<Intrinsics> back = ParseCameraFile(text, name);
    ASSERT_TRUE(back.ok()) << name << ": " << back.status().message();
    EXPECT_EQ(back->lens, LensModel::kKannalaBrandt) << name;
    EXPECT_EQ(back->Parameters(), c.Parameters()) << name;
  }
  const std::string bad = "%YAML:1.0\n---\nimage_width: 960\nimage_height: 600\ncamera_matrix: !!opencv-matrix\n"
                          "   rows: 3\n   cols: 3\n   dt: d\n   data: [ 227., 0., 471., 0., 226., 305., 0., 0., 1. ]\n"
                          "distortion_coefficients: !!opencv-matrix\n   rows: 1\n   cols: 5\n   dt: d\n"
                          "   data: [ 0.1, 0., 0., 0., 0. ]\nmodel: kb4\n";
  const StatusOr<Intrinsics> refused = ParseCameraFile(bad, "five.yaml");
  ASSERT_FALSE(refused.ok());
  EXPECT_NE(refused.status().message().find("five.yaml: distortion_coefficients: a kb4"), std::string::npos)
      << refused.status().message();
}

// Kalibr's camchain and OpenCV's YAML carry every lens both read: kb4 as Kalibr's pinhole +
// equidistant, the double sphere as Kalibr's ds (intrinsics [xi, alpha, fu, fv, pu, pv]) and as
// OpenCV YAML with `model: ds`; each reads back as the same camera. A camchain as Kalibr writes
// it (with T_cam_imu, rostopic, cam1) is read as its cam0.
TEST(FisheyeCamera, KalibrCamchainAndDoubleSphereFiles) {
  Intrinsics ds;
  ds.lens = LensModel::kDoubleSphere;
  ds.fx_px = 156.5;
  ds.fy_px = 156.2;
  ds.cx_px = 471.0;
  ds.cy_px = 305.2;
  ds.width_px = 960;
  ds.height_px = 600;
  ds.distortion.xi = -0.21;
  ds.distortion.alpha = 0.56;
  const std::string opencv_ds = OpenCvCameraYaml(ds);
  EXPECT_NE(opencv_ds.find("model: ds"), std::string::npos) << opencv_ds;
  for (const Intrinsics& c : {Fisheye(), ds}) {
    const StatusOr<std::string> kalibr = KalibrCamchainYaml(c);
    ASSERT_TRUE(kalibr.ok()) << kalibr.status().message();
    for (const auto& [text, name] : {std::pair{*kalibr, "camchain.yaml"}, std::pair{OpenCvCameraYaml(c), "opencv.yaml"}}) {
      const StatusOr<Intrinsics> back = ParseCameraFile(text, name);
      ASSERT_TRUE(back.ok()) << name << ": " << back.status().message() << "\n" << text;
      EXPECT_EQ(back->lens, c.lens) << name;
      EXPECT_EQ(back->Parameters(), c.Parameters()) << name;
    }
  }
  EXPECT_NE(KalibrCamchainYaml(ds).value().find("camera_model: ds"), std::string::npos);
  EXPECT_NE(KalibrCamchainYaml(Fisheye()).value().find("distortion_model: equidistant"), std::string::npos);
  EXPECT_FALSE(RosCameraInfoYaml(ds, "ds").ok());
  const std::string written_by_kalibr =
      "cam0:\n  T_cam_imu:\n  - [1, 0, 0, 0]\n  - [0, 1, 0, 0]\n  - [0, 0, 1, 0]\n  - [0, 0, 0, 1]\n"
      "  cam_overlaps: [1]\n  camera_model: ds\n  distortion_coeffs: []\n  distortion_model: none\n"
      "  intrinsics: [-0.2, 0.57, 158.1, 158.0, 254.9, 256.7]\n  resolution: [512, 512]\n  rostopic: /cam0/image_raw\n"
      "cam1:\n  camera_model: pinhole\n  intrinsics: [190.9, 190.9, 254.9, 256.9]\n  distortion_model: equidistant\n"
      "  distortion_coeffs: [0.0034, 0.0007, -0.0020, 0.0002]\n  resolution: [512, 512]\n";
  const StatusOr<Intrinsics> tum = ParseCameraFile(written_by_kalibr, "camchain-tumvi.yaml");
  ASSERT_TRUE(tum.ok()) << tum.status().message();
  EXPECT_EQ(tum->lens, LensModel::kDoubleSphere);
  EXPECT_EQ(tum->distortion.alpha, 0.57);
  EXPECT_EQ(tum->fx_px, 158.1);
  EXPECT_EQ(tum->width_px, 512);
  // Errors name the file and the key.
  const StatusOr<Intrinsics> omni = ParseCameraFile("cam0:\n  camera_model: omni\n  intrinsics: [1, 2, 3, 4, 5]\n", "o.yaml");
  ASSERT_FALSE(omni.ok());
  EXPECT_NE(omni.status().message().find("o.yaml: cam0.camera_model: 'omni' is not supported"), std::string::npos)
      << omni.status().message();
  const StatusOr<Intrinsics> short_ds = ParseCameraFile("cam0:\n  camera_model: ds\n  intrinsics: [1, 2, 3]\n", "d.yaml");
  ASSERT_FALSE(short_ds.ok());
  EXPECT_NE(short_ds.status().message().find("d.yaml: cam0.intrinsics: must be a list of 6 numbers"), std::string::npos)
      << short_ds.status().message();
  Intrinsics k3 = Fisheye();
  k3.lens = LensModel::kBrownConrady;
  EXPECT_FALSE(KalibrCamchainYaml(k3).ok());  // k3 = 0.0223: Kalibr's radtan has none
  EXPECT_FALSE(BasaltCalibrationJson(k3).ok());  // Basalt has no Brown-Conrady model
}

// Basalt's calibration JSON: written for both fisheye lenses and read back; a file as Basalt's
// TUM-VI calibration has it (two ds cameras, IMU keys) read as its first camera.
TEST(FisheyeCamera, BasaltCalibrationFiles) {
  Intrinsics ds = Fisheye();
  ds.lens = LensModel::kDoubleSphere;
  ds.distortion = {};
  ds.distortion.xi = -0.17;
  ds.distortion.alpha = 0.59;
  for (const Intrinsics& c : {Fisheye(), ds}) {
    const StatusOr<std::string> json = BasaltCalibrationJson(c);
    ASSERT_TRUE(json.ok()) << json.status().message();
    const StatusOr<Intrinsics> back = ParseCameraFile(*json, "calibration.json");
    ASSERT_TRUE(back.ok()) << back.status().message() << "\n" << *json;
    EXPECT_EQ(back->lens, c.lens);
    EXPECT_EQ(back->Parameters(), c.Parameters());
  }
  const std::string tum =
      "{\n  \"value0\": {\n    \"T_imu_cam\": [{\"px\": 0.045, \"py\": -0.071, \"pz\": -0.046, \"qx\": -0.013, "
      "\"qy\": -0.694, \"qz\": 0.719, \"qw\": 0.007}],\n    \"intrinsics\": [{\"camera_type\": \"ds\", \"intrinsics\": "
      "{\"fx\": 158.28, \"fy\": 158.27, \"cx\": 254.96, \"cy\": 256.88, \"xi\": -0.172, \"alpha\": 0.593}}, "
      "{\"camera_type\": \"ds\", \"intrinsics\": {\"fx\": 157.91, \"fy\": 157.89, \"cx\": 252.56, \"cy\": 255.02, "
      "\"xi\": -0.171, \"alpha\": 0.592}}],\n    \"resolution\": [[512, 512], [512, 512]],\n    "
      "\"imu_update_rate\": 200.0\n  }\n}\n";
  const StatusOr<Intrinsics> c = ParseCameraFile(tum, "basalt.json");
  ASSERT_TRUE(c.ok()) << c.status().message();
  EXPECT_EQ(c->lens, LensModel::kDoubleSphere);
  EXPECT_EQ(c->distortion.xi, -0.172);
  EXPECT_EQ(c->fx_px, 158.28);
  EXPECT_EQ(c->height_px, 512);
  std::string eucm = tum;
  eucm.replace(eucm.find("\"ds\""), 4, "\"eucm\"");
  const StatusOr<Intrinsics> refused = ParseCameraFile(eucm, "e.json");
  ASSERT_FALSE(refused.ok());
  EXPECT_NE(refused.status().message().find("e.json: value0.intrinsics[0].camera_type: 'eucm' is not supported"),
            std::string::npos)
      << refused.status().message();
}

// The initial camera of a calibration is of the model's lens.
TEST(FisheyeCamera, CalibrationRefusesAStartOfAnotherLens) {
  CalibrateOptions options;
  options.initial = Fisheye();
  const PlanarTarget board = MakeCheckerboardTarget(9, 6, 24.23).value();
  std::vector<CalibrationView> views(3, CalibrationView{"v", testing::Pixels(Fisheye(), testing::SeedPose(0, 0, 0), board), {}, DetectionStatus::kOk, ""});
  const StatusOr<Calibration> c = Calibrate(board, 960, 600, views, options);
  ASSERT_FALSE(c.ok());
  EXPECT_NE(c.status().message().find("the initial camera is a kannala_brandt lens: the opencv5 model is a "
                                      "brown_conrady lens"),
            std::string::npos)
      << c.status().message();
}

}  // namespace
}  // namespace p4pcal
