// SPDX-License-Identifier: Apache-2.0
// calibrate with two or more --camera: a rig from each camera's images, its files, and the flags it
// refuses.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <string>
#include <utility>
#include <vector>

#include <filesystem>
#include <fstream>

#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <yaml-cpp/yaml.h>

#include "p4pcal/base/io.h"
#include "p4pcal/formats/projection_diff_report.h"
#include "p4pcal/formats/table.h"
#include "p4pcal/formats/target_spec.h"
#include "p4pcal/vision/detect.h"
#include "test_cli.h"

namespace p4pcal::testing {
namespace {

const std::string kStereo = std::string(P4PCAL_SOURCE_DIR) + "/data/opencv-stereo-9x6/";

cv::Mat Read(const cv::FileStorage& fs, const std::string& key) {
  cv::Mat m;
  fs[key] >> m;
  return m;
}

// OpenCV's stereo sample through p4pcal's own detector. p4pcal's classic detector labels some of
// the right camera's boards the other way round from the left's (calibration/rig_test.cc); before
// the rig relabelled them this run gave a 292 mm baseline at 40 px RMS. OpenCV's corners give
// 83.45 mm (cv::stereoCalibrate, calibration/rig_test.cc); p4pcal's corners differ from those by
// about 0.1 px, which moves the baseline by a few of its 0.04 mm sigmas: 1 mm is a gross check.
TEST(CliRig, StereoSampleWritesTheRigAndOpenCvsFile) {
  const auto dir = TempDir("rig_stereo");
  const RunResult r = P4pcal("calibrate --target checkerboard:9x6:25 --camera left='" + kStereo + "left*.jpg' --camera right='" +
                             kStereo + "right*.jpg' --output " + (dir / "rig.yaml").string() + " --opencv-stereo " +
                             (dir / "stereo.yml").string());
  // Each camera's own verdict is the rig's: opencv5 misses both cameras' data as it misses the left
  // set's alone (kChessboardSetExit), every file written.
  ASSERT_EQ(r.exit_code, kChessboardSetExit) << r.output;
  EXPECT_NE(r.output.find("frames shared with left: 13"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("failure right residual_pattern"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("rig point_precision: a point at"), std::string::npos) << r.output;
  cv::FileStorage stereo((dir / "stereo.yml").string(), cv::FileStorage::READ);
  cv::FileStorage rig((dir / "rig.yaml").string(), cv::FileStorage::READ);
  ASSERT_TRUE(stereo.isOpened() && rig.isOpened());
  const cv::Mat t = Read(stereo, "T"), rotation = Read(stereo, "R"), e = Read(stereo, "E"), cov = Read(stereo, "extrinsics_covariance");
  ASSERT_EQ(t.total(), 3u);
  EXPECT_NEAR(cv::norm(t), 83.45, 1.0);
  // The two files say the same pose; E = [T]x R; the covariance's sigmas are the files' sigmas.
  cv::Mat rig_t;
  rig["right"]["translation"] >> rig_t;
  EXPECT_LT(cv::norm(rig_t.reshape(1, 3) - t), 1e-9);
  const cv::Mat skew = (cv::Mat_<double>(3, 3) << 0, -t.at<double>(2), t.at<double>(1), t.at<double>(2), 0, -t.at<double>(0),
                        -t.at<double>(1), t.at<double>(0), 0);
  EXPECT_LT(cv::norm(skew * rotation - e), 1e-9 * cv::norm(e));
  const cv::Mat sd = Read(stereo, "translation_std_dev");
  for (int i = 0; i < 3; ++i) EXPECT_NEAR(sd.at<double>(i), std::sqrt(cov.at<double>(3 + i, 3 + i)), 1e-12);
  EXPECT_GT(sd.at<double>(2), 0.0);
  EXPECT_LT(sd.at<double>(2), 1.0);
  cv::Mat joint;
  rig["covariance"] >> joint;
  EXPECT_EQ(joint.rows, static_cast<int>(rig["parameter_names"].size()));
}

// A splined lens in a rig (the stereo sample's right camera, the default grid; the left opencv5):
// the rig file holds its knots and their joint covariance, its rotation is said not to be a result
// apart from the knots, its centre is printed (RigCalibration::RotationAbsorbedByLens;
// calibration/rig_test.cc measures why),
// and the rig file triangulates. OpenCV's stereo file has no splined model: refused before the
// work, nothing written.
TEST(CliRig, SplinedLensesInARig) {
  const auto dir = TempDir("rig_splined");
  const std::string cameras = "calibrate --target checkerboard:9x6:25 --camera left='" + kStereo + "left*.jpg' --camera right='" +
                              kStereo + "right*.jpg' --model opencv5,right=splined --output " + (dir / "rig.yaml").string();
  const RunResult refused = P4pcal(cameras + " --opencv-stereo " + (dir / "stereo.yml").string());
  EXPECT_EQ(refused.exit_code, 2) << refused.output;  // usage
  EXPECT_NE(refused.output.find("--opencv-stereo: camera right's splined lens has no form in that file"), std::string::npos) << refused.output;
  EXPECT_FALSE(std::filesystem::exists(dir / "rig.yaml"));
  const RunResult r = P4pcal(cameras);
  // The left camera's own verdict is the rig's, as for opencv5 alone (kChessboardSetExit).
  ASSERT_EQ(r.exit_code, kChessboardSetExit) << r.output;
  EXPECT_NE(r.output.find("note: the rotation (and the translation t = -R C with it) is not determined apart from the "
                          "splined lens's knots"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("centre in left (target units)"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("warning rig pose_determination: right from left: the rotation"), std::string::npos) << r.output;
  cv::FileStorage rig((dir / "rig.yaml").string(), cv::FileStorage::READ);
  ASSERT_TRUE(rig.isOpened());
  EXPECT_FALSE(rig["right"]["pose_note"].empty());
  std::vector<std::string> names;
  rig["parameter_names"] >> names;
  EXPECT_TRUE(std::any_of(names.begin(), names.end(), [](const std::string& n) { return n.rfind("right.knot(", 0) == 0; }));
  cv::Mat knots;
  rig["right"]["splined_knots_covariance"] >> knots;
  EXPECT_GT(knots.rows, 0);
  const RunResult t = P4pcal("triangulate --rig " + (dir / "rig.yaml").string() + " --depths-mm 500");
  EXPECT_EQ(t.exit_code, 0) << t.output;
  EXPECT_NE(t.output.find("on the reference axis at 500 mm (2 cameras)"), std::string::npos) << t.output;
}

// The rig measures its own target: frame 01's 54 corners, detected in both images, triangulated.
// The rig's scale is the target's (25 mm squares), so the board's 200 mm row (c0-c8), 125 mm column
// (c0-c45) and 236 mm diagonal (c0-c53) must come out within 3 of their sigmas (the corners'
// errors in one image are independent to first order; 3 sigma: 99.7 %). A camera file read out of
// the rig (FILE:NAME) poses a view.
TEST(CliRig, TheRigMeasuresItsOwnBoard) {
  const auto dir = TempDir("rig_triangulate");
  const std::string rig = (dir / "rig.yaml").string();
  ASSERT_EQ(P4pcal("calibrate --quiet --target checkerboard:9x6:25 --camera left='" + kStereo + "left*.jpg' --camera right='" +
                   kStereo + "right*.jpg' --output " + rig).exit_code, kChessboardSetExit);
  const PlanarTarget board = ParseTargetSpec("checkerboard:9x6:25").value();
  std::ofstream pixels(dir / "pixels.csv");
  pixels << "point,camera,x_px,y_px\n";
  for (const char* camera : {"left", "right"}) {
    const Detection d = DetectTarget(cv::imread(kStereo + camera + "01.jpg", cv::IMREAD_GRAYSCALE), board);
    ASSERT_EQ(d.status, DetectionStatus::kOk);
    for (size_t i = 0; i < d.pixels.size(); ++i) pixels << "c" << i << "," << camera << "," << d.pixels[i](0) << "," << d.pixels[i](1) << "\n";
  }
  pixels.close();
  const RunResult r = P4pcal("triangulate --rig " + rig + " --pixels " + (dir / "pixels.csv").string() + " --csv " +
                             (dir / "points.csv").string() + " --output " + (dir / "t.yaml").string() +
                             " --lengths c0-c8,c0-c45,c0-c53 --depths-mm 500,1000 --depth-plot " +
                             (dir / "depth.svg").string());
  ASSERT_EQ(r.exit_code, 0) << r.output;
  // The plot's contents are parsed as SVG by tests/python/test_rig.py.
  EXPECT_TRUE(std::filesystem::exists(dir / "depth.svg"));
  EXPECT_EQ(P4pcal("triangulate --rig " + rig + " --depth-plot " + (dir / "x.svg").string() + " --pixels " +
                   (dir / "pixels.csv").string()).exit_code, 2);
  cv::FileStorage t((dir / "t.yaml").string(), cv::FileStorage::READ);
  ASSERT_TRUE(t.isOpened());
  const double nominal[3] = {200.0, 125.0, std::hypot(200.0, 125.0)};
  int k = 0;
  for (const cv::FileNode& l : t["lengths"]) {
    const double length = l["length_mm"], sigma = l["sigma_mm"];
    EXPECT_GT(sigma, 0.0);
    EXPECT_NEAR(length, nominal[k], 3 * sigma) << k;
    ++k;
  }
  EXPECT_EQ(k, 3);
  cv::Mat cross;
  t["calibration_cross_covariance"] >> cross;
  EXPECT_EQ(cross.rows, 3 * 54);
  EXPECT_NE(r.output.find("on the reference axis at 1000 mm"), std::string::npos) << r.output;
  const RunResult pose = P4pcal("pose --camera " + rig + ":right --target checkerboard:9x6:25 " + kStereo + "right01.jpg");
  EXPECT_EQ(pose.exit_code, 0) << pose.output;
  const RunResult missing = P4pcal("pose --camera " + rig + ":middle --target checkerboard:9x6:25 " + kStereo + "right01.jpg");
  EXPECT_EQ(missing.exit_code, 1);
  EXPECT_NE(missing.output.find("no camera 'middle'"), std::string::npos) << missing.output;
  const RunResult one = P4pcal("triangulate --rig " + rig + " --pixels " + (dir / "pixels.csv").string() + " --lengths c0-c99");
  EXPECT_EQ(one.exit_code, 1);
  EXPECT_NE(one.output.find("--lengths c0-c99: length c0-c99: no point c99"), std::string::npos) << one.output;
}

// A rig diff's projection CSV read back row by row: the header's columns after `camera`, every row
// as long as it, each camera's rows (a 32 x 24 grid at infinity) under its name.
void ExpectProjectionRowsOfBothCameras(const std::filesystem::path& path) {
  std::ifstream csv(path);
  std::string line;
  std::getline(csv, line);
  const std::vector<std::string> header = ColumnsOfHeader(line);
  ASSERT_EQ(header, ColumnsOfHeader(std::string("camera,") + kProjectionDiffCsvHeader));
  std::map<std::string, int> rows;
  while (std::getline(csv, line)) {
    const std::vector<std::string> cells = ColumnsOfHeader(line);
    ASSERT_EQ(cells.size(), header.size()) << line;
    ++rows[cells[0]];
  }
  EXPECT_EQ(rows, (std::map<std::string, int>{{"left", 32 * 24}, {"right", 32 * 24}}));
}

// --intrinsics-prior from each camera's own calibrate file; --hold-intrinsics labelled conditional
// in the file and on stderr. A camera file without a covariance (OpenCV's own) is no prior.
TEST(CliRig, PriorsAndHeldIntrinsics) {
  const auto dir = TempDir("rig_prior");
  const std::string cameras = " --target checkerboard:9x6:25 --camera left='" + kStereo + "left*.jpg' --camera right='" + kStereo +
                              "right*.jpg'";
  for (const char* c : {"left", "right"}) {
    const RunResult own = P4pcal("calibrate --quiet --target checkerboard:9x6:25 --images '" + kStereo + c + "*.jpg' --output " +
                                 (dir / (std::string(c) + ".yaml")).string());
    ASSERT_EQ(own.exit_code, kChessboardSetExit) << own.output;
  }
  const std::string priors = " --intrinsics-prior left=" + (dir / "left.yaml").string() + " --intrinsics-prior right=" +
                             (dir / "right.yaml").string();
  const RunResult prior = P4pcal("calibrate --quiet" + cameras + priors + " --output " + (dir / "prior.yaml").string());
  ASSERT_EQ(prior.exit_code, kChessboardSetExit) << prior.output;
  EXPECT_EQ(prior.output.find("conditional"), std::string::npos) << prior.output;
  const RunResult held = P4pcal("calibrate --quiet" + cameras + priors + " --hold-intrinsics --output " + (dir / "held.yaml").string());
  ASSERT_EQ(held.exit_code, kChessboardSetExit) << held.output;
  EXPECT_NE(held.output.find("warning: the intrinsics were held exactly: the poses' sigmas are conditional"), std::string::npos)
      << held.output;
  cv::FileStorage file((dir / "held.yaml").string(), cv::FileStorage::READ);
  EXPECT_EQ(static_cast<int>(file["conditional"]), 1);
  // diff of two rigs: each camera's projection difference and its pose change against both sigmas.
  // Its files: each camera's projection rows after a camera column, each pose change as a row (its
  // translation change the rig files' difference), both cameras' maps side by side.
  const RunResult diff = P4pcal("diff " + (dir / "prior.yaml").string() + " " + (dir / "held.yaml").string() + " --csv " +
                                (dir / "diff.csv").string() + " --poses-csv " + (dir / "poses.csv").string() + " --svg " +
                                (dir / "diff.svg").string());
  EXPECT_TRUE(diff.exit_code == 0 || diff.exit_code == 3) << diff.output;
  EXPECT_NE(diff.output.find("camera left: "), std::string::npos) << diff.output;
  EXPECT_NE(diff.output.find("camera right "), std::string::npos) << diff.output;
  EXPECT_NE(diff.output.find("Mahalanobis"), std::string::npos) << diff.output;
  ExpectProjectionRowsOfBothCameras(dir / "diff.csv");
  std::ifstream poses(dir / "poses.csv");
  std::string header, row;
  std::getline(poses, header);
  std::getline(poses, row);
  EXPECT_EQ(header, "camera,d_rx_deg,d_ry_deg,d_rz_deg,d_tx_mm,d_ty_mm,d_tz_mm,z_rx,z_ry,z_rz,z_tx,z_ty,z_tz,mahalanobis,p_value,moved,"
                    "d_cx_mm,d_cy_mm,d_cz_mm,z_cx,z_cy,z_cz,judged_parameters");
  const std::vector<std::string> cells = ColumnsOfHeader(row);
  ASSERT_EQ(cells.size(), 23u) << row;
  EXPECT_EQ(cells[0], "right");
  EXPECT_EQ(cells[22], "6");  // opencv5 cameras: the whole pose judged
  cv::Mat ta, tb;
  cv::FileStorage((dir / "prior.yaml").string(), cv::FileStorage::READ)["right"]["translation"] >> ta;
  cv::FileStorage((dir / "held.yaml").string(), cv::FileStorage::READ)["right"]["translation"] >> tb;
  EXPECT_NEAR(std::stod(cells[4]), tb.at<double>(0) - ta.at<double>(0), 1e-6);
  EXPECT_TRUE(std::filesystem::exists(dir / "diff.svg"));  // parsed as SVG by tests/python/test_rig.py
  EXPECT_EQ(P4pcal("diff " + (dir / "left.yaml").string() + " " + (dir / "left.yaml").string() + " --poses-csv " +
                   (dir / "p.csv").string()).exit_code, 2);
  const RunResult mixed = P4pcal("diff " + (dir / "prior.yaml").string() + " " + (dir / "left.yaml").string());
  EXPECT_EQ(mixed.exit_code, 1) << mixed.output;
  EXPECT_NE(mixed.output.find("prior.yaml is a rig file, "), std::string::npos) << mixed.output;
  EXPECT_EQ(P4pcal("diff " + (dir / "prior.yaml").string() + ":left " + (dir / "left.yaml").string()).exit_code, 0);
  const RunResult none = P4pcal("calibrate --quiet" + cameras + " --intrinsics-prior left=" + std::string(P4PCAL_SOURCE_DIR) +
                                "/data/opencv-chessboard-9x6-left/opencv_left_intrinsics.yml --output " + (dir / "x.yaml").string());
  EXPECT_EQ(none.exit_code, 1) << none.output;
  EXPECT_NE(none.output.find("carries no intrinsics_covariance"), std::string::npos) << none.output;
  const RunResult who = P4pcal("calibrate --quiet" + cameras + " --intrinsics-prior middle=" + (dir / "left.yaml").string() +
                               " --output " + (dir / "x.yaml").string());
  EXPECT_NE(who.output.find("--intrinsics-prior: expected NAME=FILE with NAME a --camera"), std::string::npos) << who.output;
}

// --model NAME=M per camera: the named camera gets its model, the others the item without NAME=;
// with --kalibr, every camera in Kalibr's camchain.
// Before --model took names the flag refused "right=opencv4" as no model at all.
TEST(CliRig, EachCameraItsOwnModelAndKalibrsChain) {
  const auto dir = TempDir("rig_models");
  const std::string cameras = " --target checkerboard:9x6:25 --camera left='" + kStereo + "left*.jpg' --camera right='" + kStereo +
                              "right*.jpg' --output " + (dir / "rig.yaml").string();
  const RunResult r = P4pcal("calibrate --quiet --model opencv5,right=opencv4" + cameras);
  ASSERT_TRUE(r.exit_code == 0 || r.exit_code == kChessboardSetExit) << r.output;
  cv::FileStorage rig((dir / "rig.yaml").string(), cv::FileStorage::READ);
  ASSERT_TRUE(rig.isOpened());
  EXPECT_EQ(rig["left"]["model"].string(), "opencv5");
  EXPECT_EQ(rig["right"]["model"].string(), "opencv4");
  std::vector<std::string> names;
  rig["parameter_names"] >> names;
  EXPECT_NE(std::find(names.begin(), names.end(), "left.k3"), names.end());
  EXPECT_EQ(std::find(names.begin(), names.end(), "right.k3"), names.end());
  for (const auto& [flags, message] : std::vector<std::pair<std::string, std::string>>{
           {"--model middle=kb4", "--model middle=kb4: no --camera is named 'middle'"},
           {"--model right=kb4,right=ds", "--model: camera right is given two models"},
           {"--model right=auto", "--model right=auto: auto is not for a rig yet"},
           {"--model right=kb5", "--model: 'kb5' is not one of"}}) {
    const RunResult bad = P4pcal("calibrate --quiet " + flags + cameras);
    EXPECT_EQ(bad.exit_code, 2) << flags << ": " << bad.output;
    EXPECT_NE(bad.output.find(message), std::string::npos) << bad.output;
  }
  // Kalibr's camchain of the rig: cam1's T_cn_cnm1 is the rig file's right pose in metres; a camera
  // whose named model Kalibr cannot hold fails the run, naming it, and writes nothing.
  const RunResult kalibr = P4pcal("calibrate --quiet --model opencv4 --kalibr " + (dir / "chain.yaml").string() + cameras);
  ASSERT_TRUE(kalibr.exit_code == 0 || kalibr.exit_code == kChessboardSetExit) << kalibr.output;
  cv::FileStorage rig4((dir / "rig.yaml").string(), cv::FileStorage::READ);
  cv::Mat t;
  rig4["right"]["translation"] >> t;
  const YAML::Node chain = YAML::LoadFile((dir / "chain.yaml").string());
  for (int i = 0; i < 3; ++i) EXPECT_NEAR(1000 * chain["cam1"]["T_cn_cnm1"][i][3].as<double>(), t.at<double>(i), 1e-9);
  std::filesystem::remove(dir / "rig.yaml");
  const RunResult refused = P4pcal("calibrate --quiet --model opencv4,right=opencv5 --kalibr " + (dir / "chain5.yaml").string() + cameras);
  EXPECT_EQ(refused.exit_code, 1) << refused.output;
  EXPECT_NE(refused.output.find("--kalibr: camera right: Kalibr's radtan model has k1 k2 p1 p2 only"), std::string::npos) << refused.output;
  EXPECT_FALSE(std::filesystem::exists(dir / "rig.yaml"));
  EXPECT_FALSE(std::filesystem::exists(dir / "chain5.yaml"));
  const RunResult one = P4pcal("calibrate --quiet --target checkerboard:9x6:25 --images '" + kStereo +
                               "left*.jpg' --model left=kb4 --output " + (dir / "one.yaml").string());
  EXPECT_EQ(one.exit_code, 2) << one.output;
  EXPECT_NE(one.output.find("NAME=M per camera goes with --camera"), std::string::npos) << one.output;
}

// A rig's precision before it is built (data/stereo_rig_design.yaml): budget's point CSV, whose
// image-noise depth sigma at 1 m on the axis is the rectified pair's Z^2 sqrt(2) sigma / (f B) =
// 1000^2 * sqrt(2) * 0.3 / (1000 * 200) mm; simulate's Monte Carlo of it; design's smallest
// baseline for 4 mm, whose file budget reads back; and budget --rig with a calibrated rig file.
TEST(CliRig, ARigsPrecisionBeforeItIsBuilt) {
  const auto dir = TempDir("rig_design");
  const std::string design = std::string(P4PCAL_SOURCE_DIR) + "/data/stereo_rig_design.yaml";
  const RunResult budget = P4pcal("budget --config " + design + " --points-csv " + (dir / "points.csv").string());
  ASSERT_EQ(budget.exit_code, 0) << budget.output;
  EXPECT_NE(budget.output.find("rig point budget: 1-sigma of a triangulated point"), std::string::npos) << budget.output;
  std::ifstream csv(dir / "points.csv");
  std::string header, first;
  std::getline(csv, header);
  std::getline(csv, first);
  const std::vector<std::string> columns = ColumnsOfHeader(header);
  const auto column = std::find(columns.begin(), columns.end(), "sigma_z_image_noise_mm");
  ASSERT_NE(column, columns.end()) << header;
  std::vector<std::string> cells = ColumnsOfHeader(first);
  EXPECT_NEAR(std::stod(cells[column - columns.begin()]), 1e6 * std::sqrt(2.0) * 0.3 / 2e5, 1e-5);
  const RunResult simulate = P4pcal("simulate --config " + design + " --trials 2000");
  ASSERT_EQ(simulate.exit_code, 0) << simulate.output;
  EXPECT_NE(simulate.output.find("rig point budget by Monte Carlo"), std::string::npos) << simulate.output;
  const RunResult found = P4pcal("design --config " + design + " --vary rig.baseline_mm=50:600:10 --required-point-sigma-mm 4 "
                                 "--trials 2000 --output " + (dir / "found.yaml").string());
  ASSERT_EQ(found.exit_code, 0) << found.output;
  EXPECT_NE(found.output.find("rig.baseline_mm = 360"), std::string::npos) << found.output;
  EXPECT_EQ(P4pcal("budget --quiet --config " + (dir / "found.yaml").string() + " --points-csv " + (dir / "p2.csv").string()).exit_code, 0);
  // A calibrated rig's own covariance: OpenCV's stereo sample at the design's working points.
  const std::string rig = (dir / "rig.yaml").string();
  ASSERT_EQ(P4pcal("calibrate --quiet --target checkerboard:9x6:25 --camera left='" + kStereo + "left*.jpg' --camera right='" +
                   kStereo + "right*.jpg' --output " + rig).exit_code, kChessboardSetExit);
  const RunResult measured = P4pcal("budget --config " + design + " --rig " + rig);
  ASSERT_EQ(measured.exit_code, 0) << measured.output;
  EXPECT_NE(measured.output.find("point 1 at (0, 0, 1000) mm, 2 cameras"), std::string::npos) << measured.output;
  const RunResult none = P4pcal("budget --points-csv " + (dir / "x.csv").string());
  EXPECT_EQ(none.exit_code, 2) << none.output;
  EXPECT_NE(none.output.find("--points-csv: the design has no rig: section"), std::string::npos) << none.output;
}

// --report DIR for a rig: the rig from above and the side with the right camera's 95 % ellipse
// (one polyline in each figure: the reference has none), report.md with the rig file's baseline and
// sigma, and each camera's own report under its name.
TEST(CliRig, TheReportDrawsTheRigAndEveryCamera) {
  const auto dir = TempDir("rig_report");
  const RunResult r = P4pcal("calibrate --quiet --target checkerboard:9x6:25 --camera left='" + kStereo + "left*.jpg' --camera right='" +
                             kStereo + "right*.jpg' --output " + (dir / "rig.yaml").string() + " --report " + (dir / "report").string());
  ASSERT_EQ(r.exit_code, kChessboardSetExit) << r.output;
  // The figures' contents are parsed as SVG by tests/python/test_rig.py.
  for (const char* view : {"rig_top.svg", "rig_side.svg"}) EXPECT_TRUE(std::filesystem::exists(dir / "report" / view)) << view;
  cv::FileStorage rig((dir / "rig.yaml").string(), cv::FileStorage::READ);
  const double baseline = rig["right"]["baseline"], sigma = rig["right"]["baseline_std_dev"];
  const std::string md = ReadFile((dir / "report" / "report.md").string()).value();
  EXPECT_NE(md.find(FormatNumber(baseline, 6) + " +- " + FormatNumber(sigma, 3)), std::string::npos) << md;
  EXPECT_NE(md.find("[right](right/report.md)"), std::string::npos);
  EXPECT_TRUE(std::filesystem::exists(dir / "report" / "right" / "residuals.svg"));
  EXPECT_TRUE(std::filesystem::exists(dir / "report" / "left" / "report.md"));
}

TEST(CliRig, BadCamerasAreRefusedWithTheirReason) {
  const auto dir = TempDir("rig_bad");
  const std::string out = " --output " + (dir / "rig.yaml").string();
  const std::string left = " --camera left='" + kStereo + "left*.jpg'";
  RunResult r = P4pcal("calibrate --target checkerboard:9x6:25" + left + " --camera right=" + kStereo + "right01.jpg" + out);
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find("--camera: expected NAME=GLOB with one *"), std::string::npos) << r.output;
  // A name cv::FileStorage cannot key: before, the whole rig was calibrated and writing its file threw
  // ("internal error: OpenCV(4.6.0) ... Incorrect element name 1left").
  r = P4pcal("calibrate --target checkerboard:9x6:25 --camera 1left='" + kStereo + "left*.jpg' --camera right='" + kStereo +
             "right*.jpg'" + out);
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find("--camera: camera name '1left': letters, digits, _ and - only"), std::string::npos) << r.output;
  r = P4pcal("calibrate --target checkerboard:9x6:25" + left + " --camera right='" + kStereo + "nothing*.jpg'" + out);
  EXPECT_EQ(r.exit_code, 1) << r.output;
  EXPECT_NE(r.output.find("camera right: "), std::string::npos) << r.output;
  r = P4pcal("calibrate --target checkerboard:9x6:25" + left + " --camera right='" + kStereo + "right*.jpg' --camera third='" +
             kStereo + "right*.jpg' --opencv-stereo " + (dir / "s.yml").string() + out);
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find("--opencv-stereo: needs two --camera"), std::string::npos) << r.output;
  r = P4pcal("calibrate --target checkerboard:9x6:25" + left + " --camera right='" + kStereo + "right*.jpg' --save-corners " +
             (dir / "corners.txt").string() + out);
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find("--save-corners: not written for a rig yet"), std::string::npos) << r.output;
  EXPECT_FALSE(std::filesystem::exists(dir / "rig.yaml"));
}

}  // namespace
}  // namespace p4pcal::testing
