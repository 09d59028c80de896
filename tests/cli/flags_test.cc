// SPDX-License-Identifier: Apache-2.0
// The command line's papercuts of issue 22, each as it was met: placeholders that said S and N, no
// "did you mean", --threads defaulting to 1, a budget --quiet that did nothing.
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <regex>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

#include "p4pcal/formats/camera_file.h"
#include "test_cli.h"

namespace {

using p4pcal::testing::kChessboardSetExit;
using p4pcal::testing::P4pcal;
using p4pcal::testing::RunResult;
using p4pcal::testing::TempDir;

const std::string kSet = std::string(P4PCAL_SOURCE_DIR) + "/data/opencv-chessboard-9x6-left";
const char* const kCommands[] = {"budget", "simulate", "calibrate", "detect", "pose", "render",
                                 "next-view", "design", "compare-targets", "diff", "triangulate"};

std::string Read(const std::string& path) {
  std::ifstream in(path);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

// Every value flag's placeholder names its kind; none is the old S.
TEST(CliPapercuts, PlaceholdersNameTheKindOfValue) {
  for (const char* command : kCommands) {
    const RunResult help = P4pcal(std::string(command) + " --help");
    ASSERT_EQ(help.exit_code, 0) << command;
    EXPECT_FALSE(std::regex_search(help.output, std::regex("=S\n"))) << command << "\n" << help.output;
  }
  const std::string calibrate = P4pcal("calibrate --help").output;
  for (const char* expected : {"--target=SPEC\n", "--output=FILE\n", "--report=DIR\n", "--images=PATH\n",
                               "--image-size=WxH\n", "--working-range=MM\n", "--max-uncertainty=PX\n",
                               "--model=pinhole|opencv4|opencv5|opencv8|kb4|ds|splined|fisheye|auto\n", "--detector=auto|sb|classic\n",
                               "--threads=N\n", "--pixel-sigma=PX|auto\n"}) {
    EXPECT_NE(calibrate.find(expected), std::string::npos) << expected;
  }
  const std::string next = P4pcal("next-view --help").output;
  for (const char* expected : {"--max-tilt=DEG\n", "--required-sigma=AZ,PITCH,ROLL[,TX,TY,TZ]\n", "--candidates=FILE\n"}) {
    EXPECT_NE(next.find(expected), std::string::npos) << expected;
  }
  EXPECT_NE(P4pcal("simulate --help").output.find("--noise-model=gaussian|uniform|random_sign\n"), std::string::npos);
  EXPECT_NE(P4pcal("pose --help").output.find("--estimator=paper|closed_form|refined\n"), std::string::npos);
}

TEST(CliPapercuts, MistypedFlagGetsTheNearestOne) {
  const RunResult typo = P4pcal("calibrate --taget checkerboard:9x6:25");
  EXPECT_EQ(typo.exit_code, 2);
  EXPECT_EQ(typo.output, "p4pcal calibrate: unknown flag --taget; did you mean --target? (see p4pcal calibrate --help)\n");
  EXPECT_NE(P4pcal("pose --thread 2").output.find("did you mean --threads?"), std::string::npos);
  // Nothing near: no guess.
  const RunResult far = P4pcal("budget --frobnicate");
  EXPECT_EQ(far.exit_code, 2);
  EXPECT_EQ(far.output.find("did you mean"), std::string::npos) << far.output;
}

TEST(CliPapercuts, EnumeratedValuesAreCheckedAtTheFlag) {
  const RunResult bad = P4pcal("pose --estimator magic");
  EXPECT_EQ(bad.exit_code, 2);
  EXPECT_EQ(bad.output, "p4pcal pose: --estimator: 'magic' is not one of paper|closed_form|refined\n");
}

// --threads defaults to every core, and the numbers do not depend on it: calibrate's camera file
// and simulate's CSV are byte for byte those of --threads 1.
TEST(CliPapercuts, ThreadsDefaultToEveryCoreWithTheSameNumbers) {
  const std::string dir = TempDir("papercuts_threads").string();
  EXPECT_NE(P4pcal("simulate --help").output.find("--threads=N\n      worker threads, 0: every core"), std::string::npos);
  const std::string calibrate = "calibrate --target checkerboard:9x6:25 --quiet --images " + kSet + " --output ";
  ASSERT_EQ(P4pcal(calibrate + dir + "/one.yaml --threads 1").exit_code, kChessboardSetExit);
  ASSERT_EQ(P4pcal(calibrate + dir + "/all.yaml").exit_code, kChessboardSetExit);
  ASSERT_EQ(P4pcal(calibrate + dir + "/two.yaml --threads 2").exit_code, kChessboardSetExit);
  EXPECT_EQ(Read(dir + "/one.yaml"), Read(dir + "/all.yaml"));
  EXPECT_EQ(Read(dir + "/one.yaml"), Read(dir + "/two.yaml"));
  ASSERT_EQ(P4pcal("simulate --trials 2000 --csv " + dir + "/one.csv --threads 1").exit_code, 0);
  ASSERT_EQ(P4pcal("simulate --trials 2000 --csv " + dir + "/all.csv").exit_code, 0);
  EXPECT_EQ(Read(dir + "/one.csv"), Read(dir + "/all.csv"));
  const RunResult negative = P4pcal("simulate --threads -1");
  EXPECT_EQ(negative.exit_code, 2);
  EXPECT_EQ(negative.output, "p4pcal simulate: --threads: 0 (every core) to 256, got -1\n");
}

TEST(CliPapercuts, QuietBudgetWithoutAnOutputIsAnError) {
  const RunResult quiet = P4pcal("budget --quiet");
  EXPECT_EQ(quiet.exit_code, 2);
  EXPECT_EQ(quiet.output, "p4pcal budget: --quiet with none of --csv, --output and --points-csv: nothing would be written\n");
  const std::string dir = TempDir("papercuts_quiet").string();
  const RunResult written = P4pcal("budget --quiet --csv " + dir + "/b.csv");
  EXPECT_EQ(written.exit_code, 0) << written.output;
  EXPECT_EQ(written.output, "");
}

// Issue 30's vocabulary: OpenCV's names and a user's slips, each answered as they mean it.
TEST(CliPapercuts, OpenCvsNamesAndCommonSlips) {
  // A mistyped command: "did you mean".
  const RunResult typo = P4pcal("calbrate --target checkerboard:9x6:25");
  EXPECT_EQ(typo.exit_code, 2);
  EXPECT_EQ(typo.output.rfind("p4pcal: unknown command 'calbrate'; did you mean calibrate?\n", 0), 0u) << typo.output;
  // --model fisheye is cv::fisheye's name for kb4.
  const std::string dir = TempDir("papercuts_vocabulary").string();
  const std::string fisheye = std::string(P4PCAL_SOURCE_DIR) + "/data/fisheye-chessboard-9x6-left";
  const RunResult kb4 = P4pcal("calibrate --target checkerboard:9x6:24.23 --images " + fisheye + " --model fisheye --output " +
                               dir + "/f.yaml --quiet");
  EXPECT_EQ(kb4.exit_code, p4pcal::testing::kFisheyeSetExit) << kb4.output;
  const p4pcal::StatusOr<p4pcal::Intrinsics> kb4_camera = p4pcal::LoadCameraFile(dir + "/f.yaml");
  ASSERT_TRUE(kb4_camera.ok()) << kb4_camera.status().message();
  EXPECT_EQ(kb4_camera->lens, p4pcal::LensModel::kKannalaBrandt);
  // The board's squares given for its inner corners.
  const RunResult squares = P4pcal("calibrate --target checkerboard:10x7:25 --images " + kSet + " --output " + dir +
                                   "/c.yaml --quiet");
  EXPECT_EQ(squares.exit_code, 1) << squares.output;
  EXPECT_NE(squares.output.find("the images hold a 9x6 inner-corner board, not 10x7 (a checkerboard spec counts inner "
                                "corners = squares - 1): its spec is checkerboard:9x6:25"),
            std::string::npos)
      << squares.output;
  // A camera file with cv2's K and D keys.
  std::ofstream(dir + "/cv2.yaml") << "%YAML:1.0\n---\nimage_width: 640\nimage_height: 480\n"
                                      "K: !!opencv-matrix\n   rows: 3\n   cols: 3\n   dt: d\n"
                                      "   data: [ 532.8, 0., 342.5, 0., 532.9, 233.9, 0., 0., 1. ]\n"
                                      "D: !!opencv-matrix\n   rows: 1\n   cols: 5\n   dt: d\n"
                                      "   data: [ -0.28, 0.02, 0.001, -0.0001, 0.13 ]\n";
  const RunResult pose = P4pcal("pose --camera " + dir + "/cv2.yaml --target checkerboard:9x6:25 --images " + kSet +
                                "/left01.jpg");
  EXPECT_EQ(pose.exit_code, 0) << pose.output;
}

// calibrate --quiet with 175 copies of one view printed 175 lines: one line says them all.
TEST(CliPapercuts, QuietCalibrationSaysSkippedViewsInOneLine) {
  const std::filesystem::path dir = TempDir("papercuts_copies");
  for (const auto& e : std::filesystem::directory_iterator(kSet)) {
    if (e.path().extension() == ".jpg") std::filesystem::copy_file(e.path(), dir / e.path().filename());
  }
  for (int i = 0; i < 20; ++i) std::filesystem::copy_file(kSet + "/left01.jpg", dir / ("copy" + std::to_string(i) + ".jpg"));
  const std::string calibrate = "calibrate --target checkerboard:9x6:25 --images " + dir.string() + " --output " +
                                (dir / "c.yaml").string();
  const RunResult quiet = P4pcal(calibrate + " --quiet");
  EXPECT_EQ(quiet.exit_code, kChessboardSetExit) << quiet.output;
  // The skipped views' line and the verdict's "not usable yet".
  EXPECT_EQ(std::count(quiet.output.begin(), quiet.output.end(), '\n'), 2) << quiet.output;
  EXPECT_NE(quiet.output.find("20 views: "), std::string::npos) << quiet.output;
  EXPECT_NE(quiet.output.find("and 19 more (--csv lists each)"), std::string::npos) << quiet.output;
}

// Issue 30: the tables' image column was 24 or 32 characters whatever the names, so that a long
// name pushed its row's columns right of the header's. Each column is as wide as its contents.
TEST(CliPapercuts, TableColumnsFitTheirContents) {
  const std::filesystem::path dir = TempDir("papercuts_columns");
  const std::string long_name = "a_file_name_longer_than_any_fixed_column_of_the_tables.jpg";
  std::filesystem::copy_file(kSet + "/left01.jpg", dir / long_name);
  std::filesystem::copy_file(kSet + "/left02.jpg", dir / "b.jpg");
  const auto aligned = [&](const std::string& output, const std::string& header_word, const std::string& row_word) {
    std::istringstream lines(output);
    size_t header = std::string::npos, row = std::string::npos;
    for (std::string line; std::getline(lines, line);) {
      if (line.rfind("image ", 0) == 0) header = line.find(header_word);
      if (line.rfind(long_name, 0) == 0) row = line.find(row_word, long_name.size());
    }
    ASSERT_NE(header, std::string::npos) << output;
    EXPECT_EQ(row, header) << output;
  };
  const RunResult detect = P4pcal("detect --target checkerboard:9x6:25 --images " + (dir / long_name).string() + " " +
                                  (dir / "b.jpg").string());
  ASSERT_EQ(detect.exit_code, 0) << detect.output;
  aligned(detect.output, "status", "ok");
  const RunResult pose = P4pcal("pose --camera " + kSet + "/camera.yaml --target checkerboard:9x6:25 --images " +
                                (dir / long_name).string() + " " + (dir / "b.jpg").string());
  ASSERT_EQ(pose.exit_code, 0) << pose.output;
  aligned(pose.output, "status", "ok");
}

}  // namespace

namespace {

// Runs `command --shard K/N OUTPUT_FLAG DIR/part_K` for K = 1..n (each must succeed); their
// outputs concatenated in order.
std::string JoinedShards(const std::string& command, const std::string& output_flag, const std::string& dir, int n) {
  std::string joined;
  for (int k = 1; k <= n; ++k) {
    const std::string part = dir + "/part_" + std::to_string(k);
    const RunResult r = P4pcal(command + " --shard " + std::to_string(k) + "/" + std::to_string(n) + " " + output_flag + " " + part);
    EXPECT_EQ(r.exit_code, 0) << k << "/" << n << ": " << r.output;
    joined += Read(part);
  }
  return joined;
}

// pose --shard K/N: the shards' CSVs, concatenated in order, are the unsharded CSV byte for byte,
// from images and from a corners file; more shards than inputs leave some empty, not failed.
TEST(CliShard, ShardsConcatenateToTheUnshardedCsv) {
  const std::string dir = TempDir("shard").string();
  const std::string pose = "pose --camera " + kSet + "/camera.yaml --target checkerboard:9x6:25 --quiet ";
  ASSERT_EQ(P4pcal("detect --target checkerboard:9x6:25 --quiet --corners " + dir + "/all.corners --images " + kSet).exit_code, 0);
  // Images: detection in each shard (3 shards); a corners file: 1, 3, 5 and 20 shards (20 > 13 images).
  for (const auto& [input, counts] : std::vector<std::pair<std::string, std::vector<int>>>{
           {"--images " + kSet, {3}}, {"--corners " + dir + "/all.corners", {1, 3, 5, 20}}}) {
    ASSERT_EQ(P4pcal(pose + input + " --csv " + dir + "/whole.csv").exit_code, 0);
    for (int n : counts) {
      EXPECT_EQ(JoinedShards(pose + input, "--csv", dir, n), Read(dir + "/whole.csv")) << input << ", " << n << " shards";
    }
  }
  for (const char* bad : {"0/3", "4/3", "3", "1/0", "a/b", "1/3x"}) {
    const RunResult r = P4pcal(pose + "--images " + kSet + " --shard " + bad);
    EXPECT_EQ(r.exit_code, 2) << bad;
    EXPECT_NE(r.output.find("--shard: expected K/N"), std::string::npos) << r.output;
  }
}

// calibrate's detection split across machines: detect --shard K/N, the corners files
// concatenated, then one calibrate --corners: the same corners file, and so the same camera file,
// as one detect over every image (4 shards of 13 images; 20 shards: 7 empty).
TEST(CliShard, DetectShardsFeedOneCalibration) {
  const std::string dir = TempDir("detect_shard").string();
  const std::string detect = "detect --target checkerboard:9x6:25 --quiet --images " + kSet;
  ASSERT_EQ(P4pcal(detect + " --corners " + dir + "/whole.corners").exit_code, 0);
  std::string four;  // the 4 shards' files, concatenated
  for (int n : {4, 20}) {
    const std::string joined = JoinedShards(detect, "--corners", dir, n);
    EXPECT_EQ(joined, Read(dir + "/whole.corners")) << n << " shards";
    if (n == 4) four = joined;
  }
  std::ofstream(dir + "/joined.corners") << four;
  const std::string calibrate = "calibrate --target checkerboard:9x6:25 --image-size 640x480 --quiet ";
  ASSERT_EQ(P4pcal(calibrate + "--corners " + dir + "/joined.corners --output " + dir + "/a.yaml").exit_code, kChessboardSetExit);
  ASSERT_EQ(P4pcal(calibrate + "--corners " + dir + "/whole.corners --output " + dir + "/b.yaml").exit_code, kChessboardSetExit);
  EXPECT_EQ(Read(dir + "/a.yaml"), Read(dir + "/b.yaml"));
}

// simulate --shard splits the rows (estimator, attitude, source): the seed's 9 attitudes x 1
// estimator x 6 sources = 54 rows; 1, 5 and 60 shards (60 > 54: six shares are empty).
TEST(CliShard, SimulateShardsConcatenateToTheUnshardedCsv) {
  const std::string dir = TempDir("simulate_shard").string();
  const std::string simulate = "simulate --trials 500 --seed 3 --estimators closed_form --visibility all";
  ASSERT_EQ(P4pcal(simulate + " --csv " + dir + "/whole.csv").exit_code, 0);
  const std::string whole = Read(dir + "/whole.csv");
  for (int n : {1, 5, 60}) EXPECT_EQ(JoinedShards(simulate, "--csv", dir, n), whole) << n << " shards";
  const RunResult bad = P4pcal(simulate + " --shard 2/1");
  EXPECT_EQ(bad.exit_code, 2);
  EXPECT_NE(bad.output.find("--shard: expected K/N"), std::string::npos) << bad.output;
}

}  // namespace
