// SPDX-License-Identifier: Apache-2.0
// Issue 16, the second round of hostile input, as a user meets the tool: each command here once
// lost or clobbered a file, crashed, hung, exited 0 with nonsense or blamed the wrong cause. Each
// now keeps every file, names the cause in one line of p4pcal's own, and exits as scripts expect.
#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>

#include "sanitized.h"
#include "p4pcal/base/io.h"
#include "test_cli.h"

namespace {

namespace fs = std::filesystem;
using p4pcal::testing::kChessboardSetExit;
using p4pcal::testing::P4pcal;
using p4pcal::testing::RunResult;
using p4pcal::testing::Shell;
using p4pcal::testing::TempDir;

const std::string kSet = std::string(P4PCAL_SOURCE_DIR) + "/data/opencv-chessboard-9x6-left";
const std::string kBinary = P4PCAL_BINARY;
const std::string kCal = "calibrate --target checkerboard:9x6:25 --image-size 640x480";

void Write(const fs::path& path, const std::string& text) { std::ofstream(path, std::ios::binary) << text; }
std::string Read(const fs::path& path) { return p4pcal::ReadFile(path.string(), p4pcal::kMaxImageFileBytes).value(); }
int Lines(const std::string& text) { return static_cast<int>(std::count(text.begin(), text.end(), '\n')); }
bool Has(const RunResult& r, const std::string& needle) { return r.output.find(needle) != std::string::npos; }

// One line, p4pcal's own, naming the cause; the exit code scripts expect (a signal gives -1).
void ExpectOneLine(const RunResult& r, int code, const std::string& needle) {
  EXPECT_EQ(r.exit_code, code) << r.output;
  EXPECT_EQ(Lines(r.output), 1) << r.output;
  EXPECT_EQ(r.output.rfind("p4pcal ", 0), 0u) << r.output;
  EXPECT_TRUE(Has(r, needle)) << "expected '" << needle << "' in: " << r.output;
}

// Files whose name holds ".tmp." (a temporary left behind) under `dir`.
int Temporaries(const fs::path& dir) {
  int n = 0;
  for (const auto& e : fs::recursive_directory_iterator(dir)) n += e.path().filename().string().find(".tmp.") != std::string::npos;
  return n;
}

// The corners the real set's detection writes (C.txt of the issue), in `dir`.
std::string SavedCorners(const fs::path& dir) {
  const std::string corners = (dir / "C.txt").string();
  const RunResult r = P4pcal("calibrate --target checkerboard:9x6:25 --images " + kSet + " --output " +
                             (dir / "cam.yaml").string() + " --save-corners " + corners + " --quiet");
  EXPECT_EQ(r.exit_code, kChessboardSetExit) << r.output;
  return corners;
}

TEST(CliHostile, OutputsNeverTouchInputsOrEachOther) {
  const fs::path dir = TempDir("hostile_collide");
  const std::string c = SavedCorners(dir), before = Read(c);
  ExpectOneLine(P4pcal(kCal + " --corners " + c + " --output " + c), 1,
                "--output " + c + " would overwrite the input --corners " + c);
  EXPECT_EQ(Read(c), before);
  // Another spelling of the same file, and a link to it.
  fs::create_symlink(c, dir / "link.txt");
  ExpectOneLine(P4pcal(kCal + " --corners " + c + " --output " + (dir / "link.txt").string()), 1, "would overwrite the input");
  ExpectOneLine(P4pcal(kCal + " --corners " + c + " --output " + (dir / "cam.yaml").string() + " --csv " +
                       (dir / "." / "C.txt").string()),
                1, "would overwrite the input --corners");
  EXPECT_EQ(Read(c), before);
  const std::string x = (dir / "x.yaml").string();
  ExpectOneLine(P4pcal(kCal + " --corners " + c + " --output " + x + " --csv " + x), 1,
                "--output " + x + " and --csv " + x + " are one file");
  ExpectOneLine(P4pcal(kCal + " --corners " + c + " --output " + x + " --ros " + x), 1, "are one file");
  EXPECT_FALSE(fs::exists(x));
  // The budget's design, and its two outputs.
  const std::string cfg = (dir / "cfg.yaml").string();
  fs::copy_file(std::string(P4PCAL_SOURCE_DIR) + "/data/zhu2018_table1.yaml", cfg);
  const std::string design = Read(cfg);
  ExpectOneLine(P4pcal("budget --config " + cfg + " --csv " + cfg), 1, "--csv " + cfg + " would overwrite the input --config");
  EXPECT_EQ(Read(cfg), design);
  const std::string s = (dir / "s").string();
  ExpectOneLine(P4pcal("budget --csv " + s + " --output " + s), 1, "--csv " + s + " and --output " + s + " are one file");
  EXPECT_FALSE(fs::exists(s));
  // An image of the batch, and a report file that is another output.
  const fs::path images = dir / "images";
  fs::create_directories(images);
  fs::copy_file(kSet + "/left01.jpg", images / "left01.jpg");
  ExpectOneLine(P4pcal("pose --camera " + kSet + "/camera.yaml --target checkerboard:9x6:25 --images " + images.string() +
                       " --csv " + (images / "left01.jpg").string()),
                1, "would overwrite the input --images");
  ExpectOneLine(P4pcal(kCal + " --corners " + c + " --output " + x + " --report " + (dir / "rep").string() + " --csv " +
                       (dir / "rep" / "report.md").string()),
                1, "are one file");
  EXPECT_EQ(Temporaries(dir), 0);
}

// `(ulimit -f 20; p4pcal budget --quiet --csv b.csv)` was killed by SIGXFSZ, leaving b.csv.tmp.*;
// calibrate --report left cam.yaml.tmp.* and rep/*.svg.tmp.*.
TEST(CliHostile, AFileSizeLimitIsAWriteErrorAndLeavesNothing) {
  const fs::path dir = TempDir("hostile_xfsz");
  const std::string b = (dir / "b.csv").string();
  ExpectOneLine(Shell("ulimit -f 20; " + kBinary + " budget --quiet --csv " + b), 1, b + ": write failed: File too large");
  EXPECT_FALSE(fs::exists(b));
  const RunResult r = Shell("ulimit -f 20; " + kBinary + " calibrate --target checkerboard:9x6:25 --images " + kSet +
                            " --output " + (dir / "cam.yaml").string() + " --report " + (dir / "rep").string() + " --quiet");
  ExpectOneLine(r, 1, "write failed: File too large");
  EXPECT_FALSE(fs::exists(dir / "cam.yaml"));
  EXPECT_EQ(Temporaries(dir), 0);
}

// A termination signal: outside a write the process ends at once with one line; during one (the
// first output a pipe that is full, so the write waits for its reader) the signal is held until
// every output is whole, then the process ends the same way.
TEST(CliHostile, SignalsEndTheCommandWithWholeOutputsOrNone) {
  const fs::path dir = TempDir("hostile_signal");
  const std::string sim = (dir / "sim.csv").string();
  RunResult r = Shell("(" + kBinary + " simulate --trials 50000000 --csv " + sim + " & p=$!; sleep 1; kill -TERM $p; wait $p; echo status $?)");
  EXPECT_TRUE(Has(r, "p4pcal simulate: stopped by SIGTERM: no output was changed\n")) << r.output;
  EXPECT_TRUE(Has(r, "status 143")) << r.output;
  EXPECT_FALSE(fs::exists(sim));
  const std::string budget = "budget --quiet --estimators paper,closed_form,refined";
  const std::string whole_csv = P4pcal(budget + " --csv /dev/stdout").output;
  ASSERT_GT(whole_csv.size(), 65536u);  // more than a pipe holds: the write waits for the reader
  const std::string fifo = (dir / "fifo").string(), yaml = (dir / "out.yaml").string();
  r = Shell("(mkfifo " + fifo + "; exec 3<>" + fifo + "; " + kBinary + " " + budget + " --csv " + fifo + " --output " + yaml +
            " 2>" + (dir / "err.txt").string() + " & p=$!; for i in $(seq 600); do ls " + dir.string() +
            " | grep -q 'out.yaml.tmp' && break; sleep 0.05; done; ls " + dir.string() + " | grep -c 'out.yaml.tmp'; kill -TERM $p; sleep 0.5; head -c " +
            std::to_string(whole_csv.size()) + " <&3 > " + (dir / "got.csv").string() + "; wait $p; echo status $?)");
  EXPECT_EQ(r.output.rfind("1\n", 0), 0u) << r.output;  // its temporary existed while the pipe was full
  EXPECT_TRUE(Has(r, "status 143")) << r.output;
  EXPECT_EQ(Read(dir / "err.txt"), "p4pcal budget: stopped by SIGTERM after its write: every output is whole or as it was\n");
  EXPECT_EQ(Read(dir / "got.csv"), whole_csv);
  EXPECT_EQ(Read(yaml), P4pcal(budget + " --output /dev/stdout").output);
  EXPECT_EQ(Temporaries(dir), 0);
}

// A 4-byte "RIFF" among good JPEGs ended `pose --images DIR` and `calibrate` with "internal
// error: basic_string::compare", the file unnamed and the batch lost.
TEST(CliHostile, ARiffStubAmongGoodImagesIsOneBadImage) {
  const fs::path dir = TempDir("hostile_riff");
  for (const auto& e : fs::directory_iterator(kSet)) {
    if (e.path().extension() == ".jpg") fs::copy_file(e.path(), dir / e.path().filename());
  }
  Write(dir / "left00.jpg", "RIFF");
  RunResult r = P4pcal("pose --camera " + kSet + "/camera.yaml --target checkerboard:9x6:25 --images " + dir.string() + " --quiet");
  EXPECT_EQ(r.exit_code, 0) << r.output;
  EXPECT_TRUE(Has(r, "left00.jpg: unreadable: cannot decode: 4 bytes is too short to be an image")) << r.output;
  r = P4pcal("calibrate --target checkerboard:9x6:25 --images " + dir.string() + " --output " + (dir / "c.yaml").string() + " --quiet");
  EXPECT_EQ(r.exit_code, kChessboardSetExit) << r.output;
  EXPECT_EQ(Lines(r.output), 2) << r.output;
  EXPECT_TRUE(Has(r, "left00.jpg: unreadable")) << r.output;
}

// A blank 16384 x 16384 PNG with a matching camera ran past 60 s (about 10 minutes estimated).
TEST(CliHostile, ABlankImageAtTheSizeCapIsNotFoundPromptly) {
  const fs::path dir = TempDir("hostile_blank");
  ASSERT_TRUE(cv::imwrite((dir / "blank.png").string(), cv::Mat(16384, 16384, CV_8U, cv::Scalar(128))));
  std::string camera = Read(kSet + "/camera.yaml");
  camera.replace(camera.find("image_width: 640"), 16, "image_width: 16384");
  camera.replace(camera.find("image_height: 480"), 17, "image_height: 16384");
  Write(dir / "camera.yaml", camera);
  const auto start = std::chrono::steady_clock::now();
  const RunResult r = P4pcal("pose --camera " + (dir / "camera.yaml").string() + " --target checkerboard:9x6:25 --images " +
                             (dir / "blank.png").string() + " --quiet");
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  ExpectOneLine(r, 1, "blank.png: not_found");
  EXPECT_LT(seconds, 45.0);  // 2.2 s measured (Release, 2 cores); tests/formats/bad_input_test.cc says why 45
  fs::remove_all(dir);
}

// Out of memory while decoding an image was "internal error: OpenCV ... Failed to allocate",
// nothing named, and the batch ended. A 16384 x 16384 PNG under a 700 MB address-space limit.
TEST(CliHostile, OutOfMemoryOnOneImageIsThatImagesStatus) {
#ifdef P4PCAL_SANITIZED
  GTEST_SKIP() << "a sanitizer reserves more address space than the limit this test sets";
#endif
  const fs::path dir = TempDir("hostile_oom");
  ASSERT_TRUE(cv::imwrite((dir / "big.png").string(), cv::Mat(16384, 16384, CV_8U, cv::Scalar(128))));
  fs::copy_file(kSet + "/left01.jpg", dir / "left01.jpg");
  fs::copy_file(kSet + "/left02.jpg", dir / "left02.jpg");
  const RunResult r = Shell("ulimit -v 700000; " + kBinary + " calibrate --target checkerboard:9x6:25 --images " +
                            (dir / "big.png").string() + " " + (dir / "left01.jpg").string() + " --output " +
                            (dir / "c.yaml").string() + " --quiet");
  // The big image fails alone (out of memory, named); the calibration then lacks views.
  EXPECT_TRUE(Has(r, "big.png: failed: out of memory while decoding or detecting")) << r.output;
  EXPECT_FALSE(Has(r, "internal error")) << r.output;
  const RunResult pose = Shell("ulimit -v 700000; " + kBinary + " pose --camera " + kSet +
                               "/camera.yaml --target checkerboard:9x6:25 --images " + (dir / "big.png").string() + " " +
                               (dir / "left01.jpg").string() + " --quiet");
  EXPECT_EQ(pose.exit_code, 0) << pose.output;
  fs::remove_all(dir);
}

// Nonsense that calibrated with exit 0.
TEST(CliHostile, NonsenseInputIsRefusedWithItsCause) {
  const fs::path dir = TempDir("hostile_nonsense");
  const std::string c = SavedCorners(dir), out = " --output " + (dir / "o.yaml").string();
  // One corner at x = -500000 (fy = 0.0043 px, RMS 11858 px), and one at 1e300.
  std::string text = Read(c);
  const size_t line = text.find('\n', text.find('\n') + 1) + 1;  // the second data line
  const size_t space = text.find(' ', line);
  std::string far = text;
  far.replace(space + 1, far.find(' ', space + 1) - space - 1, "-500000");
  Write(dir / "far.txt", far);
  ExpectOneLine(P4pcal(kCal + " --corners " + (dir / "far.txt").string() + out), 1, "at (-500000, ");
  ExpectOneLine(P4pcal(kCal + " --corners " + (dir / "far.txt").string() + out), 1, "is outside the 640x480 px image");
  far = text;
  far.replace(space + 1, far.find(' ', space + 1) - space - 1, "1e300");
  Write(dir / "huge.txt", far);
  ExpectOneLine(P4pcal(kCal + " --corners " + (dir / "huge.txt").string() + out), 1, "at (1e+300, ");
  // A wrong image size for these corners: "degenerate set of views ... tilt the target" before.
  ExpectOneLine(P4pcal("calibrate --target checkerboard:9x6:25 --image-size 64x48 --corners " + c + out), 1,
                "is outside the 64x48 px image");
  // Every corner scaled by 1e-9: fx = 5.3e-7 px.
  std::istringstream in(text);
  std::ostringstream scaled;
  for (std::string l; std::getline(in, l);) {
    std::istringstream fields(l);
    std::string name, x, y, level;
    if (l.empty() || l[0] == '#' || !(fields >> name >> x >> y >> level) || x == "-") {
      scaled << l << "\n";
      continue;
    }
    scaled << name << ' ' << p4pcal::FormatNumber(std::stod(x) * 1e-9) << ' ' << p4pcal::FormatNumber(std::stod(y) * 1e-9)
           << ' ' << level << "\n";
  }
  Write(dir / "tiny.txt", scaled.str());
  ExpectOneLine(P4pcal(kCal + " --corners " + (dir / "tiny.txt").string() + out), 1, "points span only");
  // Five copies of left01.jpg: fx = 937.7 +- 36.6 px, 11 sigma from the camera's 533.
  const fs::path copies = dir / "copies";
  fs::create_directories(copies);
  for (int i = 1; i <= 5; ++i) fs::copy_file(kSet + "/left01.jpg", copies / ("copy" + std::to_string(i) + ".jpg"));
  ExpectOneLine(P4pcal("calibrate --target checkerboard:9x6:25 --images " + copies.string() + out), 1,
                "only 1 usable view of 5: calibration needs at least 3 (" + (copies / "copy2.jpg").string() +
                    ": the same detections as " + (copies / "copy1.jpg").string());
  // --pixel-sigma 1e300 (an all-infinite covariance) and 1e-300 (exactly 0). Both commands name the
  // option by its table's field, as Python's keyword does (issue 32; pose named the flag before).
  for (const std::string sigma : {"1e300", "1e-300"}) {
    ExpectOneLine(P4pcal(kCal + " --corners " + c + out + " --pixel-sigma " + sigma), 2, "px is outside [1e-06, 1000] px");
    ExpectOneLine(P4pcal("pose --camera " + kSet + "/camera.yaml --target checkerboard:9x6:25 --images " + kSet +
                         " --pixel-sigma " + sigma),
                  2, "pixel_sigma_px " + sigma.substr(0, 2));
  }
  // errors.image_noise_px: 1e10 (errors of 4e8 deg, the table's columns run together).
  std::string design = Read(std::string(P4PCAL_SOURCE_DIR) + "/data/zhu2018_table1.yaml");
  const size_t at = design.find("image_noise_px:");
  design.replace(at, design.find('\n', at) - at, "image_noise_px: 1e10");
  Write(dir / "noisy.yaml", design);
  ExpectOneLine(P4pcal("budget --config " + (dir / "noisy.yaml").string()), 1,
                "image_noise_px 10000000000 px is beyond physical sense: at most 1000 px");
  EXPECT_FALSE(fs::exists(dir / "o.yaml"));
}

// Messages that named the wrong cause, or printed the libraries' own lines first.
TEST(CliHostile, MessagesNameTheRealCause) {
  const fs::path dir = TempDir("hostile_messages");
  const std::string c = SavedCorners(dir), out = " --output " + (dir / "o.yaml").string();
  // A 1 x 1 PNG that sorts first blamed the good left01.jpg.
  const fs::path images = dir / "images";
  fs::create_directories(images);
  for (const auto& e : fs::directory_iterator(kSet)) {
    if (e.path().extension() == ".jpg") fs::copy_file(e.path(), images / e.path().filename());
  }
  ASSERT_TRUE(cv::imwrite((images / "0000.png").string(), cv::Mat(1, 1, CV_8U, cv::Scalar(0))));
  RunResult r = P4pcal("calibrate --target checkerboard:9x6:25 --images " + images.string() + out + " --quiet");
  EXPECT_EQ(r.exit_code, kChessboardSetExit) << r.output;
  EXPECT_TRUE(Has(r, "0000.png: not_found")) << r.output;
  EXPECT_EQ(Lines(r.output), 2) << r.output;
  // A valid float32 TIFF was "corrupt TIFF"; truncated BMP and PGM files and 2-byte BM/P5 files
  // printed OpenCV's "imdecode_('')" lines before p4pcal's.
  cv::Mat gray = cv::imread(kSet + "/left01.jpg", cv::IMREAD_GRAYSCALE), f32;
  gray.convertTo(f32, CV_32F, 1.0 / 255);
  ASSERT_TRUE(cv::imwrite((dir / "f32.tif").string(), f32));
  ASSERT_TRUE(cv::imwrite((dir / "full.bmp").string(), gray));
  ASSERT_TRUE(cv::imwrite((dir / "full.pgm").string(), gray));
  const std::string bmp = Read(dir / "full.bmp"), pgm = Read(dir / "full.pgm");
  Write(dir / "cut.bmp", bmp.substr(0, bmp.size() / 2));
  Write(dir / "cut.pgm", pgm.substr(0, pgm.size() / 2));
  Write(dir / "head.bmp", bmp.substr(0, 40));
  Write(dir / "two.bmp", "BM");
  Write(dir / "two.pgm", "P5");
  const std::string pose = "pose --camera " + kSet + "/camera.yaml --target checkerboard:9x6:25 --quiet --images ";
  ExpectOneLine(P4pcal(pose + (dir / "f32.tif").string()), 1, "unsupported image: 32-bit float samples (TIFF); p4pcal reads PNG, JPEG");
  for (const std::string name : {"cut.bmp", "cut.pgm", "head.bmp", "two.bmp", "two.pgm"}) {
    ExpectOneLine(P4pcal(pose + (dir / name).string()), 1, name + ": unreadable: ");
  }
  // Two glog warnings from Ceres for more threads than cores.
  r = P4pcal(kCal + " --corners " + c + out + " --threads 64 --quiet");
  EXPECT_EQ(r.exit_code, kChessboardSetExit) << r.output;
  EXPECT_EQ(Lines(r.output), 1) << r.output;  // the verdict's one line: no glog line beside it
  EXPECT_TRUE(Has(r, "p4pcal calibrate: not usable yet: ")) << r.output;
  // --corners and --images together: "one of --images or --corners are required".
  ExpectOneLine(P4pcal(kCal + " --corners " + c + " --images " + kSet + out), 2, "--images and --corners exclude each other");
  // A file the kernel sizes as 0 was read as empty: "no corners".
  r = P4pcal(kCal + " --corners /proc/self/status" + out);
  EXPECT_EQ(r.exit_code, 1) << r.output;
  EXPECT_FALSE(Has(r, "no corners")) << r.output;
  EXPECT_TRUE(Has(r, "/proc/self/status:1: expected 'filename x y level'")) << r.output;
}

// ---- Issue 30: the third round ---------------------------------------------------------------

// Loss: --kalibr and --basalt were outside the collision check (the corners file replaced, exit 0);
// overlays collided with inputs, the target file, each other and --csv; render --print replaced
// its own --target file.
TEST(CliHostile, EveryOutputIsCheckedAgainstInputsAndOutputs) {
  const fs::path dir = TempDir("hostile3_collide");
  const std::string c = SavedCorners(dir), before = Read(c);
  const std::string x = (dir / "x.yaml").string();
  ExpectOneLine(P4pcal(kCal + " --model opencv4 --corners " + c + " --output " + x + " --kalibr " + c), 1,
                "--kalibr " + c + " would overwrite the input --corners " + c);
  ExpectOneLine(P4pcal(kCal + " --model kb4 --corners " + c + " --output " + x + " --basalt " + c), 1,
                "--basalt " + c + " would overwrite the input --corners " + c);
  ExpectOneLine(P4pcal(kCal + " --model opencv4 --corners " + c + " --output " + x + " --kalibr " + x), 1,
                "--output " + x + " and --kalibr " + x + " are one file");
  EXPECT_EQ(Read(c), before);
  EXPECT_FALSE(fs::exists(x));
  // Overlays: an input named like an overlay, two images with one stem, the target file, --csv.
  const fs::path images = dir / "images";
  fs::create_directories(images / "a");
  fs::create_directories(images / "b");
  fs::copy_file(kSet + "/left01.jpg", images / "a" / "x.jpg");
  fs::copy_file(kSet + "/left02.jpg", images / "b" / "x.jpg");
  fs::copy_file(kSet + "/left03.jpg", images / "y.jpg");
  cv::imwrite((images / "y.png").string(), cv::imread(kSet + "/left04.jpg"));
  const std::string overlays = (dir / "overlays").string();
  RunResult r = P4pcal("detect --target checkerboard:9x6:25 --images " + (images / "a" / "x.jpg").string() + " " +
                       (images / "b" / "x.jpg").string() + " " + (images / "y.jpg").string() + " " +
                       (images / "y.png").string() + " --overlays " + overlays);
  EXPECT_EQ(r.exit_code, 0) << r.output;
  int written = 0;
  for (const auto& e : fs::directory_iterator(overlays)) written += e.path().extension() == ".png";
  EXPECT_EQ(written, 4) << r.output;  // one overlay per image
  fs::copy_file(kSet + "/left05.jpg", images / "left05.jpg");
  cv::imwrite((images / "left05_overlay.png").string(), cv::imread(kSet + "/left06.jpg"));
  const std::string decoy = Read(images / "left05_overlay.png");
  ExpectOneLine(P4pcal("detect --target checkerboard:9x6:25 --images " + (images / "left05.jpg").string() + " " +
                       (images / "left05_overlay.png").string() + " --overlays " + images.string()),
                1, "would overwrite the input --images");
  EXPECT_EQ(Read(images / "left05_overlay.png"), decoy);
  ExpectOneLine(P4pcal("detect --target checkerboard:9x6:25 --images " + (images / "y.jpg").string() + " --overlays " +
                       overlays + " --csv " + overlays + "/y_overlay.png"),
                1, "are one file");
  // render --print onto its own target file.
  const std::string t = (dir / "t.svg").string();
  Write(t, "target_type: checkerboard\ntargetCols: 6\ntargetRows: 4\nrowSpacingMeters: 0.03\ncolSpacingMeters: 0.03\n");
  const std::string target = Read(t);
  ExpectOneLine(P4pcal("render --target " + t + " --print " + t), 1, "would overwrite the input --target");
  EXPECT_EQ(Read(t), target);
  EXPECT_EQ(Temporaries(dir), 0);
}

// Nonsense and unclear: an empty --shard ran the whole batch; a sheet of 0.001 mm squares was
// printed as 0.08 mm ones; control characters in a file name reached the terminal raw.
TEST(CliHostile, EmptyValuesTinySheetsAndControlCharacters) {
  const fs::path dir = TempDir("hostile3_values");
  ExpectOneLine(P4pcal("simulate --trials 10 --shard ''"), 2, "--shard: an empty value");
  ExpectOneLine(P4pcal("budget --csv ''"), 2, "--csv: an empty value");
  ExpectOneLine(P4pcal("render --target checkerboard:9x6:0.001 --print " + (dir / "s.png").string()), 1,
                "features are below 4 dots at 300 dpi");
  EXPECT_FALSE(fs::exists(dir / "s.png"));
  const std::string name = std::string("x\x1b[2J\x1b]0;PWN\x07.jpg");
  Write(dir / name, "not an image");
  const RunResult r = P4pcal("pose --camera " + kSet + "/camera.yaml --target checkerboard:9x6:25 --quiet --images '" +
                             (dir / name).string() + "'");
  EXPECT_EQ(r.exit_code, 1) << r.output;
  EXPECT_EQ(r.output.find('\x1b'), std::string::npos) << r.output;
  EXPECT_EQ(r.output.find('\x07'), std::string::npos) << r.output;
  EXPECT_TRUE(Has(r, "x\\x1b[2J\\x1b]0;PWN\\x07.jpg")) << r.output;
}

// Injection: report.md carried raw HTML from file names (report.html and the SVGs escape it).
TEST(CliHostile, ReportMarkdownEscapesNames) {
  const fs::path dir = TempDir("hostile3_markdown");
  const fs::path images = dir / "<img src=x onerror=alert(1)>";
  fs::create_directories(images);
  for (const auto& e : fs::directory_iterator(kSet)) {
    if (e.path().extension() == ".jpg") fs::copy_file(e.path(), images / ("|<b>" + e.path().filename().string()));
  }
  // One view duplicated, so that a finding quotes file names.
  fs::copy_file(images / "|<b>left01.jpg", images / "|<b>copy.jpg");
  const RunResult r = P4pcal("calibrate --target checkerboard:9x6:25 --images '" + images.string() + "' --output " +
                             (dir / "cam.yaml").string() + " --report " + (dir / "rep").string() + " --quiet");
  ASSERT_EQ(r.exit_code, kChessboardSetExit) << r.output;
  const std::string md = Read(dir / "rep" / "report.md");
  EXPECT_EQ(md.find("<img"), std::string::npos) << md;
  EXPECT_EQ(md.find("<b>"), std::string::npos) << md;
  EXPECT_NE(md.find("&lt;b&gt;"), std::string::npos) << md;
  // compare-targets: a group name and the design's path.
  std::string design = Read(std::string(P4PCAL_SOURCE_DIR) + "/data/beyond_four_points.yaml");
  for (size_t at; (at = design.find("group: same 450 mm extent")) != std::string::npos;) {
    design.replace(at, 25, "group: '<img src=x onerror=alert(1)>'");
  }
  const fs::path rig = dir / "<svg onload=alert(1)>.yaml";
  Write(rig, design);
  const RunResult c = P4pcal("compare-targets --config '" + rig.string() + "' --trials 20 --markdown " +
                             (dir / "c.md").string());
  ASSERT_EQ(c.exit_code, 0) << c.output;
  const std::string compared = Read(dir / "c.md");
  EXPECT_EQ(compared.find("<img"), std::string::npos) << compared;
  EXPECT_NE(compared.find("## &lt;img src=x onerror=alert(1)&gt;"), std::string::npos) << compared;
  EXPECT_NE(compared.find("`" + rig.string() + "`"), std::string::npos) << compared;  // a code span: no HTML
}

}  // namespace
