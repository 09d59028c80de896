// SPDX-License-Identifier: Apache-2.0
// p4pcal simulate as users and scripts meet it: the CSV, like-with-like rows, flags, visibility.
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
    EXPECT_GT(predicted / sd, 10.0) << line;       // the "50x off"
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

// Issue 32: simulate's options are SimulateOptionFields: each a flag with the table's help, and the
// same bad value the same message as Python's simulate() keywords (tests/python/test_design.py). The
// seed is a whole number up to 2^63 - 1 in both (the CLI's int flag stopped at 2^31 - 1).
TEST(CliSimulate, EveryOptionFieldIsAFlagWithItsHelpAndRange) {
  using namespace p4pcal;
  const RunResult help = P4pcal("simulate --help");
  for (const OptionField<SimulateOptions>& f : SimulateOptionFields()) {
    EXPECT_NE(help.output.find("\n  " + FlagOfField(f.name) + "="), std::string::npos) << f.name << help.output;
    EXPECT_NE(help.output.find(std::string(f.help).substr(0, 30)), std::string::npos) << f.name;
  }
  const RunResult one = P4pcal("simulate --trials 1");
  EXPECT_EQ(one.exit_code, 2);
  EXPECT_NE(one.output.find("trials: expected a whole number from 2 to 100000000, got 1"), std::string::npos) << one.output;
  const RunResult seed = P4pcal("simulate --trials 2 --estimators paper --seed 9223372036854775808");
  EXPECT_EQ(seed.exit_code, 2);
  EXPECT_NE(seed.output.find("seed: expected a whole number from 0 to 9223372036854775807, got '9223372036854775808'"),
            std::string::npos) << seed.output;
  EXPECT_EQ(P4pcal("simulate --trials 2 --estimators paper --seed 9223372036854775807").exit_code, 0);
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

}  // namespace
