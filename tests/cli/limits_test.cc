// SPDX-License-Identifier: Apache-2.0
// Issue 8's acceptance list as a hostile user meets the tool: each command here once aborted,
// hung, lost a file or exited 0 with nonsense. Each now exits non-zero with one line naming why,
// and leaves earlier outputs as they were.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdlib>
#include <vector>
#include <chrono>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <sys/stat.h>
#include <cstdio>
#include <jpeglib.h>
#include <yaml-cpp/yaml.h>

#include "p4pcal/base/io.h"
#include "test_cli.h"

namespace {

using p4pcal::testing::P4pcal;
using p4pcal::testing::RunResult;
using p4pcal::testing::TempDir;

const std::string kSet = std::string(P4PCAL_SOURCE_DIR) + "/data/opencv-chessboard-9x6-left";

void Write(const std::string& path, const std::string& text) { std::ofstream(path, std::ios::binary) << text; }

int Lines(const std::string& text) { return static_cast<int>(std::count(text.begin(), text.end(), '\n')); }

// One line, p4pcal's own, and a non-zero exit that is not a crash (a signal gives -1).
void ExpectCleanFailure(const RunResult& r, int code, const std::string& needle) {
  EXPECT_EQ(r.exit_code, code) << r.output;
  EXPECT_EQ(Lines(r.output), 1) << r.output;
  EXPECT_EQ(r.output.rfind("p4pcal ", 0), 0u) << r.output;
  EXPECT_NE(r.output.find(needle), std::string::npos) << r.output;
}

TEST(CliReliability, HostileCameraFileIsOneLine) {
  const std::string dir = TempDir("rel_camera").string();
  Write(dir + "/c.yaml", "%YAML:1.0\nk:\n   a: 3\n   : [ 1 ]\n");
  ExpectCleanFailure(P4pcal("pose --camera " + dir + "/c.yaml --target checkerboard:9x6:25 --images " + kSet), 1,
                     "c.yaml");
  ExpectCleanFailure(P4pcal("render --camera " + dir + "/c.yaml --output-dir " + dir + "/out"), 1, "c.yaml");
  EXPECT_FALSE(std::filesystem::exists(dir + "/out/camera.yaml"));
  ExpectCleanFailure(P4pcal("pose --camera /dev/zero --target checkerboard:9x6:25 --images " + kSet), 1,
                     "not a regular file");
  ExpectCleanFailure(P4pcal("simulate --config /dev/zero"), 1, "not a regular file");
}

TEST(CliReliability, HugeTargetsAndTrialsAreRefusedQuickly) {
  const std::string dir = TempDir("rel_sizes").string();
  std::string design = p4pcal::ReadFile(std::string(P4PCAL_SOURCE_DIR) + "/data/zhu2018_table1.yaml").value();
  design.replace(design.find("  type: square\n  side_mm: 450\n"), 29, "  type: checkerboard\n  cols: 40000\n  rows: 40000\n  pitch_mm: 1\n");
  Write(dir + "/big.yaml", design);
  const auto start = std::chrono::steady_clock::now();
  ExpectCleanFailure(P4pcal("budget --config " + dir + "/big.yaml"), 1, "largest supported target");
  ExpectCleanFailure(P4pcal("simulate --trials 2147483647"), 2, "at most 100000000");
  ExpectCleanFailure(P4pcal("pose --camera " + kSet + "/camera.yaml --target checkerboard:2000x2000:1 --images " + kSet),
                     2, "largest supported target");
  ExpectCleanFailure(P4pcal("pose --camera " + kSet + "/camera.yaml --target checkerboard:2x2:25 --images " + kSet), 2,
                     "at least 3 x 3");
  // Each was minutes (or an abort after ~50 s); now refused before any work.
  EXPECT_LT(std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count(), 20.0);
}

TEST(CliReliability, RenderRefusesBadBlurAndPrefixAndLeavesNothing) {
  const std::string dir = TempDir("rel_render").string();
  for (const char* blur : {"1e300", "1e6"}) {
    ExpectCleanFailure(P4pcal("render --blur " + std::string(blur) + " --output-dir " + dir + "/b"), 2, "blur");
  }
  EXPECT_FALSE(std::filesystem::exists(dir + "/b/camera.yaml"));
  ExpectCleanFailure(P4pcal("render --prefix ../x --output-dir " + dir + "/p"), 2, "--prefix");
  ExpectCleanFailure(P4pcal("render --prefix " + std::string(300, 'a') + " --output-dir " + dir + "/p"), 2, "--prefix");
  // A prefix of 100 characters: nine distinct views, not one file written nine times.
  const std::string prefix(100, 'v');
  ASSERT_EQ(P4pcal("render --prefix " + prefix + " --supersampling 1 --output-dir " + dir + "/long").exit_code, 0);
  int pngs = 0;
  for (const auto& e : std::filesystem::directory_iterator(dir + "/long")) pngs += e.path().extension() == ".png";
  EXPECT_EQ(pngs, 9);
  // An attitude behind the camera: no camera.yaml and no view left behind.
  std::string design = p4pcal::ReadFile(std::string(P4PCAL_SOURCE_DIR) + "/data/zhu2018_table1.yaml").value();
  design.replace(design.find("    - [-30, -5, -5]"), 19, "    - [0, 180, 0]");
  Write(dir + "/behind.yaml", design);
  const RunResult behind = P4pcal("render --config " + dir + "/behind.yaml --supersampling 1 --output-dir " + dir + "/behind");
  EXPECT_EQ(behind.exit_code, 1) << behind.output;
  EXPECT_TRUE(!std::filesystem::exists(dir + "/behind") || std::filesystem::is_empty(dir + "/behind"));
}

TEST(CliReliability, FailedCommandsKeepEarlierOutputs) {
  const std::string dir = TempDir("rel_outputs").string();
  const std::string config = std::string(P4PCAL_SOURCE_DIR) + "/data/beyond_four_points.yaml";
  Write(dir + "/ct.md", "earlier\n");
  ExpectCleanFailure(P4pcal("compare-targets --config " + config + " --trials 100 --markdown " + dir +
                            "/ct.md --svg /nonexistent/x.svg"),
                     1, "/nonexistent/x.svg");
  EXPECT_EQ(p4pcal::ReadFile(dir + "/ct.md").value(), "earlier\n");
  Write(dir + "/a.csv", "earlier\n");
  ExpectCleanFailure(P4pcal("budget --csv " + dir + "/a.csv --output " + dir), 1, "is a directory");
  EXPECT_EQ(p4pcal::ReadFile(dir + "/a.csv").value(), "earlier\n");
  // A CSV through a symbolic link replaces the target, keeps the link and the mode.
  Write(dir + "/real.csv", "earlier\n");
  chmod((dir + "/real.csv").c_str(), 0600);
  std::filesystem::create_symlink("real.csv", dir + "/link.csv");
  ASSERT_EQ(P4pcal("budget --quiet --csv " + dir + "/link.csv").exit_code, 0);
  EXPECT_TRUE(std::filesystem::is_symlink(dir + "/link.csv"));
  EXPECT_NE(p4pcal::ReadFile(dir + "/real.csv").value(), "earlier\n");
  struct stat st {};
  stat((dir + "/real.csv").c_str(), &st);
  EXPECT_EQ(st.st_mode & 0777, 0600u);
  ASSERT_EQ(P4pcal("budget --quiet --csv /dev/null").exit_code, 0);
  EXPECT_TRUE(std::filesystem::is_character_file("/dev/null"));
  ExpectCleanFailure(P4pcal("budget --config="), 2, "--config");
}

TEST(CliReliability, ImagesThatAreNotFilesOrLieAboutTheirSize) {
  const std::string dir = TempDir("rel_images").string();
  ASSERT_EQ(mkfifo((dir + "/fifo.png").c_str(), 0600), 0);
  const RunResult fifo =
      P4pcal("pose --camera " + kSet + "/camera.yaml --target checkerboard:9x6:25 --images " + dir + "/fifo.png");
  EXPECT_EQ(fifo.exit_code, 1);
  EXPECT_NE(fifo.output.find("not a regular file"), std::string::npos) << fifo.output;
  // A PNG whose header claims 30000 x 30000 px: refused from the header, not decoded.
  std::string png = p4pcal::ReadFile(std::string(P4PCAL_SOURCE_DIR) + "/data/seed-square-table4/table4_01.png",
                                     p4pcal::kMaxImageFileBytes)
                        .value();
  for (int offset : {16, 20}) {  // IHDR width, height (big-endian): 30000 = 0x7530
    png[offset] = 0;
    png[offset + 1] = 0;
    png[offset + 2] = 0x75;
    png[offset + 3] = 0x30;
  }
  Write(dir + "/huge.png", png);
  const auto start = std::chrono::steady_clock::now();
  const RunResult huge = P4pcal("pose --camera " + std::string(P4PCAL_SOURCE_DIR) +
                                "/data/seed-square-table4/camera.yaml --target square:450:40 --images " + dir + "/huge.png");
  EXPECT_EQ(huge.exit_code, 1);
  EXPECT_NE(huge.output.find("more than the limit"), std::string::npos) << huge.output;
  EXPECT_LT(std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count(), 5.0);
  // A symbolic-link loop is named as one.
  std::filesystem::create_symlink("loop.png", dir + "/loop.png");
  const RunResult loop =
      P4pcal("pose --camera " + kSet + "/camera.yaml --target checkerboard:9x6:25 --images " + dir + "/loop.png");
  EXPECT_EQ(loop.exit_code, 1);
  EXPECT_NE(loop.output.find("symbolic links"), std::string::npos) << loop.output;
}

// Issue 8: libjpeg's and libpng's messages reached stderr before p4pcal's line. A JPEG cut in the middle of
// its entropy-coded data but ending in its end-of-image marker: one line per image, p4pcal's
// own, naming the corruption; libjpeg's own text only inside it. A clean JPEG decodes as before.
TEST(CliReliability, CorruptImagesAreOneLineOfP4pcals) {
  const std::string dir = TempDir("rel_jpeg").string();
  const std::string jpeg = p4pcal::ReadFile(kSet + "/left01.jpg").value();
  Write(dir + "/cut.jpg", jpeg.substr(0, jpeg.size() / 2) + jpeg.substr(jpeg.size() - 2));
  const RunResult cut = P4pcal("pose --camera " + kSet + "/camera.yaml --target checkerboard:9x6:25 --images " + dir +
                               "/cut.jpg " + kSet + "/left02.jpg --csv " + dir + "/poses.csv");
  EXPECT_EQ(cut.exit_code, 0) << cut.output;  // a batch with one good image succeeds
  EXPECT_NE(cut.output.find("corrupt JPEG: Corrupt JPEG data: premature end of data segment"), std::string::npos)
      << cut.output;
  std::istringstream lines(cut.output);
  for (std::string line; std::getline(lines, line);) {
    EXPECT_NE(line.rfind("Corrupt JPEG data", 0), 0u) << "libjpeg's own line on stderr: " << line;
  }
  const std::string csv = p4pcal::ReadFile(dir + "/poses.csv").value();
  EXPECT_NE(csv.find("cut.jpg,unreadable"), std::string::npos) << csv;
  EXPECT_NE(csv.find("left02.jpg,ok"), std::string::npos) << csv;
  // The same for PNG: libpng printed "libpng error: IDAT: ..." and OpenCV's decoder then said
  // "not an image format OpenCV reads". A PNG with garbled compressed data and one cut short.
  const std::string seed = std::string(P4PCAL_SOURCE_DIR) + "/data/seed-square-table4";
  std::string png = p4pcal::ReadFile(seed + "/table4_01.png", p4pcal::kMaxImageFileBytes).value();
  Write(dir + "/short.png", png.substr(0, png.size() / 2));
  for (size_t i = png.size() / 2; i < png.size() / 2 + 200; ++i) png[i] = static_cast<char>(png[i] ^ 0x5a);
  Write(dir + "/garbled.png", png);
  const RunResult bad_png = P4pcal("pose --camera " + seed + "/camera.yaml --target square:450:40 --images " + dir +
                                   "/garbled.png " + dir + "/short.png " + seed + "/table4_02.png");
  EXPECT_EQ(bad_png.exit_code, 0) << bad_png.output;
  EXPECT_NE(bad_png.output.find("garbled.png: unreadable: corrupt PNG: "), std::string::npos) << bad_png.output;
  EXPECT_NE(bad_png.output.find("short.png: unreadable: corrupt PNG: "), std::string::npos) << bad_png.output;
  EXPECT_EQ(bad_png.output.find("libpng"), std::string::npos) << bad_png.output;
  // A 16-bit PNG with garbled data, and a TIFF cut short (OpenCV's TIFF decoder prints nothing but
  // said "not an image format OpenCV reads").
  cv::Mat wide(480, 640, CV_16U);
  cv::randu(wide, 0, 65535);
  ASSERT_TRUE(cv::imwrite(dir + "/wide.png", wide));
  std::string wide_png = p4pcal::ReadFile(dir + "/wide.png").value();
  for (size_t i = wide_png.size() / 2; i < wide_png.size() / 2 + 200; ++i) wide_png[i] = static_cast<char>(wide_png[i] ^ 0x5a);
  Write(dir + "/wide.png", wide_png);
  ASSERT_TRUE(cv::imwrite(dir + "/full.tif", cv::Mat(480, 640, CV_8U, cv::Scalar(90))));
  const std::string tiff = p4pcal::ReadFile(dir + "/full.tif").value();
  Write(dir + "/cut.tif", tiff.substr(0, tiff.size() / 3));
  const RunResult others = P4pcal("pose --camera " + kSet + "/camera.yaml --target checkerboard:9x6:25 --images " + dir +
                                  "/wide.png " + dir + "/cut.tif " + kSet + "/left01.jpg");
  EXPECT_NE(others.output.find("wide.png: unreadable: corrupt PNG: "), std::string::npos) << others.output;
  EXPECT_NE(others.output.find("cut.tif: unreadable: corrupt TIFF"), std::string::npos) << others.output;
  EXPECT_EQ(others.output.find("libpng"), std::string::npos) << others.output;
  EXPECT_EQ(others.output.find("TIFFRead"), std::string::npos) << others.output;
}

// A CMYK JPEG of the real set's first image (as Photoshop writes them: inverted, Adobe's way),
// written with libjpeg itself (OpenCV writes none).
std::string CmykJpeg(const cv::Mat& gray) {
  jpeg_compress_struct info{};
  jpeg_error_mgr error{};
  info.err = jpeg_std_error(&error);
  jpeg_create_compress(&info);
  unsigned char* buffer = nullptr;
  unsigned long size = 0;
  jpeg_mem_dest(&info, &buffer, &size);
  info.image_width = gray.cols;
  info.image_height = gray.rows;
  info.input_components = 4;
  info.in_color_space = JCS_CMYK;
  jpeg_set_defaults(&info);
  jpeg_start_compress(&info, TRUE);
  std::vector<unsigned char> row(4 * gray.cols);
  while (info.next_scanline < info.image_height) {
    for (int x = 0; x < gray.cols; ++x) {  // K alone: 255 - gray, stored inverted (Adobe): gray
      row[4 * x] = row[4 * x + 1] = row[4 * x + 2] = 255;
      row[4 * x + 3] = gray.at<unsigned char>(static_cast<int>(info.next_scanline), x);
    }
    JSAMPROW r = row.data();
    jpeg_write_scanlines(&info, &r, 1);
  }
  jpeg_finish_compress(&info);
  jpeg_destroy_compress(&info);
  std::string out(reinterpret_cast<const char*>(buffer), size);
  std::free(buffer);
  return out;
}

// Issue 30: a JPEG with one flipped byte (its start-of-scan marker) printed libjpeg's own line
// twice ("Corrupt JPEG data: 27696 extraneous bytes before marker 0xd9", OpenCV's decoder's
// two tries) and was then "not an image format p4pcal reads". libjpeg's error is the reason
// now; a CMYK JPEG, which libjpeg cannot turn gray, still goes to OpenCV's decoder and is found.
TEST(CliReliability, AJpegWithAFlippedByteIsOneLineNamingIt) {
  const std::string dir = TempDir("rel_jpeg_flip").string();
  std::string jpeg = p4pcal::ReadFile(kSet + "/left01.jpg").value();
  const size_t sos = jpeg.find("\xff\xda");
  ASSERT_NE(sos, std::string::npos);
  jpeg[sos] = '\x00';
  Write(dir + "/flipped.jpg", jpeg);
  Write(dir + "/cmyk.jpg", CmykJpeg(cv::imread(kSet + "/left01.jpg", cv::IMREAD_GRAYSCALE)));
  const RunResult r = P4pcal("detect --target checkerboard:9x6:25 --images " + dir + "/flipped.jpg " + dir + "/cmyk.jpg");
  EXPECT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("flipped.jpg: unreadable: corrupt JPEG: Invalid JPEG file structure: missing SOS marker"),
            std::string::npos) << r.output;
  EXPECT_EQ(r.output.find("Corrupt JPEG data"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("cmyk.jpg "), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("checkerboard corners by"), std::string::npos) << r.output;  // the CMYK file's row
}

TEST(CliReliability, PoseYamlWithHostileImageNamesParsesBack) {
  const std::string dir = TempDir("rel_yaml").string();
  const std::string name = dir + "/we\"ird\\name.jpg";
  std::filesystem::copy_file(kSet + "/left01.jpg", name);
  ASSERT_EQ(P4pcal("pose --camera " + kSet + "/camera.yaml --target checkerboard:9x6:25 --images '" + name +
                   "' --output " + dir + "/p.yaml")
                .exit_code,
            0);
  const YAML::Node root = YAML::LoadFile(dir + "/p.yaml");
  EXPECT_EQ(root["images"][0]["image"].as<std::string>(), name);
  EXPECT_EQ(root["images"][0]["status"].as<std::string>(), "ok");
}

// Section 6: the mirror's chi-square uses the pose's one sigma (given, or the fallback for the
// 4-point square's 2 degrees of freedom), not a sigma estimated from those 2.
TEST(CliReliability, AmbiguityTestUsesThePosesSigma) {
  const std::string dir = TempDir("rel_sigma").string();
  // A 100 mm square at 3 m, 9 deg tilt: a distinct mirror (at the seed's 450 mm, 2 m, 5 deg there is none).
  std::string design = p4pcal::ReadFile(std::string(P4PCAL_SOURCE_DIR) + "/data/seed_square_table4.yaml").value();
  const size_t list = design.find("  attitudes_deg:"), errors = design.find("errors:");
  ASSERT_TRUE(list != std::string::npos && errors != std::string::npos);
  design.replace(list, errors - list, "  attitudes_deg:\n    - [20, 9, 4.5]\n");
  for (const auto& [from, to] : {std::pair<std::string, std::string>{"side_mm: 450", "side_mm: 100"},
                                 {"marker_diameter_mm: 40", "marker_diameter_mm: 10"},
                                 {"translation_mm: [100, 100, 2000]", "translation_mm: [40, -30, 3000]"}}) {
    ASSERT_NE(design.find(from), std::string::npos) << from;
    design.replace(design.find(from), from.size(), to);
  }
  Write(dir + "/d.yaml", design);
  ASSERT_EQ(P4pcal("render --config " + dir + "/d.yaml --blur 0.7 --output-dir " + dir + "/r").exit_code, 0);
  const std::string set = dir + "/r";
  for (const std::string sigma : {"0.3", "auto"}) {
    ASSERT_EQ(P4pcal("pose --camera " + set + "/camera.yaml --target square:100:10 --images " + set +
                     "/view01.png --pixel-sigma " + sigma + " --output " + dir + "/p.yaml")
                  .exit_code,
              0);
    const YAML::Node p = YAML::LoadFile(dir + "/p.yaml")["images"][0];
    EXPECT_EQ(p["pixel_sigma_px"].as<double>(), 0.3) << sigma;
    ASSERT_TRUE(p["mirror"].IsDefined());
    const double rms = p["rms_px"].as<double>(), mirror = p["mirror"]["rms_px"].as<double>();
    const double chi2 = 4 * (mirror * mirror - rms * rms) / (0.3 * 0.3);
    EXPECT_NEAR(p["mirror"]["chi2_difference"].as<double>(), chi2, 1e-6 * chi2 + 1e-9) << sigma;
    EXPECT_FALSE(p["near_gimbal_limit"].as<bool>());
  }
}

}  // namespace
