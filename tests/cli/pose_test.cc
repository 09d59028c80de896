// SPDX-License-Identifier: Apache-2.0
// p4pcal pose as users and scripts meet it: the real set's files and exit codes, failures, usage.
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <string>

#include "option_table_checks.h"
#include "p4pcal/base/io.h"
#include "p4pcal/vision/detect.h"
#include "p4pcal/vision/image_pose.h"
#include "test_cli.h"

namespace {

using p4pcal::testing::P4pcal;
using p4pcal::testing::RunResult;
using p4pcal::testing::TempDir;

const std::string kSet = P4PCAL_SOURCE_DIR "/data/opencv-chessboard-9x6-left";

TEST(CliPose, RealSetCsvYamlOverlaysAndExitCodes) {
  const std::string dir = TempDir("pose").string();
  const RunResult r = P4pcal("pose --camera " + kSet + "/camera.yaml --target checkerboard:9x6:25 --images " +
                             kSet + " --threads 2 --csv " + dir + "/p.csv --output " + dir +
                             "/p.yaml --save-overlays " + dir + "/overlays");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("13 of 13 images succeeded"), std::string::npos) << r.output;
  const std::string csv = p4pcal::ReadFile(dir + "/p.csv").value();
  EXPECT_EQ(csv.substr(0, csv.find('\n')),
            "image,status,n_points,azimuth_deg,pitch_deg,roll_deg,tx_mm,ty_mm,tz_mm,sigma_azimuth_deg,"
            "sigma_pitch_deg,sigma_roll_deg,sigma_tx_mm,sigma_ty_mm,sigma_tz_mm,rms_px,rvec_x,rvec_y,"
            "rvec_z,ambiguous,meets,message");
  EXPECT_EQ(std::count(csv.begin(), csv.end(), '\n'), 14);
  EXPECT_NE(p4pcal::ReadFile(dir + "/p.yaml").value().find("covariance:"), std::string::npos);
  EXPECT_TRUE(std::filesystem::exists(dir + "/overlays/left02_overlay.png"));
  EXPECT_NE(P4pcal("pose --help").output.find("checkerboard:COLSxROWS:PITCH_MM"), std::string::npos);
}

TEST(CliPose, FailuresAndUsage) {
  const std::string dir = TempDir("pose_bad").string();
  ASSERT_TRUE(p4pcal::WriteFileAtomically(dir + "/text.png", "not a png").ok());
  // No image succeeds: exit 1, the image named with its status.
  const RunResult none = P4pcal("pose --camera " + kSet + "/camera.yaml --target checkerboard:9x6:25 --images " +
                                dir + "/text.png --csv " + dir + "/p.csv");
  EXPECT_EQ(none.exit_code, 1);
  EXPECT_NE(none.output.find("text.png: unreadable"), std::string::npos) << none.output;
  EXPECT_TRUE(std::filesystem::exists(dir + "/p.csv"));  // the failure rows are written too
  // One of two succeeds: exit 0.
  EXPECT_EQ(P4pcal("pose --camera " + kSet + "/camera.yaml --target checkerboard:9x6:25 --images " + dir +
                   "/text.png " + kSet + "/left01.jpg")
                .exit_code,
            0);
  // A camera file with a missing key: exit 1, one line naming file and key.
  std::string camera = p4pcal::ReadFile(kSet + "/camera.yaml").value();
  camera.erase(camera.find("image_height"), camera.find("camera_matrix") - camera.find("image_height"));
  ASSERT_TRUE(p4pcal::WriteFileAtomically(dir + "/cam.yaml", camera).ok());
  const RunResult bad_camera = P4pcal("pose --camera " + dir + "/cam.yaml --target checkerboard:9x6:25 --images " + kSet);
  EXPECT_EQ(bad_camera.exit_code, 1);
  EXPECT_NE(bad_camera.output.find("image_height: missing"), std::string::npos) << bad_camera.output;
  // Usage errors: exit 2.
  EXPECT_EQ(P4pcal("pose --target checkerboard:9x6:25 --images " + kSet).exit_code, 2);
  EXPECT_EQ(P4pcal("pose --camera " + kSet + "/camera.yaml --target hexagon:1 --images " + kSet).exit_code, 2);
  EXPECT_EQ(P4pcal("pose --camera " + kSet + "/camera.yaml --target checkerboard:9x6:25 --pixel-sigma -1 --images " + kSet).exit_code, 2);
  // A directory without images: exit 1.
  EXPECT_EQ(P4pcal("pose --camera " + kSet + "/camera.yaml --target checkerboard:9x6:25 --images " + TempDir("pose_empty").string()).exit_code, 1);
}

// Issue 32: pose's options are two tables, the pose's (ImagePoseOptionFields) and the detection's
// (DetectOptionFields): each field a flag named by FlagOfField with the table's help, and a value
// below its range exit 2 with the table's message (the one Python's keywords give). Renaming a
// field renames its flag or fails here. detect takes the detection's table too.
TEST(CliPose, EveryOptionFieldIsAFlagWithItsHelpAndRange) {
  using namespace p4pcal;
  const RunResult help = P4pcal("pose --help");
  ASSERT_EQ(help.exit_code, 0);
  auto run = [&](const std::string& option) {
    return P4pcal("pose --camera " + kSet + "/camera.yaml --target checkerboard:9x6:25 --images " + kSet + "/left01.jpg " + option);
  };
  // pixel_sigma_px, min_dof_for_sigma, fallback_sigma_px, max_rms_px
  EXPECT_EQ(p4pcal::testing::ExpectFlagsOfTable(ImagePoseOptionFields(), help.output, run), 4);
  // window_fraction, min_window_px
  EXPECT_EQ(p4pcal::testing::ExpectFlagsOfTable(DetectOptionFields(), help.output, run), 2);
  const RunResult detect_help = P4pcal("detect --help");
  auto detect = [&](const std::string& option) {
    return P4pcal("detect --target checkerboard:9x6:25 --images " + kSet + "/left01.jpg --quiet " + option);
  };
  EXPECT_EQ(p4pcal::testing::ExpectFlagsOfTable(DetectOptionFields(), detect_help.output, detect), 2);
  // The choices of an enum field are the flag's: --help lists them, and another is refused by name.
  EXPECT_NE(help.output.find("--circle-centre=centroid|ellipse_fit"), std::string::npos) << help.output;
  const RunResult wrong = run("--estimator magic");
  EXPECT_EQ(wrong.exit_code, 2);
  EXPECT_NE(wrong.output.find("--estimator: 'magic' is not one of paper|closed_form|refined"), std::string::npos) << wrong.output;
}

}  // namespace
