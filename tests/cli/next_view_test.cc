// SPDX-License-Identifier: Apache-2.0
// p4pcal next-view from the command line: the ranking's files, the listed candidates, the stop rule
// against calibrate's verdict, and bad input.
#include <gtest/gtest.h>

#include <algorithm>
#include <fstream>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include <yaml-cpp/yaml.h>

#include <opencv2/imgcodecs.hpp>

#include "p4pcal/formats/corners_file.h"
#include "p4pcal/formats/target_spec.h"
#include "p4pcal/calibration/next_view.h"
#include "next_view_scenes.h"
#include "option_table_checks.h"
#include "test_cli.h"

namespace p4pcal {
namespace {

using namespace next_view_scenes;  // NOLINT: the scene of every test here
using testing::P4pcal;

std::string Read(const std::filesystem::path& path) {
  std::ifstream in(path);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

void WriteCorners(const std::filesystem::path& path, const std::vector<CalibrationView>& views) {
  std::vector<CornersFileImage> images;
  for (const CalibrationView& v : views) images.push_back({v.name, true, v});
  std::ofstream(path) << CornersFileText(images);
}

// The views so far (8 of the pool) and 20 new ones, named view-N.png and new-N.png, as corners files.
struct Files {
  std::filesystem::path dir;
  std::vector<CalibrationView> views, fresh;
  std::string Common() const {
    return "next-view --target checkerboard:9x6:30 --corners " + (dir / "views.corners").string() +
           " --image-size 1280x960 --pixel-sigma 0.3 --working-range 700 ";
  }
};

const Files& Scene() {
  static const Files files = [] {
    Files f;
    // A directory per test: ctest runs each test in its own process, two at a time, and each
    // process writes the scene (one directory for all raced: a test read another's half-written
    // CSV).
    f.dir = testing::TempDir(std::string("next_view_") + ::testing::UnitTest::GetInstance()->current_test_info()->name());
    std::mt19937_64 rng(11);
    f.views = Observe(0, 8, &rng);
    f.fresh = Observe(60, 20, &rng);
    for (size_t i = 0; i < f.views.size(); ++i) f.views[i].name = "view-" + std::to_string(i) + ".png";
    for (size_t i = 0; i < f.fresh.size(); ++i) f.fresh[i].name = "new-" + std::to_string(i) + ".png";
    WriteCorners(f.dir / "views.corners", f.views);
    std::vector<CalibrationView> listed = f.fresh;
    listed.push_back(f.views[3]);  // already used: not a candidate
    WriteCorners(f.dir / "candidates.corners", listed);
    return f;
  }();
  return files;
}

std::vector<std::vector<std::string>> CsvRows(const std::string& text) {
  std::vector<std::vector<std::string>> rows;
  std::stringstream in(text);
  for (std::string line; std::getline(in, line);) {
    std::vector<std::string> cells;
    std::stringstream l(line);
    for (std::string cell; std::getline(l, cell, ',');) cells.push_back(cell);
    rows.push_back(cells);
  }
  return rows;
}

// The spec's board is the tests' board moved by a translation (its origin at a corner, not the
// centre): the same calibration, the same ranking.
TEST(CliNextView, TheSpecIsTheTestsBoardTranslated) {
  const PlanarTarget spec = ParseTargetSpec("checkerboard:9x6:30").value();
  ASSERT_EQ(spec.size(), Pool().board.size());
  for (int i = 0; i < spec.size(); ++i) {
    EXPECT_EQ(spec.points_mm[i] - spec.points_mm[0], Pool().board.points_mm[i] - Pool().board.points_mm[0]) << i;
  }
}

TEST(CliNextView, HelpNamesTheFlagsWithUnits) {
  const auto r = P4pcal("next-view --help");
  EXPECT_EQ(r.exit_code, 0);
  for (const char* s : {"--candidates", "--objective", "--count", "--csv", "--picture", "--max-tilt", "deg", "mm", "px"}) {
    EXPECT_NE(r.output.find(s), std::string::npos) << s;
  }
}

// Sampled poses: the CSV (best first, the leading columns), the YAML and the picture.
TEST(CliNextView, SampledPosesRankedIntoEveryFile) {
  const Files& f = Scene();
  const auto csv = f.dir / "sampled.csv", yaml = f.dir / "sampled.yaml", svg = f.dir / "sampled.svg";
  const auto r = P4pcal(f.Common() + "--count 3 --csv " + csv.string() + " --output " + yaml.string() + " --picture " + svg.string());
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const auto rows = CsvRows(Read(csv));
  ASSERT_EQ(rows.size(), 4u);
  ASSERT_GE(rows[0].size(), 4u);
  EXPECT_EQ(rows[0][0] + "," + rows[0][1] + "," + rows[0][2] + "," + rows[0][3], "rank,image,expected_objective,unit");
  for (size_t i = 1; i < rows.size(); ++i) {
    EXPECT_EQ(rows[i][0], std::to_string(i));
    EXPECT_EQ(rows[i][1], "sampled");
    EXPECT_EQ(rows[i][3], "px");
    if (i > 1) {
      EXPECT_LE(std::stod(rows[i - 1][2]), std::stod(rows[i][2]));
    }
  }
  const YAML::Node y = YAML::LoadFile(yaml.string());
  ASSERT_EQ(y["candidates"].size(), 3u);
  EXPECT_LT(y["candidates"][0]["expected_objective"].as<double>(), y["current_objective"].as<double>());
  EXPECT_EQ(y["candidates"][0]["outline_px"].size(), 65u);  // 16 points per edge, closed
  const std::string picture = Read(svg);
  EXPECT_EQ(picture.rfind("<svg", 0), 0u);
  EXPECT_GE(std::count(picture.begin(), picture.end(), '\n'), 11);  // 8 views and 3 candidates drawn
  EXPECT_NE(picture.find("polyline"), std::string::npos);
}

// RFC 4648 base64 (padded) back to bytes.
std::string FromBase64(const std::string& text) {
  const std::string digits = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::string out;
  unsigned bits = 0;
  int count = 0;
  for (char c : text) {
    if (c == '=') break;
    bits = (bits << 6) | static_cast<unsigned>(digits.find(c));
    count += 6;
    if (count >= 8) {
      count -= 8;
      out += static_cast<char>((bits >> count) & 0xff);
    }
  }
  return out;
}

// Issue 30: the picture referenced the last image by path (not whole when moved, and none in a
// browser for a relative path elsewhere), and used it even when it was unreadable. The last image
// whose view was used is embedded as a JPEG.
TEST(CliNextView, ThePictureEmbedsTheLastUsedImage) {
  const std::filesystem::path dir = testing::TempDir("next_view_picture");
  const std::string set = std::string(P4PCAL_SOURCE_DIR) + "/data/opencv-chessboard-9x6-left/";
  std::ofstream(dir / "zz_unreadable.jpg") << Read(set + "left14.jpg").substr(0, 2000);
  std::string images;
  for (const char* name : {"left01.jpg", "left02.jpg", "left03.jpg", "left04.jpg", "left05.jpg", "left06.jpg"}) images += set + name + " ";
  const auto svg = dir / "picture.svg";
  const auto r = P4pcal("next-view --target checkerboard:9x6:25 --images " + images + (dir / "zz_unreadable.jpg").string() +
                        " --count 1 --samples 200 --picture " + svg.string());
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const std::string picture = Read(svg);
  EXPECT_EQ(picture.find("zz_unreadable"), std::string::npos);
  EXPECT_EQ(picture.find("left06.jpg"), std::string::npos);  // embedded, not referenced
  // The embedded image decodes (OpenCV's decoder) to the set's 640 x 480 frame.
  const std::string prefix = "href=\"data:image/jpeg;base64,";
  const size_t start = picture.find(prefix);
  ASSERT_NE(start, std::string::npos);
  const size_t begin = start + prefix.size();
  const std::string jpeg = FromBase64(picture.substr(begin, picture.find('"', begin) - begin));
  const cv::Mat image = cv::imdecode(std::vector<unsigned char>(jpeg.begin(), jpeg.end()), cv::IMREAD_GRAYSCALE);
  ASSERT_FALSE(image.empty());
  EXPECT_EQ(image.cols, 640);
  EXPECT_EQ(image.rows, 480);
}

// --candidates: every new view scored (the used one left out), best first, in the library's order.
TEST(CliNextView, ListedCandidatesInTheLibrarysOrder) {
  const Files& f = Scene();
  const auto csv = f.dir / "listed.csv";
  const auto r = P4pcal(f.Common() + "--candidates " + (f.dir / "candidates.corners").string() + " --csv " + csv.string());
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const auto rows = CsvRows(Read(csv));
  ASSERT_EQ(rows.size(), 21u);
  CalibrateOptions options = Options();
  const Calibration c = Calibrate(Pool().board, 1280, 960, f.views, options).value();
  const NextViewPlanner planner = NextViewPlanner::Create(Pool().board, f.views, options, c, PlannerOptions()).value();
  std::vector<std::pair<double, std::string>> expected;
  for (const CalibrationView& v : f.fresh) expected.emplace_back(planner.WithView(v).value().objective, v.name);
  std::sort(expected.begin(), expected.end());
  for (size_t i = 0; i < expected.size(); ++i) {
    EXPECT_EQ(rows[i + 1][1], expected[i].second) << i;
    // The CSV's 6 significant digits; the corners file's pixels are written to 1e-4 px or better.
    EXPECT_NEAR(std::stod(rows[i + 1][2]), expected[i].first, 1e-4 * expected[i].first) << i;
  }
}

// The stop rule is calibrate's verdict: with --max-uncertainty above the current worst projection
// uncertainty (calibrate's, on its default 32 x 24 grid) both exit 0, below it both exit 3.
TEST(CliNextView, StopRuleAgreesWithCalibratesVerdict) {
  const Files& f = Scene();
  CalibrateOptions options = Options();
  options.uncertainty_grid_cols = CalibrateOptions().uncertainty_grid_cols;
  options.uncertainty_grid_rows = CalibrateOptions().uncertainty_grid_rows;
  const Calibration c = Calibrate(Pool().board, 1280, 960, f.views, options).value();
  const double worst = c.projection_uncertainty[0].Range().second;
  const std::string calibrate = "calibrate --target checkerboard:9x6:30 --corners " + (f.dir / "views.corners").string() +
                                " --image-size 1280x960 --pixel-sigma 0.3 --working-range 700 --quiet --output " +
                                (f.dir / "camera.yaml").string();
  for (double factor : {1.05, 0.95}) {
    const std::string max = " --max-uncertainty " + std::to_string(worst * factor);
    const auto next = P4pcal(f.Common() + "--samples 50 --count 1" + max);
    const auto cal = P4pcal(calibrate + max);
    EXPECT_EQ(next.exit_code, factor > 1 ? 0 : 3) << next.output;
    EXPECT_EQ(cal.exit_code, next.exit_code) << cal.output;
    EXPECT_NE(next.output.find(factor > 1 ? "met: no further view" : "not met yet"), std::string::npos) << next.output;
  }
}

TEST(CliNextView, BadInputIsAClearErrorAndLosesNothing) {
  const Files& f = Scene();
  const auto kept = f.dir / "kept.csv";
  std::ofstream(kept) << "precious\n";
  const std::string out = " --csv " + kept.string();
  struct Case {
    std::string args;
    int code;
    std::string says;
  };
  const std::vector<Case> cases = {
      {"--objective best", 2, "--objective"},
      {"--objective k4", 2, "k4"},
      {"--working-pose 1,2 --required-sigma 0.1,0.1,0.1", 2, "--working-pose"},
      {"--objective pose", 2, "--required-sigma: the pose objective needs one"},
      {"--max-tilt 95", 2, "max_tilt_deg: expected a tilt of 0 to less than 90 deg, got 95"},
      {"--candidates " + (f.dir / "missing.corners").string(), 1, "missing.corners"},
      {"--min-distance 10 --max-distance 20", 1, "feasible"},
      {"--count -1", 2, "--count"},
  };
  for (const Case& c : cases) {
    const auto r = P4pcal(f.Common() + c.args + out);
    EXPECT_EQ(r.exit_code, c.code) << c.args << ": " << r.output;
    EXPECT_NE(r.output.find(c.says), std::string::npos) << c.args << ": " << r.output;
    EXPECT_EQ(std::count(r.output.begin(), r.output.end(), '\n'), 1) << c.args << ": " << r.output;
    EXPECT_EQ(Read(kept), "precious\n") << c.args;
  }
  const auto same = P4pcal(f.Common() + "--csv " + (f.dir / "views.corners").string());
  EXPECT_EQ(same.exit_code, 1) << same.output;
}

// The sampled poses' bounds are one table (FeasiblePosesFields), as calibrate's options: flag,
// --help line and range message made from it (option_table_checks.h), Python's keywords too.
TEST(CliNextView, EveryFeasiblePoseFieldIsAFlagWithItsHelpAndRange) {
  const Files& f = Scene();
  const testing::RunResult help = P4pcal("next-view --help");
  ASSERT_EQ(help.exit_code, 0);
  auto run = [&](const std::string& option) { return P4pcal(f.Common() + option); };
  // the two distances, the tilt, the margin and the four counts
  EXPECT_EQ(p4pcal::testing::ExpectFlagsOfTable(FeasiblePosesFields(), help.output, run), 8);
}

}  // namespace
}  // namespace p4pcal
