// SPDX-License-Identifier: Apache-2.0
// simulate and compare-targets as users and scripts meet them.
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <sstream>
#include <string>
#include <sys/wait.h>

#include "p4pcal/base/io.h"
#include "test_cli.h"
#include "p4pcal/analysis/simulate.h"

namespace {

using p4pcal::testing::P4pcal;
using p4pcal::testing::RunResult;
using p4pcal::testing::TempDir;

TEST(CliSimulate, CsvHeaderAndReproducibility) {
  const std::string dir = TempDir("simulate").string();
  const RunResult a = P4pcal("simulate --trials 200 --estimators paper --threads 1 --csv " + dir + "/a.csv");
  ASSERT_EQ(a.exit_code, 0) << a.output;
  const RunResult b = P4pcal("simulate --trials 200 --estimators paper --threads 2 --csv " + dir + "/b.csv");
  ASSERT_EQ(b.exit_code, 0) << b.output;
  const std::string csv = p4pcal::ReadFile(dir + "/a.csv").value();
  EXPECT_EQ(csv.substr(0, csv.find('\n')),
            "estimator,n_points,azimuth_deg,pitch_deg,roll_deg,quantity,source,noise_model,trials,"
            "predicted,mc_mean,mc_std,mc_max_abs,unit,mc_rms,mc_rms_over_predicted,predicted_bias");
  EXPECT_EQ(csv, p4pcal::ReadFile(dir + "/b.csv").value());
  // 9 attitudes x 6 sources x 6 quantities + header.
  EXPECT_EQ(std::count(csv.begin(), csv.end(), '\n'), 9 * 6 * 6 + 1);
  EXPECT_NE(csv.find(",image_noise,gaussian,200,"), std::string::npos);
}

// Like with like (issue 18): the seed's total rows predict 20.1 mm for tz beside an mc_std of
// 0.45 mm, because the prediction includes the systematic sources' bias (18 mm), which Monte
// Carlo shows in mc_mean. Each row now carries mc_rms = sqrt(mc_mean^2 + mc_std^2) (checked here
// against its own columns to the 17 digits FormatNumber writes: 1e-12 relative), the ratio, and
// the bias share; the terminal table shows all six quantities with units, marks the rows whose
// prediction includes a bias, and ends with one summary line.
TEST(CliSimulate, RowsCompareLikeWithLike) {
  const std::string dir = TempDir("simulate_rms").string();
  const RunResult r = P4pcal("simulate --trials 300 --estimators paper --threads 2 --csv " + dir + "/s.csv");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("total*"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find(" tz       mm "), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("the budget is within +-10 % of Monte Carlo (mc_rms / predicted) on "), std::string::npos);
  std::istringstream csv(p4pcal::ReadFile(dir + "/s.csv").value());
  std::string line;
  std::getline(csv, line);
  int totals = 0;
  while (std::getline(csv, line)) {
    std::vector<std::string> f;
    std::stringstream fields(line);
    for (std::string x; std::getline(fields, x, ',');) f.push_back(x);
    ASSERT_GE(f.size(), 16u) << line;
    const double predicted = std::stod(f[9]), mean = std::stod(f[10]), sd = std::stod(f[11]), rms = std::stod(f[14]);
    EXPECT_NEAR(rms, std::hypot(mean, sd), 1e-12 * (rms + 1e-300)) << line;
    if (f[6] != "total" || f[5] != "tz") continue;
    ++totals;
    const double bias = std::stod(f[16]);
    EXPECT_GT(std::abs(bias), 10.0) << line;       // the seed's 18 mm of systematic tz error
    EXPECT_GT(predicted / sd, 10.0) << line;       // the issue's "50x off"
    EXPECT_NEAR(std::stod(f[15]), rms / predicted, 1e-12) << line;
    // Like with like: within 20 %. The total is the RSS of the sources (eq. 22), Monte Carlo's
    // the signed sum of their biases: where they partly cancel the RSS is larger (0.88-0.90 here).
    EXPECT_GT(rms / predicted, 0.8) << line;
  }
  EXPECT_EQ(totals, 9);
}

TEST(CliSimulate, FlagsAreChecked) {
  EXPECT_EQ(P4pcal("simulate --help").exit_code, 0);
  EXPECT_NE(P4pcal("simulate --help").output.find("--noise-model"), std::string::npos);
  EXPECT_EQ(P4pcal("simulate --noise-model laplace").exit_code, 2);
  EXPECT_EQ(P4pcal("simulate --trials 1").exit_code, 2);
  EXPECT_EQ(P4pcal("simulate --trials many").exit_code, 2);
  EXPECT_EQ(P4pcal("simulate --config /nonexistent.yaml").exit_code, 1);
}

// A board larger than the field of view (issue 19): budget and simulate refused it, naming the
// first point outside the image; with a visibility they study the points seen.
TEST(CliSimulate, VisibilityStudiesAPartlySeenBoard) {
  const std::string dir = TempDir("visibility").string();
  const std::string design =
      "camera: {fx_px: 1000, fy_px: 1000, principal_point_px: [499.5, 399.5], resolution_px: [1000, 800]}\n"
      "target: {type: checkerboard, cols: 11, rows: 8, pitch_mm: 50}\n"
      "nominal: {translation_mm: [310, 20, 1000], attitudes_deg: [[0, 0, 0], [10, 20, -15]]}\n"
      "errors: {image_noise_px: 0.3}\nestimators: [closed_form, refined]\n";
  ASSERT_TRUE(p4pcal::WriteFileAtomically(dir + "/wide.yaml", design).ok());
  const std::string config = " --config " + dir + "/wide.yaml";
  const RunResult whole = P4pcal("budget" + config);
  EXPECT_EQ(whole.exit_code, 1) << whole.output;
  EXPECT_NE(whole.output.find("target point 10 (id 9) images at (1009.5, 244.5) px"), std::string::npos) << whole.output;
  const RunResult seen = P4pcal("budget" + config + " --visibility in_image --output " + dir + "/b.yaml");
  ASSERT_EQ(seen.exit_code, 0) << seen.output;
  // u = X + 310 + 499.5 <= 999.5 px: the columns X = -250 .. 150 mm (9 of 11) of all 8 rows at (0, 0, 0).
  EXPECT_NE(seen.output.find("refined, 72 points of 88 seen (ids 0-8,11-19,22-30,33-41,44-52,55-63,66-74,77-85)"), std::string::npos) << seen.output;
  const std::string yaml = p4pcal::ReadFile(dir + "/b.yaml").value();
  EXPECT_NE(yaml.find("target_points: 88"), std::string::npos) << yaml;
  const RunResult simulated = P4pcal("simulate" + config + " --visibility in_image --trials 300 --estimators refined");
  ASSERT_EQ(simulated.exit_code, 0) << simulated.output;
  EXPECT_NE(simulated.output.find("72 of the target's 88 points seen at this attitude (ids 0-8,11-19,"), std::string::npos)
      << simulated.output;
  const RunResult listed = P4pcal("budget" + config + " --visibility points:0-3,11-14 --estimators refined");
  EXPECT_EQ(listed.exit_code, 0) << listed.output;
  const RunResult bad = P4pcal("simulate" + config + " --visibility sometimes");
  EXPECT_EQ(bad.exit_code, 2) << bad.output;
  EXPECT_NE(bad.output.find("--visibility: 'sometimes': expected all, in_image"), std::string::npos) << bad.output;
  const RunResult off = P4pcal("budget" + config + " --visibility points:0-88");
  EXPECT_EQ(off.exit_code, 1) << off.output;
  EXPECT_NE(off.output.find("--visibility: point id 88 is not on the target"), std::string::npos) << off.output;
}

TEST(CliCompareTargets, WritesMarkdownAndSvg) {
  const std::string dir = TempDir("compare").string();
  const RunResult r = P4pcal("compare-targets --config " P4PCAL_SOURCE_DIR
                             "/data/beyond_four_points.yaml --trials 100 --markdown " + dir +
                             "/b.md --svg " + dir + "/b.svg");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const std::string md = p4pcal::ReadFile(dir + "/b.md").value();
  EXPECT_NE(md.find("| 88 | checkerboard 11x8"), std::string::npos);
  EXPECT_NE(md.find("## Scaling"), std::string::npos);
  EXPECT_EQ(p4pcal::ReadFile(dir + "/b.svg").value().rfind("<svg", 0), 0u);
  // The report describes the design it was given, not "the seed's rig" whatever --config named
  // (issue 9): another camera in another file is named and its focal length reported.
  const std::string other = p4pcal::ReadFile(P4PCAL_SOURCE_DIR "/data/beyond_four_points.yaml").value();
  const size_t f = other.find("focal_length_mm:");
  ASSERT_NE(f, std::string::npos);
  const std::string changed = other.substr(0, f) + "focal_length_mm: 20 #" + other.substr(f + 16);
  ASSERT_TRUE(p4pcal::WriteFileAtomically(dir + "/other_rig.yaml", changed).ok());
  const RunResult o = P4pcal("compare-targets --config " + dir + "/other_rig.yaml --trials 50 --markdown " + dir + "/o.md");
  ASSERT_EQ(o.exit_code, 0) << o.output;
  const std::string other_md = p4pcal::ReadFile(dir + "/o.md").value();
  EXPECT_EQ(other_md.find("seed's rig"), std::string::npos);
  EXPECT_NE(other_md.find("of the design `" + dir + "/other_rig.yaml`"), std::string::npos);
  EXPECT_NE(other_md.find("f = 3636.36 px"), std::string::npos) << other_md.substr(0, 600);  // 20 mm / 5.5 um
  EXPECT_EQ(P4pcal("compare-targets").exit_code, 2);
  // The seed design has no alternative targets.
  const RunResult none = P4pcal("compare-targets --config " P4PCAL_SOURCE_DIR "/data/zhu2018_table1.yaml");
  EXPECT_EQ(none.exit_code, 1);
  EXPECT_NE(none.output.find("alternative_targets"), std::string::npos);
}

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

}  // namespace
