// SPDX-License-Identifier: Apache-2.0
#include "p4pcal/formats/camera_file.h"

#include <gtest/gtest.h>
#include <opencv2/calib3d.hpp>
#include <opencv2/core.hpp>

#include "p4pcal/base/attitude.h"
#include "p4pcal/base/camera.h"
#include "p4pcal/base/io.h"
#include "p4pcal/base/target.h"
#include "p4pcal/calibration/calibrate.h"
#include "p4pcal/formats/calibration_views.h"
#include "p4pcal/formats/target_spec.h"
#include "p4pcal/vision/image_pose.h"
#include "test_cli.h"
#include "test_scenes.h"

namespace p4pcal {
namespace {

Intrinsics Sample() { return testing::DistortedCamera(); }

void ExpectSame(const Intrinsics& a, const Intrinsics& b) {
  EXPECT_EQ(a.fx_px, b.fx_px);
  EXPECT_EQ(a.fy_px, b.fy_px);
  EXPECT_EQ(a.cx_px, b.cx_px);
  EXPECT_EQ(a.cy_px, b.cy_px);
  EXPECT_EQ(a.width_px, b.width_px);
  EXPECT_EQ(a.height_px, b.height_px);
  EXPECT_EQ(a.distortion.k1, b.distortion.k1);
  EXPECT_EQ(a.distortion.k3, b.distortion.k3);
  EXPECT_EQ(a.distortion.p2, b.distortion.p2);
}

// What OpenCV's own FileStorage writes, p4pcal reads; what p4pcal writes, OpenCV reads.
TEST(CameraFile, OpenCvFileStorageBothWays) {
  const Intrinsics c = Sample();
  cv::FileStorage out(".yaml", cv::FileStorage::WRITE | cv::FileStorage::MEMORY);
  out << "image_width" << c.width_px << "image_height" << c.height_px;
  out << "camera_matrix" << cv::Mat(cv::Matx33d(c.fx_px, 0, c.cx_px, 0, c.fy_px, c.cy_px, 0, 0, 1));
  out << "distortion_coefficients"
      << cv::Mat(cv::Matx<double, 5, 1>(c.distortion.k1, c.distortion.k2, c.distortion.p1, c.distortion.p2, c.distortion.k3));
  const std::string written_by_opencv = out.releaseAndGetString();
  ExpectSame(ParseCameraFile(written_by_opencv, "opencv.yaml").value(), c);

  cv::FileStorage in(OpenCvCameraYaml(c), cv::FileStorage::READ | cv::FileStorage::MEMORY);
  ASSERT_TRUE(in.isOpened());
  cv::Mat k, d;
  in["camera_matrix"] >> k;
  in["distortion_coefficients"] >> d;
  EXPECT_EQ(k.at<double>(0, 0), c.fx_px);
  EXPECT_EQ(k.at<double>(1, 2), c.cy_px);
  EXPECT_EQ(d.at<double>(4), c.distortion.k3);
  EXPECT_EQ(static_cast<int>(in["image_width"]), c.width_px);
  ExpectSame(ParseCameraFile(OpenCvCameraYaml(c), "p4pcal.yaml").value(), c);
}

TEST(CameraFile, RosCameraInfoAndOwnFormat) {
  const std::string ros = R"(image_width: 640
image_height: 480
camera_name: narrow_stereo
camera_matrix:
  rows: 3
  cols: 3
  data: [531.9, 0, 342.0, 0, 531.8, 233.1, 0, 0, 1]
distortion_model: plumb_bob
distortion_coefficients:
  rows: 1
  cols: 5
  data: [-0.31, 0.16, 0.0009, 0.0004, -0.024]
rectification_matrix: {rows: 3, cols: 3, data: [1, 0, 0, 0, 1, 0, 0, 0, 1]}
)";
  const Intrinsics r = ParseCameraFile(ros, "ros.yaml").value();
  EXPECT_EQ(r.fx_px, 531.9);
  EXPECT_EQ(r.cy_px, 233.1);
  EXPECT_EQ(r.distortion.k3, -0.024);
  EXPECT_EQ(r.height_px, 480);
  const std::string own = "camera: {fx_px: 531.9, fy_px: 531.8, principal_point_px: [342, 233.1], "
                          "resolution_px: [640, 480], distortion: [-0.31, 0.16, 0, 0, 0]}\n";
  const Intrinsics o = ParseCameraFile(own, "own.yaml").value();
  EXPECT_EQ(o.fy_px, 531.8);
  EXPECT_EQ(o.distortion.k2, 0.16);
}

TEST(CameraFile, ErrorsNameFileAndKey) {
  const Intrinsics c = Sample();
  std::string missing = OpenCvCameraYaml(c);
  missing.erase(missing.find("image_height"), missing.find("camera_matrix") - missing.find("image_height"));
  const std::pair<std::string, std::string> cases[] = {
      {missing, "cam.yaml: image_height: missing"},
      {"image_width: 640\nimage_height: 480\n", "not a camera file"},
      {"camera_matrix: {data: [1, 0, 0, 0, 1, 0, 0, 0]}\n", "camera_matrix.data: must be a list of 9"},
      {"image_width: 640\nimage_height: 480\ncamera_matrix: {data: [500, 0, 320, 0, 500, 240, 0, 0, 1]}\n"
       "distortion_coefficients: {data: [0, 0, 0, 0, 0, 0.1, 0, 0, 0.2, 0, 0, 0]}\n",
       "coefficient 9 is not zero"},
      {"image_width: 640\nimage_height: 480\ncamera_matrix: {data: [500, 3, 320, 0, 500, 240, 0, 0, 1]}\n",
       "skew"},
      {"image_width: 640\nimage_height: 480\ncamera_matrix: {data: [-5, 0, 320, 0, 500, 240, 0, 0, 1]}\n", "fx"},
      {"%YAML:1.0\n---\nimage_width: [", "cam.yaml"},
      // Kalibr and Basalt files with keys missing (an absent key's node once threw "invalid node").
      {"cam0:\n  camera_model: ds\n", "cam.yaml: cam0.intrinsics: missing"},
      {"cam0:\n  camera_model: pinhole\n  intrinsics: [1, 1, 0, 0]\n", "cam.yaml: cam0.resolution: missing"},
      {"{\"value0\": {\"intrinsics\": []}}", "cam.yaml: value0.intrinsics: holds no camera"},
      {"{\"value0\": {\"intrinsics\": [{\"camera_type\": \"kb4\"}]}}", "cam.yaml: value0.intrinsics[0].intrinsics: must be a map"},
      {"{\"value0\": {\"intrinsics\": [{\"camera_type\": \"ds\", \"intrinsics\": {\"fx\": 1}}]}}",
       "cam.yaml: value0.intrinsics[0].intrinsics.fy: missing"},
      {"{\"value0\": {\"intrinsics\": [{\"camera_type\": \"pinhole\", \"intrinsics\": {\"fx\": 100, \"fy\": 100, "
       "\"cx\": 1, \"cy\": 1}}]}}",
       "cam.yaml: value0.resolution: missing"},
  };
  for (const auto& [text, expected] : cases) {
    const StatusOr<Intrinsics> r = ParseCameraFile(text, "cam.yaml");
    ASSERT_FALSE(r.ok()) << expected;
    EXPECT_NE(r.status().message().find(expected), std::string::npos) << r.status().message();
    EXPECT_EQ(r.status().message().find('\n'), std::string::npos);
  }
  EXPECT_FALSE(LoadCameraFile("/nonexistent/cam.yaml").ok());
}

TEST(CameraFile, SaveIsAtomicAndReadable) {
  const std::string dir = p4pcal::testing::TempDir("camera_file").string();
  ASSERT_TRUE(SaveCameraFile(dir + "/cam.yaml", Sample()).ok());
  ExpectSame(LoadCameraFile(dir + "/cam.yaml").value(), Sample());
  Intrinsics bad = Sample();
  bad.fx_px = 0;
  EXPECT_FALSE(SaveCameraFile(dir + "/bad.yaml", bad).ok());
}

TEST(TargetSpec, StringsAndFiles) {
  const PlanarTarget c = ParseTargetSpec("checkerboard:9x6:25").value();
  EXPECT_EQ(c.type, TargetType::kCheckerboard);
  EXPECT_EQ(c.size(), 54);
  EXPECT_EQ(c.points_mm[10], Eigen::Vector2d(25, 25));
  EXPECT_EQ(ParseTargetSpec("acircles:4x11:20").value().points_mm[4], Eigen::Vector2d(20, 20));
  EXPECT_EQ(ParseTargetSpec("circles:4x4:10").value().size(), 16);
  const PlanarTarget s = ParseTargetSpec("square:450:30").value();
  EXPECT_EQ(s.points_mm[2], Eigen::Vector2d(225, 225));
  EXPECT_EQ(s.marker_diameter_mm, 30);
  for (const char* bad : {"checkerboard:9x6", "checkerboard:9y6:25", "checkerboard:1x6:25",
                          "square:-3", "circles:4x4:abc", "hexagon:3", ""}) {
    EXPECT_FALSE(ParseTargetSpec(bad).ok()) << bad;
  }
  const std::string dir = p4pcal::testing::TempDir("target_spec").string();
  ASSERT_TRUE(WriteFileAtomically(dir + "/t.yaml", "target: {type: points, points_mm: [[0,0],[1,0],[1,1],[0,1]]}\n").ok());
  EXPECT_EQ(ParseTargetSpec(dir + "/t.yaml").value().size(), 4);
  ASSERT_TRUE(WriteFileAtomically(dir + "/bad.yaml", "target: {type: square}\n").ok());
  const StatusOr<PlanarTarget> bad = ParseTargetSpec(dir + "/bad.yaml");
  ASSERT_FALSE(bad.ok());
  EXPECT_NE(bad.status().message().find("target.side_mm: missing"), std::string::npos);
}

}  // namespace
}  // namespace p4pcal

namespace p4pcal {
namespace {

// OpenCV's rational model (8 coefficients) through every format, and the ROS layout.
TEST(CameraFile, RationalModelRoundTrips) {
  Intrinsics c;
  c.fx_px = 800.5;
  c.fy_px = 801.25;
  c.cx_px = 640.1;
  c.cy_px = 359.7;
  c.width_px = 1280;
  c.height_px = 720;
  c.distortion = {0.1, 0.01, 0.0003, -0.0002, 0.002, 0.5, 0.02, 0.001};
  for (const std::string& text : {OpenCvCameraYaml(c), RosCameraInfoYaml(c, "wide").value()}) {
    const Intrinsics back = ParseCameraFile(text, "cam.yaml").value();
    EXPECT_EQ(back.Parameters(), c.Parameters()) << text;
    EXPECT_EQ(back.width_px, 1280);
  }
  EXPECT_NE(RosCameraInfoYaml(c, "wide").value().find("rational_polynomial"), std::string::npos);
  cv::FileStorage fs(OpenCvCameraYaml(c), cv::FileStorage::READ | cv::FileStorage::MEMORY);
  cv::Mat d;
  fs["distortion_coefficients"] >> d;
  EXPECT_EQ(d.total(), 8u);
  // The rational model projects as OpenCV does.
  std::vector<cv::Point3d> object = {{0.3, -0.2, 1.0}, {-0.9, 0.5, 1.0}};
  std::vector<cv::Point2d> opencv;
  const cv::Matx33d k(c.fx_px, 0, c.cx_px, 0, c.fy_px, c.cy_px, 0, 0, 1);
  cv::projectPoints(object, cv::Vec3d(0, 0, 0), cv::Vec3d(0, 0, 0), k, d, opencv);
  for (size_t i = 0; i < object.size(); ++i) {
    const Eigen::Vector2d p = PixelFromNormalized(c, Eigen::Vector2d(object[i].x, object[i].y));
    EXPECT_NEAR(p(0), opencv[i].x, 1e-9);
    EXPECT_NEAR(p(1), opencv[i].y, 1e-9);
  }
}

// Issue 30: an opencv8 calibration of either real pinhole set was written with its 12 x 12
// covariance asymmetric by 1.3e-8 of its largest entry, and every reader refused the file
// ("intrinsics_covariance: must be symmetric"). Every model x board warp through every writer
// (p4pcal's OpenCV file with its calibration record, ROS, Kalibr, Basalt, where the model is
// theirs) and back through the one reader every command and Python use: the same parameters, the
// same size, and the covariance symmetric and equal to the calibration's.
struct RoundTripSet {
  std::string dir, spec;
  std::vector<CameraModel> models;
};

TEST(CameraFile, EveryModelAndWarpRoundTripsThroughEveryWriter) {
  const std::vector<RoundTripSet> sets = {
      {"opencv-chessboard-9x6-left", "checkerboard:9x6:25",
       {CameraModel::kPinhole, CameraModel::kOpenCv4, CameraModel::kOpenCv5, CameraModel::kOpenCv8}},
      {"circles-asym-4x11-left", "acircles:4x11:20", {CameraModel::kOpenCv8}},
      {"fisheye-chessboard-9x6-left", "checkerboard:9x6:24.23", {CameraModel::kKb4, CameraModel::kDs}}};
  for (const RoundTripSet& set : sets) {
    const PlanarTarget board = ParseTargetSpec(set.spec).value();
    const std::vector<std::string> files =
        ExpandImagePaths({std::string(P4PCAL_SOURCE_DIR) + "/data/" + set.dir}).value();
    CalibrationInput input = CalibrationViewsFromImages(files, board, DetectOptions(), 2).value();
    std::vector<CalibrationView> views;
    for (CalibrationView& v : input.views) {
      if (v.status == DetectionStatus::kOk) views.push_back(std::move(v));
    }
    for (CameraModel model : set.models) {
      for (bool warp : {false, true}) {
        const std::string label = set.dir + " " + CameraModelName(model) + (warp ? " --board-warp" : "");
        CalibrateOptions options;
        options.model = model;
        options.board_warp = warp;
        options.uncertainty_grid_cols = 8;  // the grids are not written: the smallest the options take
        options.uncertainty_grid_rows = 6;
        const Calibration c = Calibrate(board, input.width_px, input.height_px, views, options).value();
        const CameraCalibrationInfo info = c.Info();
        std::vector<std::pair<std::string, std::string>> texts = {{"opencv", OpenCvCameraYaml(c.camera, &info)}};
        for (auto [name, text] : {std::pair{"ros", RosCameraInfoYaml(c.camera, "cam")},
                                  std::pair{"kalibr", KalibrCamchainYaml(c.camera)},
                                  std::pair{"basalt", BasaltCalibrationJson(c.camera)}}) {
          if (text.ok()) texts.emplace_back(name, *text);
        }
        for (const auto& [writer, text] : texts) {
          const StatusOr<CameraFile> back = ParseCameraFileWithCalibration(text, writer + ".yaml");
          ASSERT_TRUE(back.ok()) << label << " through " << writer << ": " << back.status().message();
          EXPECT_EQ(back->camera.lens, c.camera.lens) << label << " " << writer;
          EXPECT_EQ(back->camera.width_px, c.camera.width_px);
          EXPECT_EQ(back->camera.height_px, c.camera.height_px);
          // Every writer prints doubles to 16 or more significant digits: 1e-15 of each value.
          const IntrinsicParameters p = c.camera.Parameters(), q = back->camera.Parameters();
          for (int k = 0; k < kNumIntrinsicParameters; ++k) {
            EXPECT_NEAR(q[k], p[k], 1e-15 * std::max(1.0, std::abs(p[k]))) << label << " " << writer << " parameter " << k;
          }
          if (writer != "opencv") continue;  // only p4pcal's file carries the covariance
          ASSERT_TRUE(back->calibration.has_value()) << label;
          const Eigen::MatrixXd& read = back->calibration->intrinsics_covariance;
          EXPECT_EQ(read, read.transpose()) << label;
          const double scale = info.intrinsics_covariance.cwiseAbs().maxCoeff();
          EXPECT_LE((read - info.intrinsics_covariance).cwiseAbs().maxCoeff(), 1e-15 * scale) << label;
        }
      }
    }
  }
}

// A caller's covariance that carries rounding (as a general inverse leaves it) is written
// symmetric; one asymmetric beyond rounding is still refused, naming the key.
TEST(CameraFile, CovarianceRoundingIsSymmetrisedAndAWrongEntryRefused) {
  CameraCalibrationInfo info;
  info.model = "opencv5";
  info.intrinsics_names = {"fx", "fy"};
  info.intrinsics_covariance.resize(2, 2);
  info.intrinsics_covariance << 4.0, 1.0, 1.0 + 4e-8, 9.0;
  const std::string text = OpenCvCameraYaml(Sample(), &info);
  const CameraFile back = ParseCameraFileWithCalibration(text, "rounded.yaml").value();
  EXPECT_EQ(back.calibration->intrinsics_covariance(0, 1), back.calibration->intrinsics_covariance(1, 0));
  EXPECT_DOUBLE_EQ(back.calibration->intrinsics_covariance(0, 1), 1.0 + 2e-8);
  // Written by another tool with rounding (1e-8 of the largest entry): read, and symmetrised.
  std::string rounded = text;
  const size_t at = rounded.find("1.0000000199999999e+00");
  ASSERT_NE(at, std::string::npos) << text;
  rounded.replace(at, 22, "1.0000000900000000e+00");
  const CameraFile read = ParseCameraFileWithCalibration(rounded, "other.yaml").value();
  EXPECT_EQ(read.calibration->intrinsics_covariance(0, 1), read.calibration->intrinsics_covariance(1, 0));
  // An entry that is wrong (1.5 for 1.0): not a covariance.
  std::string wrong = text;
  wrong.replace(wrong.find("1.0000000199999999e+00"), 22, "1.5000000000000000e+00");
  const Status s = ParseCameraFileWithCalibration(wrong, "wrong.yaml").status();
  EXPECT_NE(s.message().find("wrong.yaml: intrinsics_covariance: must be symmetric"), std::string::npos) << s.message();
}

// mrcal's .cameramodel, as mrcal 2.2's cameramodel.write wrote it (a note, a valid-intrinsics
// region, extrinsics), with an optimization_inputs bytes literal of the base85 characters that are
// punctuation elsewhere ({}[]#,: and quotes escaped).
constexpr const char* kMrcalOpenCv5 = R"(# a note
# of two lines
{
    'lensmodel':  'LENSMODEL_OPENCV5',

    # intrinsics are fx,fy,cx,cy,distortion0,distortion1,....
    'intrinsics': [ 536.07, 536.02, 342.37, 235.54, -0.2651, -0.0467, 0.00183, -0.00031, 0.2523,],

    'valid_intrinsics_region': [
    [ 10, 10 ],
    [ 630, 10 ],
    [ 630, 470 ],
    [ 10, 470 ],
    [ 10, 10 ],
],

    # extrinsics are rt_fromref
    'extrinsics': [ 0.01, -0.02, 0.03, 10, -20, 5,],

    'imagersize': [ 640, 480,],

    'icam_intrinsics': 0,

    'optimization_inputs': b'00Db_TU{e8IsgHCeOp~4EII%I#,:[]}\'"dwpA7BP==',

}
)";

TEST(CameraFile, MrcalCameramodelsReadAndWrite) {
  const CameraFile file = ParseCameraFileWithCalibration(kMrcalOpenCv5, "o5.cameramodel").value();
  const IntrinsicParameters p = file.camera.Parameters();
  const IntrinsicParameters expected = {536.07, 536.02, 342.37, 235.54, -0.2651, -0.0467, 0.00183, -0.00031, 0.2523, 0, 0, 0};
  EXPECT_EQ(p, expected);
  EXPECT_EQ(file.camera.width_px, 640);
  EXPECT_EQ(file.camera.height_px, 480);
  EXPECT_FALSE(file.calibration.has_value());
  ASSERT_TRUE(file.camera_from_reference.has_value());
  EXPECT_NEAR((RvecFromRotation(file.camera_from_reference->rotation) - Eigen::Vector3d(0.01, -0.02, 0.03)).norm(), 0, 1e-15);
  EXPECT_EQ(file.camera_from_reference->translation_mm, Eigen::Vector3d(10, -20, 5));

  // Written and read back exactly (17 digits), with the leanest model that holds the coefficients.
  Intrinsics camera = Sample();
  for (const char* lens : {"LENSMODEL_PINHOLE", "LENSMODEL_OPENCV4", "LENSMODEL_OPENCV5", "LENSMODEL_OPENCV8"}) {
    const std::string name = lens;
    Distortion& d = camera.distortion;
    d = {-0.2651, 0.0467, 0.00183, -0.00031, 0.2523, 0.01, -0.002, 0.0003};
    if (name != "LENSMODEL_OPENCV8") d.k4 = d.k5 = d.k6 = 0;
    if (name == "LENSMODEL_OPENCV4" || name == "LENSMODEL_PINHOLE") d.k3 = 0;
    if (name == "LENSMODEL_PINHOLE") d = {};
    const std::string text = MrcalCameramodelText(camera).value();
    EXPECT_NE(text.find("'lensmodel':  '" + name + "'"), std::string::npos) << text;
    const CameraFile back = ParseCameraFileWithCalibration(text, "p4pcal.cameramodel").value();
    ExpectSame(back.camera, camera);
    EXPECT_FALSE(back.camera_from_reference.has_value());
  }
  Intrinsics fisheye = Sample();
  fisheye.lens = LensModel::kKannalaBrandt;
  EXPECT_NE(MrcalCameramodelText(fisheye).status().message().find("mrcal has no kannala_brandt model"), std::string::npos);
}

// Bad mrcal files: one line naming the file, its line or key.
TEST(CameraFile, BadMrcalCameramodelsNameTheLineOrKey) {
  const std::string ok = kMrcalOpenCv5;
  auto error = [](const std::string& text) { return ParseCameraFile(text, "m.cameramodel").status().message(); };
  auto replace = [&](const std::string& from, const std::string& to) {
    std::string t = ok;
    t.replace(t.find(from), from.size(), to);
    return t;
  };
  // A splined model is read (issue 31): with the wrong count of knots, the count it needs.
  EXPECT_EQ(error(replace("LENSMODEL_OPENCV5", "LENSMODEL_SPLINED_STEREOGRAPHIC_order=3_Nx=16_Ny=12_fov_x_deg=100")),
            "m.cameramodel: intrinsics: expected 388 numbers, got 9");
  EXPECT_EQ(error(replace("LENSMODEL_OPENCV5", "LENSMODEL_CAHVORE_linearity=0.00")),
            "m.cameramodel: lensmodel: LENSMODEL_CAHVORE_linearity=0.00 is not a model p4pcal has (it reads "
            "LENSMODEL_PINHOLE, LENSMODEL_OPENCV4, LENSMODEL_OPENCV5, LENSMODEL_OPENCV8 and "
            "LENSMODEL_SPLINED_STEREOGRAPHIC_...)");
  EXPECT_NE(error(replace("LENSMODEL_OPENCV5", "LENSMODEL_SPLINED_STEREOGRAPHIC_order=5_Nx=16_Ny=12_fov_x_deg=100"))
                .find("order: must be 2 or 3"),
            std::string::npos);
  EXPECT_EQ(error(replace(" 0.2523,", "")), "m.cameramodel: intrinsics: expected 9 numbers, got 8");
  EXPECT_EQ(error(replace("'imagersize': [ 640, 480,]", "'imagersize': [ 640, -480,]")),
            "m.cameramodel: imagersize: must be two positive integers");
  EXPECT_EQ(error(replace("'intrinsics'", "'intrinsic'")), "m.cameramodel: intrinsics: missing");
  EXPECT_EQ(error(replace("    'imagersize': [ 640, 480,],", "    'imagersize': [ 640, 480,]")),
            "m.cameramodel: line 22: expected ',' or '}'");  // at the next key
  EXPECT_EQ(error(replace("b'00Db", "b'00\nDb")), "m.cameramodel: line 24: a string runs past the end of its line");
  EXPECT_EQ(error("{'lensmodel': " + std::string(100, '[') + std::string(100, ']') + "}"),
            "m.cameramodel: line 1: nested more than 64 levels deep: not an mrcal model");
  EXPECT_EQ(error(replace("536.07", "5x6")), "m.cameramodel: line 7: '5x6' is not a number");
}

}  // namespace
}  // namespace p4pcal
