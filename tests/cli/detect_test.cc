// SPDX-License-Identifier: Apache-2.0
// p4pcal detect and the partial views it writes, read back by calibrate --corners and pose
// --corners (issue 19, section 2); bad input named.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include <opencv2/imgcodecs.hpp>

#include "test_cli.h"

namespace p4pcal {
namespace {

using testing::P4pcal;

const std::string kCharuco = "charuco:5x7:40:20:DICT_6X6_250";
const std::string kTutorial = std::string(P4PCAL_SOURCE_DIR) + "/data/charuco-5x7-tutorial";

std::string Read(const std::filesystem::path& p) {
  std::ifstream in(p);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

int CountLines(const std::string& text, const std::string& with) {
  std::istringstream in(text);
  int n = 0;
  for (std::string line; std::getline(in, line);) n += line.find(with) != std::string::npos;
  return n;
}

TEST(CliDetect, CornersFileOfPartialViewsIsReadBack) {
  const auto dir = testing::TempDir("cli_detect");
  const std::string corners = (dir / "c.vnl").string();
  // An unreadable file in the batch: reported, and the others go on.
  std::ofstream(dir / "broken.png") << "not an image";
  const testing::RunResult r = P4pcal("detect --target " + kCharuco + " --images " + kTutorial + " " +
                                      (dir / "broken.png").string() + " --corners " + corners + " --csv " +
                                      (dir / "s.csv").string() + " --overlays " + (dir / "ov").string());
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("broken.png: unreadable"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("target found in 3 of 4 images"), std::string::npos) << r.output;
  const std::string text = Read(corners);
  // 24 rows for each of the 3 views, 8 of them '-' (the occluded view's unseen corners), and the
  // unreadable image's one row of dashes.
  EXPECT_EQ(CountLines(text, "charuco-5x7-tutorial/"), 72);
  EXPECT_EQ(CountLines(text, "chocclusion_original.jpg - - -"), 8);
  EXPECT_EQ(CountLines(text, "broken.png - - -"), 1);
  EXPECT_NE(Read(dir / "s.csv").find("chocclusion_original.jpg,ok,16,13,"), std::string::npos);
  EXPECT_TRUE(std::filesystem::exists(dir / "ov" / "img_00_overlay.png"));

  const testing::RunResult c = P4pcal("calibrate --target " + kCharuco + " --corners " + corners +
                                      " --image-size 640x480 --model opencv4 --zero-tangent --output " +
                                      (dir / "cam.yaml").string() + " --csv " + (dir / "views.csv").string());
  // Three views of a small board do not determine the focal length well: a verdict, not a crash.
  ASSERT_TRUE(c.exit_code == 0 || c.exit_code == 4) << c.output;
  EXPECT_NE(c.output.find("64 points"), std::string::npos) << c.output;  // 16 + 24 + 24, the points seen
  if (c.exit_code == 0) {
    const testing::RunResult p = P4pcal("pose --camera " + (dir / "cam.yaml").string() + " --target " + kCharuco +
                                        " --corners " + corners + " --csv " + (dir / "poses.csv").string());
    ASSERT_EQ(p.exit_code, 0) << p.output;
    EXPECT_NE(Read(dir / "poses.csv").find("chocclusion_original.jpg,ok,16,"), std::string::npos);
  }
}

TEST(CliDetect, BadInputIsNamed) {
  const auto dir = testing::TempDir("cli_detect_bad");
  const testing::RunResult dict = P4pcal("detect --target charuco:5x7:40:20:DICT_9X9_1 --images " + kTutorial);
  EXPECT_EQ(dict.exit_code, 2) << dict.output;
  EXPECT_NE(dict.output.find("unknown marker dictionary 'DICT_9X9_1'"), std::string::npos) << dict.output;
  const testing::RunResult big = P4pcal("detect --target charuco:5x7:40:50:DICT_6X6_250 --images " + kTutorial);
  EXPECT_EQ(big.exit_code, 2);
  EXPECT_NE(big.output.find("must be smaller than its squares"), std::string::npos) << big.output;
  std::ofstream(dir / "kalibr.yaml") << "target_type: aprilgrid\ntagCols: 6\ntagRows: 6\ntagSize: 0.088\n";
  const testing::RunResult kalibr = P4pcal("detect --target " + (dir / "kalibr.yaml").string() + " --images " + kTutorial);
  EXPECT_EQ(kalibr.exit_code, 2);
  EXPECT_NE(kalibr.output.find("kalibr.yaml: tagSpacing: missing"), std::string::npos) << kalibr.output;
  // Two copies of the same board in one image: the same ids twice, a named status, no points.
  const cv::Mat one = cv::imread(kTutorial + "/img_00.jpg");
  cv::Mat two;
  cv::hconcat(one, one, two);
  cv::imwrite((dir / "two.png").string(), two);
  const testing::RunResult twice = P4pcal("detect --target " + kCharuco + " --images " + (dir / "two.png").string() +
                                          " --corners " + (dir / "two.vnl").string());
  EXPECT_EQ(twice.exit_code, 1) << twice.output;
  EXPECT_NE(twice.output.find("duplicate_ids"), std::string::npos) << twice.output;
  EXPECT_NE(twice.output.find("two copies of the board"), std::string::npos) << twice.output;
  EXPECT_EQ(CountLines(Read(dir / "two.vnl"), "two.png - - -"), 1);
}

}  // namespace
}  // namespace p4pcal
