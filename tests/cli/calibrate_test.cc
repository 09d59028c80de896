// SPDX-License-Identifier: Apache-2.0
// p4pcal calibrate as users and scripts meet it, and the calibration carried into pose and budget.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <yaml-cpp/yaml.h>

#include "p4pcal/analysis/budget.h"
#include "p4pcal/analysis/design.h"
#include "p4pcal/analysis/verdict.h"
#include "p4pcal/base/camera.h"
#include "p4pcal/base/io.h"
#include "p4pcal/base/option_fields.h"
#include "p4pcal/calibration/calibration.h"
#include "p4pcal/base/pose.h"
#include "p4pcal/formats/camera_file.h"
#include "p4pcal/formats/corners_file.h"
#include "p4pcal/formats/design_file.h"
#include "calibration_scenes.h"
#include "option_table_checks.h"
#include "test_cli.h"

namespace {

using p4pcal::testing::kChessboardSetExit;
using p4pcal::testing::P4pcal;
using p4pcal::testing::RunResult;
using p4pcal::testing::TempDir;

const std::string kSet = std::string(P4PCAL_SOURCE_DIR) + "/data/opencv-chessboard-9x6-left";

std::vector<std::string> Lines(const std::string& text) {
  std::vector<std::string> lines;
  std::istringstream in(text);
  for (std::string line; std::getline(in, line);) lines.push_back(line);
  return lines;
}

void Write(const std::string& path, const std::string& text) { std::ofstream(path) << text; }

TEST(CliCalibrate, RealSetWritesEveryOutput) {
  const std::string dir = TempDir("calibrate_real").string();
  const RunResult r = P4pcal("calibrate --target checkerboard:9x6:25 --images " + kSet + " --output " + dir +
                             "/cam.yaml --csv " + dir + "/views.csv --ros " + dir + "/ros.yaml --report " + dir +
                             "/report --save-corners " + dir + "/corners.vnl --threads 2");
  ASSERT_EQ(r.exit_code, kChessboardSetExit) << r.output;
  EXPECT_NE(r.output.find("13 of 13 views"), std::string::npos) << r.output;
  // OpenCV reads the camera file; p4pcal reads its covariance.
  cv::FileStorage fs(dir + "/cam.yaml", cv::FileStorage::READ);
  ASSERT_TRUE(fs.isOpened());
  cv::Mat k, d, sd, cov;
  fs["camera_matrix"] >> k;
  fs["distortion_coefficients"] >> d;
  fs["intrinsics_std_dev"] >> sd;
  fs["intrinsics_covariance"] >> cov;
  EXPECT_EQ(k.rows, 3);
  EXPECT_EQ(d.total(), 5u);
  EXPECT_EQ(sd.total(), 9u);
  EXPECT_EQ(cov.rows, 9);
  EXPECT_EQ(static_cast<int>(fs["n_points"]), 13 * 54);
  EXPECT_NEAR(static_cast<double>(fs["avg_reprojection_error"]), 0.1765, 5e-4);
  const p4pcal::CameraFile cam = p4pcal::LoadCameraFileWithCalibration(dir + "/cam.yaml").value();
  ASSERT_TRUE(cam.calibration.has_value());
  EXPECT_EQ(cam.calibration->intrinsics_names.size(), 9u);
  // The ROS file parses as a camera file with the same intrinsics.
  const p4pcal::Intrinsics ros = p4pcal::LoadCameraFile(dir + "/ros.yaml").value();
  EXPECT_EQ(ros.fx_px, cam.camera.fx_px);
  EXPECT_EQ(ros.distortion.k3, cam.camera.distortion.k3);
  EXPECT_EQ(YAML::LoadFile(dir + "/ros.yaml")["distortion_model"].as<std::string>(), "plumb_bob");
  // The views CSV: the exact header, one row per image.
  const std::vector<std::string> csv = Lines(p4pcal::ReadFile(dir + "/views.csv").value());
  ASSERT_EQ(csv.size(), 14u);
  EXPECT_EQ(csv[0], "image,status,n_points,n_outliers,rms_px,azimuth_deg,pitch_deg,roll_deg,tx_mm,ty_mm,tz_mm,message");
  EXPECT_NE(csv[1].find("left01.jpg,ok,54,0,"), std::string::npos) << csv[1];
  // The report: every picture linked from report.md, each an SVG, and all inline in report.html
  // (tests/formats/report_browser_test.py opens it in Chromium).
  const std::string md = p4pcal::ReadFile(dir + "/report/report.md").value();
  const std::string html = p4pcal::ReadFile(dir + "/report/report.html").value();
  EXPECT_EQ(html.rfind("<!DOCTYPE html>", 0), 0u);
  for (const char* name : {"residuals.svg", "residuals_worst_views.svg", "residual_histogram.svg", "coverage.svg",
                           "projection_uncertainty.svg", "projection_uncertainty_infinity.svg", "distortion.svg",
                           "view_rms.svg", "residual_pattern.svg", "board_poses.svg", "residual_directions.svg"}) {
    EXPECT_NE(html.find(std::string("(") + name + ")</figcaption>"), std::string::npos) << name;
    EXPECT_NE(md.find(name), std::string::npos) << name;
    EXPECT_EQ(p4pcal::ReadFile(dir + "/report/" + name).value().rfind("<svg", 0), 0u) << name;
  }
  // The figures' content is checked on the parsed SVG by tests/formats/report_browser_test.py.
  // Issue 30: "--model" was broken across lines in report.html: each flag with its value is
  // one code span that does not wrap (the real set's residual pattern advises opencv8).
  EXPECT_NE(html.find("<code class=\"flag\">--model opencv8</code>"), std::string::npos);
  EXPECT_NE(html.find("code.flag{white-space:nowrap}"), std::string::npos);
  // The saved corners calibrate to the same camera.
  const RunResult again = P4pcal("calibrate --target checkerboard:9x6:25 --corners " + dir +
                                 "/corners.vnl --image-size 640x480 --output " + dir + "/cam2.yaml");
  ASSERT_EQ(again.exit_code, kChessboardSetExit) << again.output;
  const p4pcal::Intrinsics cam2 = p4pcal::LoadCameraFile(dir + "/cam2.yaml").value();
  EXPECT_NEAR(cam2.fx_px, cam.camera.fx_px, 1e-6);
  EXPECT_NEAR(cam2.distortion.k1, cam.camera.distortion.k1, 1e-8);
}

TEST(CliCalibrate, FailedViewsAreListedAndTheRestCalibrates) {
  const std::string dir = TempDir("calibrate_failed").string();
  for (const char* name : {"left01.jpg", "left02.jpg", "left03.jpg", "left04.jpg"}) {
    std::filesystem::copy_file(kSet + "/" + name, dir + "/" + name);
  }
  cv::imwrite(dir + "/blank.png", cv::Mat(480, 640, CV_8U, cv::Scalar(128)));
  Write(dir + "/broken.png", "not an image");
  const RunResult r = P4pcal("calibrate --target checkerboard:9x6:25 --images " + dir + " --output " + dir +
                             "/cam.yaml --csv " + dir + "/v.csv");
  // Four views of the set: opencv5's pattern is there (p 1e-6), but its miss, 0.23 px, is within 3
  // times their larger projection uncertainty: a warning, "usable, with warnings", exit 0.
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("blank.png: not_found"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("broken.png: unreadable"), std::string::npos) << r.output;
  const std::string csv = p4pcal::ReadFile(dir + "/v.csv").value();
  EXPECT_NE(csv.find("blank.png,not_found,0,0,"), std::string::npos) << csv;
  EXPECT_NE(r.output.find("4 of 6 views"), std::string::npos) << r.output;
}

// A degenerate set as a corners file: 5 views of a synthetic camera (f 500 px, 640 x 480), every
// one parallel to the image plane, named p0.png .. p4.png.
std::string ParallelCorners() {
  std::ostringstream parallel;
  parallel << "# filename x y level\n";
  for (int v = 0; v < 5; ++v) {
    const double z = 600 + 50 * v, c = std::cos(0.3 * v), s = std::sin(0.3 * v);
    for (int row = 0; row < 6; ++row) {
      for (int col = 0; col < 9; ++col) {
        const double x = col * 25.0 - 100, y = row * 25.0 - 62;
        parallel << "p" << v << ".png " << 500 * (c * x - s * y) / z + 320 << " " << 500 * (s * x + c * y) / z + 240 << " 0\n";
      }
    }
  }
  return parallel.str();
}

// The same corners file with only the first row (9 points) of each 9 x 6 view: collinear points.
std::string FirstRowOnly(const std::string& corners) {
  std::ostringstream row;
  row << "# filename x y level\n";
  int index = 0;
  for (const std::string& line : Lines(corners)) {
    if (line[0] == '#') continue;
    row << (index++ % 54 < 9 ? line : line.substr(0, line.rfind(' ')) + " -") << "\n";
  }
  return row.str();
}

// The same corners file with its images' names under `dir`.
std::string InDirectory(const std::string& corners, const std::string& dir) {
  std::ostringstream here;
  here << "# filename x y level\n";
  for (const std::string& line : Lines(corners)) {
    if (line[0] != '#') here << dir << "/" << line << "\n";
  }
  return here.str();
}

TEST(CliCalibrate, BadInputIsRefusedWithItsReason) {
  const std::string dir = TempDir("calibrate_bad").string();
  const std::string out = " --output " + dir + "/cam.yaml";
  // Fewer than 3 usable views.
  RunResult r = P4pcal("calibrate --target checkerboard:9x6:25 --images " + kSet + "/left01.jpg " + kSet +
                       "/left02.jpg" + out);
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.output.find("at least 3"), std::string::npos) << r.output;
  EXPECT_FALSE(std::filesystem::exists(dir + "/cam.yaml"));
  // Images of different sizes.
  cv::Mat big = cv::imread(kSet + "/left03.jpg");
  cv::resize(big, big, cv::Size(800, 600));
  cv::imwrite(dir + "/big.png", big);
  r = P4pcal("calibrate --target checkerboard:9x6:25 --images " + kSet + " " + dir + "/big.png" + out);
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.output.find("big.png: image is 800x600"), std::string::npos) << r.output;
  // A malformed corners file names its line.
  Write(dir + "/c.vnl", "# filename x y level\na.png 1 2 0\na.png 3 x 0\n");
  r = P4pcal("calibrate --target checkerboard:9x6:25 --corners " + dir + "/c.vnl --image-size 640x480" + out);
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.output.find("c.vnl:3:"), std::string::npos) << r.output;
  // A model flag that fixes everything.
  r = P4pcal("calibrate --target checkerboard:9x6:25 --images " + kSet + " --model pinhole --fix fx,cx,cy --fix-aspect-ratio" + out);
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.output.find("held fixed"), std::string::npos) << r.output;
  // A degenerate set: every view parallel to the image plane (corners of a synthetic camera).
  Write(dir + "/parallel.vnl", ParallelCorners());
  r = P4pcal("calibrate --target checkerboard:9x6:25 --corners " + dir + "/parallel.vnl --image-size 640x480" + out);
  EXPECT_EQ(r.exit_code, 4);  // the views do not determine the calibration (calibrate --help)
  EXPECT_NE(r.output.find("degenerate"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("fx"), std::string::npos) << r.output;
  // Collinear points: only the first row of every view.
  Write(dir + "/row.vnl", FirstRowOnly(p4pcal::ReadFile(dir + "/parallel.vnl").value()));
  r = P4pcal("calibrate --target checkerboard:9x6:25 --corners " + dir + "/row.vnl --image-size 640x480" + out);
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.output.find("collinear"), std::string::npos) << r.output;
  // --corners without --image-size: the size is read from the file's first image that is here
  // (issue 30); none is here (p0.png ...): an error saying so.
  r = P4pcal("calibrate --target checkerboard:9x6:25 --corners " + dir + "/parallel.vnl" + out);
  EXPECT_EQ(r.exit_code, 1) << r.output;
  EXPECT_NE(r.output.find("parallel.vnl needs --image-size WIDTHxHEIGHT: none of its 5 images (p0.png, ...) is here"),
            std::string::npos) << r.output;
  Write(dir + "/here.vnl", InDirectory(p4pcal::ReadFile(dir + "/parallel.vnl").value(), dir));
  cv::imwrite(dir + "/p0.png", cv::Mat(480, 640, CV_8U, cv::Scalar(0)));
  r = P4pcal("calibrate --target checkerboard:9x6:25 --corners " + dir + "/here.vnl" + out);
  EXPECT_EQ(r.exit_code, 4) << r.output;  // read as 640x480, and then the degenerate views, as with --image-size
  // An output that cannot be written is refused before any work.
  r = P4pcal("calibrate --target checkerboard:9x6:25 --images " + kSet + " --output /nonexistent/cam.yaml");
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.output.find("/nonexistent"), std::string::npos) << r.output;
}

TEST(CliCalibrate, BadFlagsAreUsageErrorsAndHelpNamesEveryFlag) {
  const std::string out = " --output " + TempDir("calibrate_flags").string() + "/cam.yaml";
  EXPECT_EQ(P4pcal("calibrate --target checkerboard:9x6:25 --images " + kSet + " --model fishy" + out).exit_code, 2);
  EXPECT_EQ(P4pcal("calibrate --target checkerboard:9x6:25 --images " + kSet + " --fix k9" + out).exit_code, 2);
  EXPECT_EQ(P4pcal("calibrate --target checkerboard:9x6:25 --corners x.vnl --image-size 640" + out).exit_code, 2);
  EXPECT_EQ(P4pcal("calibrate --target checkerboard:9x6:25 --images " + kSet).exit_code, 2);
  EXPECT_EQ(P4pcal("calibrate --target checkerboard:9x6:25 --images " + kSet + " --outlier-sigma 0.5" + out).exit_code, 2);
  const RunResult help = P4pcal("calibrate --help");
  EXPECT_EQ(help.exit_code, 0);
  for (const char* flag : {"--model", "--fix-aspect-ratio", "--fix-principal-point", "--zero-tangent", "--fix",
                           "--outlier-sigma", "--pixel-sigma", "--csv", "--report", "--threads", "--detector",
                           "--corners", "--image-size", "--board-warp", "--ros"}) {
    EXPECT_NE(help.output.find(flag), std::string::npos) << flag;
  }
}

// Issue 32: the options are one table (CalibrateOptionFields, and the verdict's thresholds,
// VerdictOptionFields): each field's flag is its name without the unit, with '-' (FlagOfField), its
// --help line the table's help, and a value outside its range the table's message, "NAME: expected
// MEANING, got VALUE", exit 2. The test walks the tables, so renaming a field renames its flag and
// help line or fails here (and Python's keyword: tests/python/test_calibrate.py, which compares the
// two messages).
TEST(CliCalibrate, EveryOptionFieldIsAFlagWithItsHelpAndRange) {
  using namespace p4pcal;
  const RunResult help = P4pcal("calibrate --help");
  ASSERT_EQ(help.exit_code, 0);
  const std::string out = " --output " + TempDir("calibrate_fields").string() + "/cam.yaml";
  auto run = [&](const std::string& option) {
    return P4pcal("calibrate --target checkerboard:9x6:25 --images " + kSet + " " + option + out);
  };
  // outlier_sigma, pixel_sigma_px, the iteration and grid counts, working_range_mm
  EXPECT_GE(p4pcal::testing::ExpectFlagsOfTable(CalibrateOptionFields(), help.output, run, {"model", "spline_start"}), 7);
  // every number of the verdict's ten
  EXPECT_EQ(p4pcal::testing::ExpectFlagsOfTable(VerdictOptionFields(), help.output, run), 10);
}

TEST(CliCalibrate, PoseCarriesTheIntrinsicsCovariance) {
  const std::string dir = TempDir("calibrate_pose").string();
  ASSERT_EQ(P4pcal("calibrate --target checkerboard:9x6:25 --images " + kSet + " --output " + dir + "/cam.yaml").exit_code, kChessboardSetExit);
  const std::string pose = "pose --camera " + dir + "/cam.yaml --target checkerboard:9x6:25 --images " + kSet +
                           "/left01.jpg --pixel-sigma 0.2 ";
  ASSERT_EQ(P4pcal(pose + "--output " + dir + "/with.yaml --csv " + dir + "/with.csv").exit_code, 0);
  ASSERT_EQ(P4pcal(pose + "--intrinsics-covariance off --output " + dir + "/without.yaml").exit_code, 0);
  const YAML::Node with = YAML::LoadFile(dir + "/with.yaml")["images"][0];
  const YAML::Node without = YAML::LoadFile(dir + "/without.yaml")["images"][0];
  ASSERT_TRUE(with["covariance_intrinsics"].IsDefined());
  EXPECT_FALSE(without["covariance_intrinsics"].IsDefined());
  for (int i = 0; i < 6; ++i) {
    for (int j = 0; j < 6; ++j) {
      const double total = with["covariance"][i][j].as<double>();
      const double parts = with["covariance_pixels"][i][j].as<double>() + with["covariance_intrinsics"][i][j].as<double>();
      EXPECT_NEAR(total, parts, 1e-12 * (std::abs(total) + 1e-12));
      EXPECT_EQ(with["covariance_pixels"][i][j].as<double>(), without["covariance"][i][j].as<double>());
    }
    // The intrinsics add variance to every quantity.
    EXPECT_GT(with["covariance"][i][i].as<double>(), without["covariance"][i][i].as<double>());
  }
  // The CSV's sigma columns are the total.
  const std::vector<std::string> csv = Lines(p4pcal::ReadFile(dir + "/with.csv").value());
  std::vector<std::string> fields;
  std::stringstream row(csv[1]);
  for (std::string f; std::getline(row, f, ',');) fields.push_back(f);
  EXPECT_NEAR(std::stod(fields[9]), std::sqrt(with["covariance"][0][0].as<double>()), 1e-9);
}

// The splined model on the real set (issue 31): the pattern every parametric model leaves (opencv5:
// F 3.66, p 2e-19) is gone (measured F 1.21, p 0.12), the F test against its opencv8 start says the
// spline is needed, the file holds the grid and knots, pose reads it; the formats that cannot
// represent it and a grid mrcal cannot name are refused by name.
TEST(CliCalibrate, SplinedModelOnTheRealSet) {
  const std::string dir = TempDir("calibrate_splined").string();
  const std::string calibrate = "calibrate --target checkerboard:9x6:25 --images " + kSet + " --output " + dir + "/sp.yaml ";
  const RunResult r = P4pcal(calibrate + "--model splined --mrcal " + dir + "/sp.cameramodel");
  ASSERT_EQ(r.exit_code, 0) << r.output;  // usable, with warnings: the uncertainty in the rim the views do not reach
  EXPECT_NE(r.output.find("splined grid LENSMODEL_SPLINED_STEREOGRAPHIC_order=3_Nx=7_Ny=6_fov_x_deg=82 "
                          "(--model splined:3:7:6:82), 42 knots (84 parameters); core held at the opencv8 fit"),
            std::string::npos)
      << r.output;
  const YAML::Node file = YAML::Load(p4pcal::ReadFile(dir + "/sp.yaml").value().substr(10));  // past %YAML:1.0 ---
  EXPECT_EQ(file["model"].as<std::string>(), "splined");
  EXPECT_EQ(file["splined_knots"]["cols"].as<int>(), 84);
  EXPECT_FALSE(file["distortion_coefficients"].IsDefined());
  std::string pattern, terms;
  for (const YAML::Node& f : file["verdict"]["findings"]) {
    if (f["check"].as<std::string>() == "residual_pattern") pattern = f["severity"].as<std::string>();
    if (f["check"].as<std::string>() == "distortion_terms") terms = f["severity"].as<std::string>() + " " + f["figure"].as<std::string>();
  }
  EXPECT_EQ(pattern, "ok");
  EXPECT_EQ(terms.rfind("ok ", 0), 0u) << terms;  // the spline fits better than opencv8 (p 3e-23)
  const RunResult pose = P4pcal("pose --camera " + dir + "/sp.yaml --target checkerboard:9x6:25 --images " + kSet + "/left01.jpg");
  EXPECT_EQ(pose.exit_code, 0) << pose.output;
  // The file holds the knots and their covariance (84 x 84 beside the core's held 4 x 4); mrcal's
  // file holds none, so diff uses the p4pcal file's alone (it said "5.9e9 sigma" from the held
  // core's zero covariance once, and "no covariance in either" while the knots' was not written).
  EXPECT_EQ(file["splined_knots_covariance"]["rows"].as<int>(), 84);
  const RunResult diff = P4pcal("diff " + dir + "/sp.yaml " + dir + "/sp.cameramodel");
  EXPECT_EQ(diff.exit_code, 0) << diff.output;
  EXPECT_NE(diff.output.find("no covariance in sp.cameramodel: A's uncertainty alone is used"), std::string::npos) << diff.output;
  const RunResult ros = P4pcal(calibrate + "--model splined --ros " + dir + "/ros.yaml");
  EXPECT_EQ(ros.exit_code, 2);
  EXPECT_NE(ros.output.find("--ros: ROS camera_info has no splined model"), std::string::npos) << ros.output;
  const RunResult fov = P4pcal(calibrate + "--model splined:3:7:6:81.5");
  EXPECT_EQ(fov.exit_code, 2);
  EXPECT_NE(fov.output.find("fov_x_deg: must be a whole number of degrees"), std::string::npos) << fov.output;
  const RunResult grid = P4pcal(calibrate + "--model splined:3:7");
  EXPECT_EQ(grid.exit_code, 2);
  EXPECT_NE(grid.output.find("a splined grid is splined:ORDER:NX:NY:FOV_DEG"), std::string::npos) << grid.output;
}

// A splined camera goes where a camera goes: a design's `camera: {file: ...}` takes its file, and
// simulate and budget run on it; render draws through it. (The synthetic 1280 x 960 lens of
// calibration_scenes.h with random knots of 0.01 in u: a splined lens a design section cannot state.)
TEST(CliCalibrate, SplinedCameraInDesignsAndRenders) {
  const std::string dir = TempDir("calibrate_splined_design").string();
  p4pcal::Intrinsics camera = p4pcal::testing::SyntheticCamera();
  camera.lens = p4pcal::LensModel::kSplined;
  camera.distortion = {};
  const p4pcal::SplinedModel grid{3, 10, 8, 90};
  std::vector<double> knots(2 * grid.nx * grid.ny);
  for (size_t i = 0; i < knots.size(); ++i) knots[i] = 0.01 * std::sin(1.7 * static_cast<double>(i));
  camera.spline = std::make_shared<const p4pcal::SplineSurface>(p4pcal::SplineSurface{grid, knots});
  ASSERT_TRUE(p4pcal::SaveCameraFile(dir + "/sp.yaml", camera, nullptr).ok());
  std::ofstream(dir + "/design.yaml") << "camera: {file: " << dir << "/sp.yaml}\n"
                                         "target: {type: checkerboard, cols: 9, rows: 6, pitch_mm: 30}\n"
                                         "nominal:\n  translation_mm: [0, 0, 600]\n  attitudes_deg: [[20, 10, 5]]\n"
                                         "errors: {image_noise_px: 0.3}\n";
  const p4pcal::SystemDesign design = p4pcal::LoadSystemDesign(dir + "/design.yaml").value();
  ASSERT_TRUE(design.camera.spline);
  EXPECT_EQ(design.camera.spline->knots, knots);
  const RunResult simulate = P4pcal("simulate --config " + dir + "/design.yaml --trials 200 --estimators refined --csv " + dir + "/s.csv");
  EXPECT_EQ(simulate.exit_code, 0) << simulate.output;
  EXPECT_NE(simulate.output.find("the budget is within +-10 % of Monte Carlo (mc_rms / predicted) on "), std::string::npos)
      << simulate.output;
  const RunResult budget = P4pcal("budget --config " + dir + "/design.yaml --estimators refined");
  EXPECT_EQ(budget.exit_code, 0) << budget.output;
  const RunResult render = P4pcal("render --config " + dir + "/design.yaml --output-dir " + dir + "/render");
  EXPECT_EQ(render.exit_code, 0) << render.output;
  const p4pcal::Intrinsics rendered = p4pcal::LoadCameraFile(dir + "/render/camera.yaml").value();  // for p4pcal pose
  ASSERT_TRUE(rendered.spline);
  EXPECT_EQ(rendered.spline->knots, knots);
  // Beside a camera file the section's other keys are an error naming the key.
  std::ofstream(dir + "/both.yaml") << "camera: {file: " << dir << "/sp.yaml, fx_px: 1000}\n"
                                       "target: {type: square, side_mm: 450}\nnominal: {translation_mm: [0, 0, 2000]}\n";
  const RunResult both = P4pcal("budget --config " + dir + "/both.yaml");
  EXPECT_EQ(both.exit_code, 1) << both.output;
  EXPECT_NE(both.output.find("camera: file: a camera file replaces the section's other keys"), std::string::npos) << both.output;
}

TEST(CliCalibrate, BudgetTakesMeasuredIntrinsicErrors) {
  const std::string dir = TempDir("calibrate_budget").string();
  ASSERT_EQ(P4pcal("calibrate --target checkerboard:9x6:25 --images " + kSet + " --output " + dir + "/cam.yaml").exit_code, kChessboardSetExit);
  // The 640 x 480 camera's sigmas (px) are not the seed's 4096 x 4096 camera's: refused, naming both
  // (issue 22: they were applied without a word).
  const RunResult mismatch = P4pcal("budget --camera " + dir + "/cam.yaml --estimators refined");
  EXPECT_EQ(mismatch.exit_code, 1) << mismatch.output;
  EXPECT_NE(mismatch.output.find("a 640 x 480 px camera, the design's is 4096 x 4096 px"), std::string::npos) << mismatch.output;
  // A design of that camera's size: the seed's rig with a 640 x 480 sensor (f 636 px).
  std::ofstream(dir + "/vga.yaml") << "camera:\n  focal_length_mm: 3.5\n  pixel_size_um: [5.5, 5.5]\n"
                                      "  principal_point_px: [320, 240]\n  resolution_px: [640, 480]\n"
                                      "target:\n  type: square\n  side_mm: 450\n"
                                      "nominal:\n  translation_mm: [100, 100, 2000]\n  attitudes_deg: [[0, 0, 0]]\n";
  const RunResult r = P4pcal("budget --config " + dir + "/vga.yaml --camera " + dir + "/cam.yaml --estimators refined --csv " +
                             dir + "/b.csv");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("measured by the calibration"), std::string::npos) << r.output;
  // Against the library with those error sizes.
  const p4pcal::CameraFile cam = p4pcal::LoadCameraFileWithCalibration(dir + "/cam.yaml").value();
  p4pcal::SystemDesign seed = p4pcal::LoadSystemDesign(dir + "/vga.yaml").value();
  p4pcal::SetIntrinsicErrorsFromCovariance(cam.camera, cam.calibration->FullCovariance(), &seed.errors);
  const double sd_cx = std::sqrt(cam.calibration->FullCovariance()(2, 2));
  EXPECT_EQ(seed.errors.principal_point_px(0), sd_cx);
  const p4pcal::Pose pose = p4pcal::Pose::FromAttitude(seed.attitudes[0], seed.translation_mm);
  const p4pcal::Budget b = p4pcal::ComputeBudget(p4pcal::Estimator::kRefined, seed.camera, seed.target, pose, seed.errors).value();
  const std::string csv = p4pcal::ReadFile(dir + "/b.csv").value();
  const std::string expected = ",tx,principal_point," +
                               p4pcal::FormatNumber(b.term(p4pcal::BudgetSource::kPrincipalPoint).first_order(3));
  EXPECT_NE(csv.find(expected), std::string::npos) << expected;
  // A camera file without a covariance is refused.
  const RunResult plain = P4pcal("budget --camera " + kSet + "/camera.yaml");
  EXPECT_EQ(plain.exit_code, 1);
  EXPECT_NE(plain.output.find("intrinsics_covariance: missing"), std::string::npos) << plain.output;
}

TEST(CornersFile, ParsesMrcalsFormatAndNamesBadLines) {
  const std::string text =
      "# filename x y level\n"
      "a.png 1 2 0\na.png 3 4 1\na.png - - -\na.png 7 8 -\n"
      "b.png - - -\n"
      "c.png 1.5 2.5\nc.png 3 4\nc.png 5 6\nc.png 7 8\n";
  const auto images = p4pcal::ParseCornersFile(text, "c.vnl", 4).value();
  ASSERT_EQ(images.size(), 3u);
  EXPECT_TRUE(images[0].detected);
  EXPECT_EQ(images[0].view.relative_sigma, (std::vector<double>{1, 2, 0, 0}));
  EXPECT_EQ(images[0].view.pixels_px[1], Eigen::Vector2d(3, 4));
  EXPECT_FALSE(images[1].detected);
  EXPECT_EQ(images[2].view.pixels_px[0], Eigen::Vector2d(1.5, 2.5));
  // Written and read back.
  const auto back = p4pcal::ParseCornersFile(p4pcal::CornersFileText(images), "w", 4).value();
  EXPECT_EQ(back[0].view.relative_sigma, images[0].view.relative_sigma);
  EXPECT_EQ(back[2].view.pixels_px[3], images[2].view.pixels_px[3]);
  const std::vector<std::pair<std::string, std::string>> bad = {
      {"a.png 1 2 0\na.png 1 2 0 9\n", "c.vnl:2: expected"},
      {"a.png 1 2 0\na.png 1 2 0\na.png 1 2 0\n", "has 3 corners"},
      {"a.png 1 2 0\na.png 1 2 0\na.png 1 2 0\na.png 1 2 0\nb.png - - -\na.png 1 2 0\n", "c.vnl:6: image a.png appears in two"},
      {"a.png 1 2 0\na.png 1 2 0\na.png 1 2 0\na.png 1 2 0\na.png 1 2 0\n", "c.vnl:5: image a.png has more than 4"},
      {"a.png 1 2 -3\n", "c.vnl:1: level"},
      {"a.png 1 nan 0\n", "c.vnl:1: x and y"},
      {"# only a comment\n", "no corners"},
  };
  for (const auto& [input, expected] : bad) {
    const auto r = p4pcal::ParseCornersFile(input, "c.vnl", 4);
    ASSERT_FALSE(r.ok()) << input;
    EXPECT_NE(r.status().message().find(expected), std::string::npos) << r.status().message();
  }
}

}  // namespace
