// SPDX-License-Identifier: Apache-2.0
// The fisheye lens models from the command line (issue 20): calibrate --model kb4 | ds on the
// real fisheye set, the camera files OpenCV, ROS and Kalibr read, pose with that camera, and diff
// between the two models.
#include <gtest/gtest.h>

#include <regex>
#include <string>

#include <opencv2/core.hpp>
#include <yaml-cpp/yaml.h>

#include "p4pcal/base/camera.h"
#include "p4pcal/base/io.h"
#include "p4pcal/formats/camera_file.h"
#include "test_cli.h"

namespace {

using p4pcal::testing::kFisheyeSetExit;
using p4pcal::testing::P4pcal;
using p4pcal::testing::RunResult;
using p4pcal::testing::TempDir;

const std::string kSet = std::string(P4PCAL_SOURCE_DIR) + "/data/fisheye-chessboard-9x6-left";
const std::string kTarget = " --target checkerboard:9x6:24.23 ";

TEST(CliFisheye, CalibrateKb4WritesFilesEveryToolReads) {
  const std::string dir = TempDir("fisheye_kb4").string();
  const RunResult r = P4pcal("calibrate" + kTarget + "--images " + kSet + " --model kb4 --output " + dir +
                             "/kb4.yaml --ros " + dir + "/ros.yaml --kalibr " + dir + "/camchain.yaml --report " + dir +
                             "/report --threads 2");
  ASSERT_EQ(r.exit_code, kFisheyeSetExit) << r.output;
  EXPECT_NE(r.output.find("model kb4, 29 of 29 views"), std::string::npos) << r.output;
  // The boards never reached the image circle's rim: the verdict says where to add views there
  // (it said "most of the image", the centre included, before it knew a rim).
  EXPECT_NE(r.output.find("add views with the board in the image's rim (every edge and corner"), std::string::npos)
      << r.output;
  // OpenCV reads K and D as cv::fisheye takes them; the file says its model.
  cv::FileStorage fs(dir + "/kb4.yaml", cv::FileStorage::READ);
  ASSERT_TRUE(fs.isOpened());
  cv::Mat k, d;
  fs["camera_matrix"] >> k;
  fs["distortion_coefficients"] >> d;
  EXPECT_EQ(d.total(), 4u);
  EXPECT_EQ(static_cast<std::string>(fs["model"]), "kb4");
  // The README's cv::fisheye::calibrate fx on OpenCV's corners: 227.44 px (the detections differ;
  // 1 px is many standard deviations of neither, a wrong model or start is tens of px off).
  EXPECT_NEAR(k.at<double>(0, 0), 227.44, 1.0);
  for (const char* file : {"/kb4.yaml", "/ros.yaml", "/camchain.yaml"}) {
    const p4pcal::StatusOr<p4pcal::Intrinsics> c = p4pcal::LoadCameraFile(dir + file);
    ASSERT_TRUE(c.ok()) << file << ": " << c.status().message();
    EXPECT_EQ(c->lens, p4pcal::LensModel::kKannalaBrandt) << file;
    EXPECT_NEAR(c->fx_px, k.at<double>(0, 0), 1e-9 * k.at<double>(0, 0)) << file;
  }
  // Issue 30: the distortion figure ran to 1 000 000 px (the pinhole's difference towards 90 deg),
  // the disc one colour and its labels stacked: it is the difference from the equidistant base,
  // a few px at this rim, on a log scale. The coverage figure's cells are the coverage check's.
  const std::string distortion = p4pcal::ReadFile(dir + "/report/distortion.svg").value();
  EXPECT_NE(distortion.find("displacement from the equidistant r = f theta (px, log scale)"), std::string::npos);
  const std::regex label(">([0-9.e+-]+) px<");
  int labels = 0;
  for (auto it = std::sregex_iterator(distortion.begin(), distortion.end(), label); it != std::sregex_iterator(); ++it) {
    EXPECT_LE(std::stod((*it)[1]), 100.0) << (*it)[0];
    ++labels;
  }
  EXPECT_GE(labels, 2);
  EXPECT_NE(p4pcal::ReadFile(dir + "/report/coverage.svg").value().find("(8 x 6)"), std::string::npos);
  EXPECT_NE(p4pcal::ReadFile(dir + "/report/report.md").value().find("image cells (8 x 6)"), std::string::npos);
  // pose with the fisheye camera: every view posed, its intrinsics' covariance included.
  const RunResult pose = P4pcal("pose --camera " + dir + "/kb4.yaml" + kTarget + "--images " + kSet);
  EXPECT_EQ(pose.exit_code, 0) << pose.output;
  EXPECT_NE(pose.output.find("29 of 29 images succeeded"), std::string::npos) << pose.output;
}

TEST(CliFisheye, DoubleSphereAndKb4AreDiffed) {
  const std::string dir = TempDir("fisheye_ds").string();
  const RunResult ds = P4pcal("calibrate" + kTarget + "--images " + kSet + " --model ds --output " + dir +
                              "/ds.yaml --kalibr " + dir + "/camchain.yaml --kalibr-topic /cam0/image_raw --basalt " + dir +
                              "/calibration.json --threads 2");
  ASSERT_EQ(ds.exit_code, kFisheyeSetExit) << ds.output;
  // Issue 30: Kalibr's IMU-camera tool reads the camera's topic from the camchain.
  EXPECT_EQ(YAML::LoadFile(dir + "/camchain.yaml")["cam0"]["rostopic"].as<std::string>(), "/cam0/image_raw");
  EXPECT_NE(ds.output.find("xi "), std::string::npos) << ds.output;
  EXPECT_NE(ds.output.find("alpha "), std::string::npos) << ds.output;
  const p4pcal::StatusOr<p4pcal::Intrinsics> camchain = p4pcal::LoadCameraFile(dir + "/camchain.yaml");
  ASSERT_TRUE(camchain.ok()) << camchain.status().message();
  EXPECT_EQ(camchain->lens, p4pcal::LensModel::kDoubleSphere);
  const p4pcal::StatusOr<p4pcal::Intrinsics> basalt = p4pcal::LoadCameraFile(dir + "/calibration.json");
  ASSERT_TRUE(basalt.ok()) << basalt.status().message();
  EXPECT_EQ(basalt->Parameters(), camchain->Parameters());
  // The fit goes to the double sphere's singular point on this lens: the tool says so.
  EXPECT_NE(ds.output.find("note: xi held at 0"), std::string::npos) << ds.output;
  ASSERT_EQ(P4pcal("calibrate" + kTarget + "--images " + kSet + " --model kb4 --quiet --output " + dir + "/kb4.yaml")
                .exit_code,
            kFisheyeSetExit);
  const RunResult diff = P4pcal("diff " + dir + "/kb4.yaml " + dir + "/ds.yaml");
  EXPECT_TRUE(diff.exit_code == 0 || diff.exit_code == 3) << diff.output;
  EXPECT_NE(diff.output.find("px"), std::string::npos) << diff.output;
  // ROS camera_info has no double sphere model: refused before any work, naming the flag.
  const RunResult ros = P4pcal("calibrate" + kTarget + "--images " + kSet + " --model ds --output " + dir +
                               "/x.yaml --ros " + dir + "/ros.yaml");
  EXPECT_EQ(ros.exit_code, 2) << ros.output;
  EXPECT_NE(ros.output.find("--ros: ROS camera_info has no double sphere model"), std::string::npos) << ros.output;
  const RunResult mrcal = P4pcal("calibrate" + kTarget + "--images " + kSet + " --model kb4 --output " + dir +
                                 "/x.yaml --mrcal " + dir + "/x.cameramodel");
  EXPECT_EQ(mrcal.exit_code, 2) << mrcal.output;
  EXPECT_NE(mrcal.output.find("--mrcal: mrcal has no kb4 model"), std::string::npos) << mrcal.output;
  EXPECT_FALSE(std::filesystem::exists(dir + "/x.cameramodel"));
  const RunResult basalt_brown = P4pcal("calibrate" + kTarget + "--images " + kSet + " --output " + dir +
                                        "/x.yaml --basalt " + dir + "/b.json");
  EXPECT_EQ(basalt_brown.exit_code, 2) << basalt_brown.output;
  EXPECT_NE(basalt_brown.output.find("--basalt: Basalt has no Brown-Conrady"), std::string::npos) << basalt_brown.output;
}

// A design with a fisheye camera (camera.lens, the lens's own coefficients): budget and simulate
// take it; a lens they do not know, or coefficients of the wrong count, name the key.
TEST(CliFisheye, BudgetAndSimulateTakeAFisheyeDesign) {
  const std::string dir = TempDir("fisheye_design").string();
  std::string design = p4pcal::ReadFile(std::string(P4PCAL_SOURCE_DIR) + "/data/zhu2018_table1.yaml").value();
  const std::string pinhole = "  distortion: [0, 0, 0, 0, 0]\n";
  ASSERT_NE(design.find(pinhole), std::string::npos);
  design.replace(design.find(pinhole), pinhole.size(), "  lens: kb4\n  distortion: [0.02, -0.01, 0.003, -0.0005]\n");
  design.replace(design.find("focal_length_mm: 35"), 19, "focal_length_mm: 2.5");
  ASSERT_TRUE(p4pcal::WriteFileAtomically(dir + "/fisheye.yaml", design).ok());
  const RunResult budget = P4pcal("budget --config " + dir + "/fisheye.yaml --csv " + dir + "/budget.csv");
  EXPECT_EQ(budget.exit_code, 0) << budget.output;
  const RunResult simulate = P4pcal("simulate --config " + dir + "/fisheye.yaml --trials 500 --estimators refined");
  EXPECT_EQ(simulate.exit_code, 0) << simulate.output;
  std::string bad = design;
  bad.replace(bad.find("lens: kb4"), 9, "lens: omni");
  ASSERT_TRUE(p4pcal::WriteFileAtomically(dir + "/bad.yaml", bad).ok());
  const RunResult refused = P4pcal("budget --config " + dir + "/bad.yaml");
  EXPECT_EQ(refused.exit_code, 1) << refused.output;  // a bad input file, as every design error
  EXPECT_NE(refused.output.find("bad.yaml: camera.lens: must be brown_conrady, kb4"), std::string::npos) << refused.output;
  std::string short_kb4 = design;
  short_kb4.replace(short_kb4.find("[0.02, -0.01, 0.003, -0.0005]"), 29, "[0.02, -0.01, 0, 0, 0]");
  ASSERT_TRUE(p4pcal::WriteFileAtomically(dir + "/five.yaml", short_kb4).ok());
  const RunResult five = P4pcal("budget --config " + dir + "/five.yaml");
  EXPECT_NE(five.output.find("five.yaml: camera.distortion: must be a list of 4 numbers"), std::string::npos) << five.output;
}

}  // namespace
