// SPDX-License-Identifier: Apache-2.0
// p4pcal compare-targets as users meet it: the Markdown and SVG reports of a design's targets.
#include <gtest/gtest.h>

#include <string>

#include "p4pcal/base/io.h"
#include "test_cli.h"

namespace {

using p4pcal::testing::P4pcal;
using p4pcal::testing::RunResult;
using p4pcal::testing::TempDir;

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
}  // namespace
