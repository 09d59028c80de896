// The fisheye lens models from the command line (issue 20): calibrate --model kb4 | ds on the
// real fisheye set, the camera files OpenCV, ROS and Kalibr read, pose with that camera, and diff
// between the two models.
#include <gtest/gtest.h>

#include <string>

#include <opencv2/core.hpp>

#include "p4pcal/base/camera.h"
#include "p4pcal/formats/camera_file.h"
#include "test_cli.h"

namespace {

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
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("model kb4, 29 of 29 views"), std::string::npos) << r.output;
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
  // pose with the fisheye camera: every view posed, its intrinsics' covariance included.
  const RunResult pose = P4pcal("pose --camera " + dir + "/kb4.yaml" + kTarget + "--images " + kSet);
  EXPECT_EQ(pose.exit_code, 0) << pose.output;
  EXPECT_NE(pose.output.find("29 of 29 images succeeded"), std::string::npos) << pose.output;
}

TEST(CliFisheye, DoubleSphereAndKb4AreDiffed) {
  const std::string dir = TempDir("fisheye_ds").string();
  const RunResult ds = P4pcal("calibrate" + kTarget + "--images " + kSet + " --model ds --output " + dir +
                              "/ds.yaml --kalibr " + dir + "/camchain.yaml --threads 2");
  ASSERT_EQ(ds.exit_code, 0) << ds.output;
  EXPECT_NE(ds.output.find("xi "), std::string::npos) << ds.output;
  EXPECT_NE(ds.output.find("alpha "), std::string::npos) << ds.output;
  const p4pcal::StatusOr<p4pcal::Intrinsics> camchain = p4pcal::LoadCameraFile(dir + "/camchain.yaml");
  ASSERT_TRUE(camchain.ok()) << camchain.status().message();
  EXPECT_EQ(camchain->lens, p4pcal::LensModel::kDoubleSphere);
  ASSERT_EQ(P4pcal("calibrate" + kTarget + "--images " + kSet + " --model kb4 --quiet --output " + dir + "/kb4.yaml")
                .exit_code,
            0);
  const RunResult diff = P4pcal("diff " + dir + "/kb4.yaml " + dir + "/ds.yaml");
  EXPECT_TRUE(diff.exit_code == 0 || diff.exit_code == 3) << diff.output;
  EXPECT_NE(diff.output.find("px"), std::string::npos) << diff.output;
  // ROS camera_info has no double sphere model: refused before any work, naming the flag.
  const RunResult ros = P4pcal("calibrate" + kTarget + "--images " + kSet + " --model ds --output " + dir +
                               "/x.yaml --ros " + dir + "/ros.yaml");
  EXPECT_EQ(ros.exit_code, 2) << ros.output;
  EXPECT_NE(ros.output.find("--ros: ROS camera_info has no double sphere model"), std::string::npos) << ros.output;
}

}  // namespace
