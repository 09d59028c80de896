// SPDX-License-Identifier: Apache-2.0
// p4pcal calibrate's verdict as users and scripts meet it: the exit statuses, the camera file's
// `verdict` section, the report, and the quoted failures.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <random>
#include <string>
#include <vector>

#include <opencv2/core.hpp>
#include <yaml-cpp/yaml.h>

#include "p4pcal/base/camera.h"
#include "p4pcal/base/pose.h"
#include "p4pcal/base/target.h"
#include "p4pcal/formats/camera_file.h"
#include "p4pcal/formats/corners_file.h"
#include "calibration_scenes.h"
#include "test_cli.h"
#include "test_scenes.h"

namespace p4pcal {
namespace {

using testing::kChessboardSetExit;
using testing::P4pcal;
using testing::RunResult;
using testing::TempDir;

const std::string kSet = std::string(P4PCAL_SOURCE_DIR) + "/data/opencv-chessboard-9x6-left";

// The set (calibration_scenes.h) as a corners file; the first two views tilted by `tilt_deg`.
std::string ParallelCorners(const std::filesystem::path& dir, double tilt_deg) {
  std::mt19937_64 rng = testing::MakeRng("CliVerdictParallel");
  std::vector<CornersFileImage> images;
  for (const CalibrationView& v : testing::FrontoParallelViews(tilt_deg, rng)) images.push_back({v.name, true, v});
  const std::string path = (dir / ("parallel" + std::to_string(static_cast<int>(tilt_deg)) + ".vnl")).string();
  std::ofstream(path) << CornersFileText(images);
  return path;
}

// Before: exit 0 with fx 23960 +- 2.3e4 (opencv5) and fx 10864 +- 6266 (pinhole). Now: exit 4
// naming the focal length and the cause, no camera file; tilting two views calibrates.
TEST(CliVerdict, FrontoParallelViewsExitNamingTheFocalLength) {
  const std::filesystem::path dir = TempDir("verdict_parallel");
  const std::string parallel = ParallelCorners(dir, 0), tilted = ParallelCorners(dir, 30);
  for (const char* model : {"opencv5", "pinhole"}) {
    const std::string camera = (dir / (std::string(model) + ".yaml")).string();
    const RunResult r = P4pcal("calibrate --target checkerboard:9x6:30 --corners " + parallel +
                               " --image-size 1280x960 --model " + model + " --output " + camera);
    EXPECT_EQ(r.exit_code, 4) << model << "\n" << r.output;
    // Exactly or nearly degenerate (the corners file's rounding decides which): one exit status,
    // the focal length and the cause named either way.
    EXPECT_NE(r.output.find("do not determine"), std::string::npos) << r.output;
    EXPECT_NE(r.output.find("fx"), std::string::npos) << r.output;
    EXPECT_NE(r.output.find("parallel to the image plane"), std::string::npos) << r.output;
    EXPECT_NE(r.output.find("tilt the board"), std::string::npos) << r.output;
    EXPECT_FALSE(std::filesystem::exists(camera)) << model;
    const RunResult ok = P4pcal("calibrate --target checkerboard:9x6:30 --corners " + tilted +
                                " --image-size 1280x960 --model " + model + " --output " + camera);
    // Determined, with a camera file, but not usable yet (exit 5): two tilted views of six leave the
    // projection uncertainty above 1 px over more than half the image (opencv5), and the pinhole
    // misses the scene's distortion by more than 3 times its uncertainty.
    EXPECT_EQ(ok.exit_code, 5) << model << "\n" << ok.output;
    EXPECT_NE(ok.output.find("not usable yet"), std::string::npos) << ok.output;
    EXPECT_TRUE(std::filesystem::exists(camera)) << model;
  }
}

// Issue 30: one corner of 702 failed a set (exit 4) with "tilt the board 20-50 deg" alone, while
// the view that holds it was named only in the full verdict; here one corner of 8 of the real
// set's views (432 corners), which fail with it and calibrate without it.
// The estimated pixel sigma it inflates scales every standard deviation: the exit names the view
// and --outlier-sigma, and with --outlier-sigma 4 the same corners calibrate.
TEST(CliVerdict, AnOutlierThatFailsTheSetIsNamedWithTheCure) {
  const std::filesystem::path dir = TempDir("verdict_outlier");
  const PlanarTarget board = *MakeCheckerboardTarget(9, 6, 25);
  std::vector<CornersFileImage> images;
  for (const CalibrationView& v : testing::RealViews(board)) images.push_back({v.name, true, v});
  ASSERT_EQ(images.size(), 13u);
  images.resize(8);
  // 150 px across, inside the image: under the start's test of a view (10 x the median start RMS).
  Eigen::Vector2d& moved = images[4].view.pixels_px[20];
  moved(0) += moved(0) < 320 ? 150 : -150;
  const std::string corners = (dir / "outlier.vnl").string(), camera = (dir / "camera.yaml").string();
  std::ofstream(corners) << CornersFileText(images);
  const std::string run = "calibrate --target checkerboard:9x6:25 --corners " + corners + " --image-size 640x480 --output " + camera;
  const RunResult r = P4pcal(run);
  ASSERT_EQ(r.exit_code, 4) << r.output;
  const std::string last = r.output.substr(r.output.rfind("p4pcal calibrate:"));
  EXPECT_NE(last.find("first the outlying view " + images[4].filename), std::string::npos) << last;
  EXPECT_NE(last.find("--outlier-sigma 4"), std::string::npos) << last;
  EXPECT_FALSE(std::filesystem::exists(camera));
  const RunResult cured = P4pcal(run + " --outlier-sigma 4");
  EXPECT_EQ(cured.exit_code, kChessboardSetExit) << cured.output;
}

// --max-uncertainty: a production gate. The real set's uncertainty at its median range reaches
// 9.6 px in a corner: 1 px is not met (exit 3, every file written, the verdict a failure); 50 px is.
TEST(CliVerdict, MaxUncertaintyGatesWithItsOwnExitStatus) {
  const std::filesystem::path dir = TempDir("verdict_gate");
  const std::string camera = (dir / "cam.yaml").string();
  const std::string common = "calibrate --target checkerboard:9x6:25 --images " + kSet + " --threads 2 --output " + camera;
  RunResult r = P4pcal(common + " --max-uncertainty 1 --report " + (dir / "report").string());
  ASSERT_EQ(r.exit_code, 3) << r.output;
  EXPECT_NE(r.output.find("requirement not met"), std::string::npos) << r.output;
  // The headline says the worse failure: the residual pattern beyond the uncertainty (test_cli.h).
  EXPECT_NE(r.output.find("verdict: not usable yet"), std::string::npos) << r.output;
  const YAML::Node written = YAML::LoadFile(camera);  // FileStorage's %YAML:1.0 header is yaml-cpp's too
  EXPECT_EQ(written["verdict"]["severity"].as<std::string>(), "failure");
  bool found = false;
  for (const YAML::Node& f : written["verdict"]["findings"]) {
    if (f["check"].as<std::string>() != "projection_uncertainty") continue;
    found = true;
    EXPECT_EQ(f["severity"].as<std::string>(), "failure");
    EXPECT_EQ(f["threshold"].as<double>(), 1.0);
    EXPECT_GT(f["figure"].as<double>(), 1.0);
  }
  EXPECT_TRUE(found);
  EXPECT_TRUE(LoadCameraFile(camera).ok());  // p4pcal reads its own file with the verdict in it
  cv::FileStorage fs(camera, cv::FileStorage::READ);
  EXPECT_EQ(static_cast<std::string>(fs["verdict"]["severity"]), "failure");
  std::ifstream md(dir / "report" / "report.md");
  const std::string report((std::istreambuf_iterator<char>(md)), std::istreambuf_iterator<char>());
  EXPECT_NE(report.find("## Verdict: not usable yet"), std::string::npos) << report;

  r = P4pcal(common + " --max-uncertainty 50");  // met: the exit is the pattern's
  EXPECT_EQ(r.exit_code, kChessboardSetExit) << r.output;
  EXPECT_EQ(r.output.find("requirement not met"), std::string::npos) << r.output;
  r = P4pcal(common + " --max-uncertainty -1");
  EXPECT_EQ(r.exit_code, 2) << r.output;
  // The table's message, Python's for the same value (VerdictOptionFields): the field with its unit.
  EXPECT_NE(r.output.find("max_uncertainty_px: expected"), std::string::npos) << r.output;
}

// pose against a requirement: the seed square's Table 4 renders at 0.3 px give attitude sigmas
// of about 0.1-0.5 deg (the budget's); 5 deg is met by every image, 0.01 deg by none (exit 3).
// The table carries the translation and its sigma; a failed image's row its reason; with every
// image failed the CSV is still written, a row per image.
TEST(CliVerdict, PoseAgainstARequiredSigma) {
  const std::filesystem::path dir = TempDir("verdict_pose");
  const std::string set = std::string(P4PCAL_SOURCE_DIR) + "/data/seed-square-table4";
  const std::string images = set + "/table4_01.png " + set + "/table4_06.png " + set + "/table4_09.png";
  const std::string common = "pose --camera " + set + "/camera.yaml --target square:450:40 --images " + images + " --pixel-sigma 0.3";
  RunResult r = P4pcal(common + " --required-sigma 5,5,5 --csv " + (dir / "met.csv").string());
  ASSERT_EQ(r.exit_code, 0) << r.output;
  // Headers whole (before: sigma_az, sigma_pi, sigma_ro; no translation at all).
  for (const char* header : {"sigma_azimuth", "sigma_pitch", "sigma_roll", " tx ", "sigma_tz"}) {
    EXPECT_NE(r.output.find(header), std::string::npos) << header << "\n" << r.output;
  }
  EXPECT_NE(r.output.find("  meets"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("3 of 3 images meet the required sigma"), std::string::npos) << r.output;
  std::ifstream met(dir / "met.csv");
  std::string header, row;
  std::getline(met, header);
  std::getline(met, row);
  EXPECT_NE(header.find(",meets,message"), std::string::npos) << header;
  EXPECT_NE(row.find(",yes,"), std::string::npos) << row;

  r = P4pcal(common + " --required-sigma 0.01,0.01,0.01,1,1,1");
  EXPECT_EQ(r.exit_code, 3) << r.output;
  EXPECT_NE(r.output.find("no: sigma_"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("0 of 3 images meet the required sigma"), std::string::npos) << r.output;
  r = P4pcal(common + " --required-sigma 0.1,0");
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find("--required-sigma"), std::string::npos) << r.output;

  // Every image fails (the wrong target): the CSV is written all the same, with each one's status.
  const std::string csv = (dir / "failed.csv").string();
  r = P4pcal("pose --camera " + set + "/camera.yaml --target checkerboard:9x6:25 --images " + images +
             " --required-sigma 5,5,5 --csv " + csv);
  EXPECT_EQ(r.exit_code, 1) << r.output;
  EXPECT_NE(r.output.find("not_found"), std::string::npos) << r.output;
  std::ifstream failed(csv);
  int rows = 0;
  for (std::string line; std::getline(failed, line);) rows += line.find(",not_found,") != std::string::npos;
  EXPECT_EQ(rows, 3);
}

// p4pcal diff on the cases: the real set's odd and even views calibrated apart are
// consistent (exit 0); the full set's camera against itself with fx 0.5 % longer is not (exit 3);
// OpenCV's own published result (no covariance) is judged by p4pcal's uncertainty alone (exit 3).
TEST(CliVerdict, DiffJudgesTwoCalibrations) {
  const std::filesystem::path dir = TempDir("verdict_diff");
  std::vector<std::string> odd, even;
  for (int i = 1; i <= 14; ++i) {
    char name[32];
    std::snprintf(name, sizeof(name), "/left%02d.jpg", i);
    if (!std::filesystem::exists(kSet + name)) continue;
    (odd.size() <= even.size() ? odd : even).push_back(kSet + name);
  }
  auto calibrate = [&](const std::vector<std::string>& images, const std::string& out) {
    std::string list;
    for (const std::string& i : images) list += " " + i;
    const RunResult r = P4pcal("calibrate --quiet --target checkerboard:9x6:25 --output " + out + " --images" + list);
    ASSERT_EQ(r.exit_code, kChessboardSetExit) << r.output;  // each half's pattern too
  };
  const std::string a = (dir / "odd.yaml").string(), b = (dir / "even.yaml").string(), all = (dir / "all.yaml").string();
  calibrate(odd, a);
  calibrate(even, b);
  calibrate({kSet}, all);
  const std::string csv = (dir / "diff.csv").string(), svg = (dir / "diff.svg").string();
  RunResult r = P4pcal("diff " + a + " " + b + " --range 300 --csv " + csv + " --svg " + svg);
  EXPECT_EQ(r.exit_code, 0) << r.output;
  EXPECT_EQ(r.output.rfind("consistent within uncertainty", 0), 0u) << r.output;
  std::ifstream rows(csv);
  std::string header;
  std::getline(rows, header);
  EXPECT_EQ(header, "range_mm,col,row,x_px,y_px,dx_px,dy_px,difference_px,sigma_px,sigmas");
  int lines = 0;
  for (std::string line; std::getline(rows, line);) ++lines;
  EXPECT_EQ(lines, 2 * 32 * 24);  // at 300 mm and at infinity
  EXPECT_TRUE(std::filesystem::file_size(svg) > 1000);

  // fx 0.5 % longer, the rest of the file (covariance included) as it is.
  CameraFile camera = LoadCameraFileWithCalibration(all).value();
  camera.camera.fx_px *= 1.005;
  const std::string longer = (dir / "longer.yaml").string();
  ASSERT_TRUE(SaveCameraFile(longer, camera.camera, &*camera.calibration).ok());
  r = P4pcal("diff " + all + " " + longer);
  EXPECT_EQ(r.exit_code, 3) << r.output;
  EXPECT_NE(r.output.find("differ beyond their uncertainty"), std::string::npos) << r.output;

  // OpenCV's published result (no covariance) is judged by p4pcal's uncertainty alone: 13 px in
  // the bottom-left corner, where p4pcal's is 9.6 px (projection_diff_test.cc): beyond it.
  r = P4pcal("diff " + all + " " + kSet + "/opencv_left_intrinsics.yml");
  EXPECT_EQ(r.exit_code, 3) << r.output;
  EXPECT_NE(r.output.find("no covariance in opencv_left_intrinsics.yml: A's uncertainty alone is used"), std::string::npos)
      << r.output;

  EXPECT_EQ(P4pcal("diff " + all).exit_code, 2);
  EXPECT_EQ(P4pcal("diff " + all + " " + all + " --grid 3").exit_code, 2);
  r = P4pcal("diff " + all + " /nonexistent.yaml");
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.output.find("/nonexistent.yaml"), std::string::npos) << r.output;
}

TEST(CliVerdict, HelpDocumentsEveryExitStatus) {
  const RunResult r = P4pcal("calibrate --help");
  ASSERT_EQ(r.exit_code, 0);
  for (const char* text : {"0 calibrated", "1 nothing", "2 bad flags", "3 calibrated, but", "4 the views do not",
                           "5 calibrated, but\nnot usable yet", "--max-uncertain-share", "--max-uncertainty", "--working-range", "--keep-duplicates"}) {
    EXPECT_NE(r.output.find(text), std::string::npos) << text;
  }
  const RunResult pose = P4pcal("pose --help");
  EXPECT_NE(pose.output.find("3 with --required-sigma"), std::string::npos) << pose.output;
}

}  // namespace
}  // namespace p4pcal
