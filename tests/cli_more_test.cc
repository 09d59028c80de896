// simulate and compare-targets as users and scripts meet them.
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cstdio>
#include <filesystem>
#include <string>
#include <sys/wait.h>

#include "p4pcal/io.h"
#include "test_cli.h"
#include "p4pcal/simulate.h"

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
            "predicted,mc_mean,mc_std,mc_max_abs,unit");
  EXPECT_EQ(csv, p4pcal::ReadFile(dir + "/b.csv").value());
  // 9 attitudes x 6 sources x 6 quantities + header.
  EXPECT_EQ(std::count(csv.begin(), csv.end(), '\n'), 9 * 6 * 6 + 1);
  EXPECT_NE(csv.find(",image_noise,gaussian,200,"), std::string::npos);
}

TEST(CliSimulate, FlagsAreChecked) {
  EXPECT_EQ(P4pcal("simulate --help").exit_code, 0);
  EXPECT_NE(P4pcal("simulate --help").output.find("--noise-model"), std::string::npos);
  EXPECT_EQ(P4pcal("simulate --noise-model laplace").exit_code, 2);
  EXPECT_EQ(P4pcal("simulate --trials 1").exit_code, 2);
  EXPECT_EQ(P4pcal("simulate --trials many").exit_code, 2);
  EXPECT_EQ(P4pcal("simulate --config /nonexistent.yaml").exit_code, 1);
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
  EXPECT_EQ(P4pcal("compare-targets").exit_code, 2);
  // The seed design has no alternative targets.
  const RunResult none = P4pcal("compare-targets --config " P4PCAL_SOURCE_DIR "/data/zhu2018_table1.yaml");
  EXPECT_EQ(none.exit_code, 1);
  EXPECT_NE(none.output.find("alternative_targets"), std::string::npos);
}

}  // namespace
