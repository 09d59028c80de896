// SPDX-License-Identifier: Apache-2.0
// The p4pcal binary as users and scripts meet it: exit codes, messages, files.
#include <gtest/gtest.h>
#include <yaml-cpp/yaml.h>

#include <array>
#include <cstdio>
#include <filesystem>
#include <sstream>
#include <string>
#include <sys/wait.h>

#include "p4pcal/base/io.h"
#include "test_cli.h"
#include "p4pcal/formats/budget_report.h"

namespace {

using p4pcal::testing::P4pcal;
using p4pcal::testing::RunResult;
using p4pcal::testing::TempDir;

int CountLines(const std::string& text) {
  int lines = 0;
  for (char c : text) lines += c == '\n';
  return lines;
}

TEST(Cli, BudgetWithoutArgumentsPrintsTheExtendedTable3) {
  const RunResult run = P4pcal("budget");
  EXPECT_EQ(run.exit_code, 0) << run.output;
  for (const char* expected : {"paper, 4 points: error in azimuth (deg)",
                               "closed_form, 4 points: error in roll (deg)", "error in tz (mm)",
                               "image_noise", "principal_point", "target_points", "total, worst case",
                               "-0.00472"}) {
    EXPECT_NE(run.output.find(expected), std::string::npos) << expected;
  }
}

TEST(Cli, HelpListsEveryFlagWithItsUnit) {
  const RunResult run = P4pcal("budget --help");
  EXPECT_EQ(run.exit_code, 0);
  for (const char* expected : {"--config", "--estimators", "--csv", "--output", "deg", "mm", "px"}) {
    EXPECT_NE(run.output.find(expected), std::string::npos) << expected;
  }
  EXPECT_EQ(P4pcal("--help").exit_code, 0);
  EXPECT_EQ(P4pcal("").exit_code, 2);
  EXPECT_EQ(P4pcal("frobnicate").exit_code, 2);
}

TEST(Cli, CsvHasTheDocumentedHeaderAndOneRowPerEntry) {
  const auto dir = TempDir("csv");
  const std::string csv = (dir / "budget.csv").string(), yaml = (dir / "budget.yaml").string();
  const RunResult run = P4pcal("budget --quiet --csv " + csv + " --output " + yaml);
  ASSERT_EQ(run.exit_code, 0) << run.output;
  EXPECT_TRUE(run.output.empty()) << run.output;
  const std::string text = p4pcal::ReadFile(csv).value();
  EXPECT_EQ(text.substr(0, text.find('\n')), p4pcal::kBudgetCsvHeader);
  EXPECT_EQ(std::string(p4pcal::kBudgetCsvHeader),
            "estimator,n_points,azimuth_deg,pitch_deg,roll_deg,quantity,source,first_order,"
            "worst_case,unit");
  // 2 estimators x 9 attitudes x 6 quantities x 6 sources, plus the header.
  EXPECT_EQ(CountLines(text), 2 * 9 * 6 * 6 + 1);
  EXPECT_NE(text.find("paper,4,5,3,3,azimuth,principal_point,-0.0047"), std::string::npos);
  // The YAML parses back: 2 estimators x 9 attitudes, the seed's (5, 3, 3) principal-point row.
  const YAML::Node budgets = YAML::LoadFile(yaml)["budgets"];
  ASSERT_EQ(budgets.size(), 18u);
  EXPECT_EQ(budgets[1]["estimator"].as<std::string>(), "paper");
  EXPECT_EQ(budgets[1]["attitude_deg"][0].as<double>(), 5.0);
  EXPECT_NEAR(budgets[1]["sources"]["principal_point"]["first_order"]["azimuth_deg"].as<double>(), -0.0047, 5e-5);

  const RunResult paper_only = P4pcal("budget --quiet --estimators paper --csv " + csv);
  ASSERT_EQ(paper_only.exit_code, 0);
  EXPECT_EQ(CountLines(p4pcal::ReadFile(csv).value()), 9 * 6 * 6 + 1);

  // refined adds the seed's target-point approximation beside the exact row: 7 sources.
  ASSERT_EQ(P4pcal("budget --quiet --estimators refined --csv " + csv).exit_code, 0);
  const std::string refined = p4pcal::ReadFile(csv).value();
  EXPECT_EQ(CountLines(refined), 9 * 6 * 7 + 1);
  EXPECT_NE(refined.find("refined,4,0,0,0,azimuth,target_points_seed,"), std::string::npos);
}

TEST(Cli, BadInputGivesOneLineAndWritesNothing) {
  const auto dir = TempDir("bad");
  const std::string csv = (dir / "budget.csv").string();
  ASSERT_TRUE(p4pcal::WriteFileAtomically(csv, "previous results\n").ok());
  const std::string design = (dir / "design.yaml").string();
  ASSERT_TRUE(p4pcal::WriteFileAtomically(design,
                                          "camera: {fx_px: 1000, fy_px: 1000, principal_point_px: [320, 240]}\n"
                                          "target: {type: square, side_mm: 100}\n"
                                          "nominal: {translation_mm: [0, 0, 500], attitudes_deg: [[0, 0, 0]]}\n")
                  .ok());
  const RunResult run = P4pcal("budget --config " + design + " --csv " + csv);
  EXPECT_EQ(run.exit_code, 1);
  EXPECT_NE(run.output.find("camera.resolution_px: missing"), std::string::npos) << run.output;
  EXPECT_NE(run.output.find(design), std::string::npos);
  EXPECT_EQ(CountLines(run.output), 1) << run.output;
  EXPECT_EQ(p4pcal::ReadFile(csv).value(), "previous results\n");

  EXPECT_EQ(P4pcal("budget --config /nonexistent.yaml").exit_code, 1);
  const RunResult unknown = P4pcal("budget --estimators paper,magic");
  EXPECT_EQ(unknown.exit_code, 2);
  EXPECT_NE(unknown.output.find("magic"), std::string::npos);
  EXPECT_EQ(P4pcal("budget --no-such-flag").exit_code, 2);
  EXPECT_EQ(P4pcal("budget --csv").exit_code, 2);
  EXPECT_EQ(P4pcal("budget --csv /nonexistent-dir/x.csv --quiet").exit_code, 1);
}

}  // namespace
