// SPDX-License-Identifier: Apache-2.0
// Issue 16, the second round of hostile input, at the library's public entries: each case here
// once threw, hung, or returned a number for nonsense. Each now returns an error naming the cause
// (or, for a batch, that image's status), and no exception leaves the library.
#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <climits>
#include <limits>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "fuzz/fuzz_entries.h"
#include "p4pcal/analysis/budget.h"
#include "p4pcal/base/camera.h"
#include "p4pcal/base/io.h"
#include "p4pcal/base/pose.h"
#include "p4pcal/base/target.h"
#include "p4pcal/calibration/calibrate.h"
#include "p4pcal/estimators/estimator.h"
#include "p4pcal/formats/calibration_views.h"
#include "p4pcal/formats/camera_file.h"
#include "p4pcal/formats/design_file.h"
#include "p4pcal/formats/target_spec.h"
#include "p4pcal/vision/detect.h"
#include "p4pcal/vision/image_pose.h"
#include "p4pcal/vision/render.h"
#include "test_scenes.h"

namespace p4pcal {
namespace {

namespace fs = std::filesystem;

const std::string kSource = P4PCAL_SOURCE_DIR;
const std::string kSet = kSource + "/data/opencv-chessboard-9x6-left";

fs::path TempDir(const std::string& name) {
  const fs::path dir = fs::temp_directory_path() / ("p4pcal_hostile_" + name);
  fs::remove_all(dir);
  fs::create_directories(dir);
  return dir;
}

void Write(const fs::path& path, const std::string& bytes) { std::ofstream(path, std::ios::binary) << bytes; }

bool Contains(const Status& s, const std::string& needle) { return s.message().find(needle) != std::string::npos; }

std::vector<std::string> RealFiles() {
  std::vector<std::string> files;
  for (const auto& e : fs::directory_iterator(kSet)) {
    if (e.path().extension() == ".jpg") files.push_back(e.path().string());
  }
  std::sort(files.begin(), files.end());
  return files;
}

// The real set's views as p4pcal detects them (13 views of a 9 x 6 board, 640 x 480).
const std::vector<CalibrationView>& RealViews() {
  static const std::vector<CalibrationView> views = [] {
    const PlanarTarget board = MakeCheckerboardTarget(9, 6, 25).value();
    return CalibrationViewsFromImages(RealFiles(), board, {}, 2).value().views;
  }();
  return views;
}

const PlanarTarget& Board() {
  static const PlanarTarget board = MakeCheckerboardTarget(9, 6, 25).value();
  return board;
}

// Every corpus input of every fuzz target, replayed through the entries the fuzzers drive
// (fuzz_entries.h): none throws. The corpora hold each finding as a regression_* input.
TEST(HostileInput, NoExceptionLeavesTheLibraryOnTheFuzzCorpora) {
  const std::vector<std::pair<std::string, void (*)(const std::string&)>> targets = {
      {"design", &fuzz::Design},          {"camera_file", &fuzz::CameraFile}, {"target_spec", &fuzz::TargetSpec},
      {"corners_file", &fuzz::CornersFile}, {"image_detect", &fuzz::ImageDetect}};
  int inputs = 0;
  for (const auto& [name, entry] : targets) {
    for (const auto& e : fs::directory_iterator(kSource + "/tests/fuzz/corpus/" + name)) {
      const std::string bytes = ReadFile(e.path().string(), kMaxImageFileBytes).value();
      EXPECT_NO_THROW(entry(bytes)) << e.path();
      // Each input cut short and with its first bytes alone: the short files users make by accident.
      for (size_t n : {size_t{0}, size_t{1}, size_t{2}, size_t{4}, size_t{8}, bytes.size() / 2}) {
        EXPECT_NO_THROW(entry(bytes.substr(0, n))) << e.path() << " cut to " << n << " bytes";
      }
      ++inputs;
    }
  }
  EXPECT_GE(inputs, 25);
}

// Issue 16's findings as regression inputs of the corpora: each a named error from its parser.
TEST(HostileInput, CorpusRegressionsAreNamedErrors) {
  const std::string corpus = kSource + "/tests/fuzz/corpus/";
  EXPECT_TRUE(Contains(LoadSystemDesign(corpus + "design/regression_image_noise_1e10.yaml").status(),
                       "errors: image_noise_px 10000000000 px is beyond physical sense"));
  EXPECT_TRUE(Contains(LoadCameraFile(corpus + "camera_file/regression_focal_below_a_pixel.yaml").status(),
                       "fx 0.5 px: must be at least 1 px"));
  EXPECT_TRUE(Contains(LoadCameraFile(corpus + "camera_file/regression_width_int_max.yaml").status(), "at most 268435456 px"));
  const PlanarTarget board = MakeCheckerboardTarget(4, 3, 10).value();
  for (const auto& [file, why] : std::vector<std::pair<std::string, std::string>>{
           {"regression_point_far_outside.vnl", "img1.png: point 7 at (-500000, 150) px is outside the 640x480 px image"},
           {"regression_points_scaled_1e-9.vnl", "points span only"}}) {
    const std::vector<CalibrationView> views = CalibrationViewsFromCornersFile(corpus + "corners_file/" + file, board).value();
    EXPECT_TRUE(Contains(Calibrate(board, 640, 480, views).status(), why)) << file;
  }
  DetectOptions options;
  EXPECT_EQ(DetectTargetInFile(corpus + "image_detect/regression_riff_4_bytes", Board(), options).status,
            DetectionStatus::kUnreadable);
  EXPECT_EQ(DetectTargetInFile(corpus + "image_detect/regression_riff_7_bytes", Board(), options).status,
            DetectionStatus::kUnreadable);
}

// Issue 16: a 4-byte file holding "RIFF" threw std::out_of_range from the signature check, and
// ended `pose --images DIR` with "internal error".
TEST(HostileInput, ShortFilesAreUnreadableNotExceptions) {
  const fs::path dir = TempDir("short");
  for (const std::string& bytes : {std::string("RIFF"), std::string("BM"), std::string("P5"), std::string("II*\0", 4),
                                  std::string("\xFF\xD8", 2), std::string("\x89PNG", 4)}) {
    Write(dir / "x.img", bytes);
    Detection d;
    ASSERT_NO_THROW(d = DetectTargetInFile((dir / "x.img").string(), Board()));
    EXPECT_EQ(d.status, DetectionStatus::kUnreadable) << bytes;
    EXPECT_NE(d.message.find("too short"), std::string::npos) << d.message;
  }
}

// A valid float TIFF was "corrupt TIFF"; it is a valid image of a depth p4pcal does not read.
TEST(HostileInput, ValidButUnsupportedImagesNameTheFormatsThatAre) {
  const fs::path dir = TempDir("float_tiff");
  cv::Mat image(48, 64, CV_32F, cv::Scalar(0.5));
  ASSERT_TRUE(cv::imwrite((dir / "f.tif").string(), image));
  const Detection d = DetectTargetInFile((dir / "f.tif").string(), Board());
  EXPECT_EQ(d.status, DetectionStatus::kUnreadable);
  EXPECT_NE(d.message.find("unsupported image: 32-bit float samples (TIFF)"), std::string::npos) << d.message;
  EXPECT_NE(d.message.find("PNG, JPEG, TIFF"), std::string::npos) << d.message;
  Write(dir / "g.gif", std::string("GIF89a\x01\x00\x01\x00\x00\x00\x00;", 14));
  const Detection gif = DetectTargetInFile((dir / "g.gif").string(), Board());
  EXPECT_NE(gif.message.find("unsupported image format: GIF (p4pcal reads PNG, JPEG"), std::string::npos) << gif.message;
}

// Bounded work: an image without a target at the largest size p4pcal decodes is searched in at
// most kMaxSearchPixels, so every detector returns promptly. Measured here (2 cores, Release):
// 2.2 s (chessboard), 1.2 s (circle grid), 1.1 s (square) for the whole file; before, the
// chessboard ran past 60 s (about 10 min estimated) and the circle grid 46 s. The bound asserted
// is 20x the measurement, for sanitizer builds; a regression to the full-resolution search
// exceeds it by far.
TEST(HostileInput, DetectionWithoutATargetIsBoundedAt16384Squared) {
  const fs::path dir = TempDir("blank16k");
  const std::string path = (dir / "blank.png").string();
  ASSERT_TRUE(cv::imwrite(path, cv::Mat(16384, 16384, CV_8U, cv::Scalar(128))));
  for (const std::string spec : {"checkerboard:9x6:25", "acircles:4x11:20", "square:450:40"}) {
    const auto start = std::chrono::steady_clock::now();
    const Detection d = DetectTargetInFile(path, ParseTargetSpec(spec).value());
    const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    EXPECT_NE(d.status, DetectionStatus::kOk) << spec;
    EXPECT_LT(seconds, 45.0) << spec;
  }
  fs::remove_all(dir);
}

// The search image is the image up to the cap, and a reduction of at most the cap above it.
TEST(HostileInput, LargeImagesAreSearchedReducedAndMeasuredAtFullResolution) {
  // The real left01 scaled 4096 x 3072 (OpenCV 4.6's own call: not found, 3.4 s): found, and its
  // corners land on the scaled corners of the 640 x 480 view within the interpolation's error
  // (0.2 px at 640 x 480 is 1.3 px at 6.4 x; the tolerance is 2 px).
  const cv::Mat small = cv::imread(kSet + "/left01.jpg", cv::IMREAD_GRAYSCALE);
  cv::Mat large;
  cv::resize(small, large, cv::Size(4096, 3072), 0, 0, cv::INTER_CUBIC);
  const Detection d_small = DetectTarget(small, Board());
  const Detection d_large = DetectTarget(large, Board());
  ASSERT_EQ(d_small.status, DetectionStatus::kOk);
  ASSERT_EQ(d_large.status, DetectionStatus::kOk) << d_large.message;
  EXPECT_NE(d_large.message.find("reduction"), std::string::npos) << d_large.message;
  for (int i = 0; i < Board().size(); ++i) {
    const Eigen::Vector2d scaled = (d_small.pixels[i] + Eigen::Vector2d(0.5, 0.5)) * 6.4 - Eigen::Vector2d(0.5, 0.5);
    EXPECT_LT((d_large.pixels[i] - scaled).norm(), 2.0) << i;
  }
}

// Five copies of one image calibrated (fx 937.7 +- 36.6 px against the camera's 533): one pose
// seen five times determines nothing, and the covariance counted its noise five times.
TEST(HostileInput, CopiesOfOneViewAreNotNewViews) {
  std::vector<CalibrationView> views(5, RealViews()[0]);
  for (size_t i = 0; i < views.size(); ++i) views[i].name = "copy" + std::to_string(i) + ".jpg";
  const StatusOr<Calibration> c = Calibrate(Board(), 640, 480, views);
  ASSERT_FALSE(c.ok());
  EXPECT_TRUE(Contains(c.status(), "only 1 usable view of 5")) << c.status().message();
  EXPECT_TRUE(Contains(c.status(), "the same detections as copy0.jpg")) << c.status().message();
  // Among distinct views, a copy is left out with its reason and the rest calibrate alike.
  std::vector<CalibrationView> with_copy = RealViews();
  with_copy.push_back(with_copy[3]);
  with_copy.back().name = "again.jpg";
  const Calibration a = Calibrate(Board(), 640, 480, RealViews()).value();
  const Calibration b = Calibrate(Board(), 640, 480, with_copy).value();
  EXPECT_STREQ(b.views.back().StatusName(), "not_used");
  EXPECT_NE(b.views.back().message.find("the same detections as"), std::string::npos);
  EXPECT_EQ(a.camera.fx_px, b.camera.fx_px);
  EXPECT_EQ(a.StdDev()(0), b.StdDev()(0));
}

// Points outside the image: one corner at x = -500000 gave fy = 0.0043 px, exit 0; one at 1e300
// and a wrong image size (64 x 48 for 640 x 480 corners) were "degenerate set of views".
TEST(HostileInput, PointsOutsideTheImageNameTheViewAndPoint) {
  std::vector<CalibrationView> views = RealViews();
  views[2].pixels_px[16](0) = -500000;
  StatusOr<Calibration> c = Calibrate(Board(), 640, 480, views);
  ASSERT_FALSE(c.ok());
  EXPECT_TRUE(Contains(c.status(), views[2].name + ": point 17 at (-500000, ")) << c.status().message();
  EXPECT_TRUE(Contains(c.status(), "outside the 640x480 px image")) << c.status().message();
  views[2].pixels_px[16](0) = 1e300;
  EXPECT_TRUE(Contains(Calibrate(Board(), 640, 480, views).status(), "point 17 at (1e+300, ")) ;
  EXPECT_TRUE(Contains(Calibrate(Board(), 64, 48, RealViews()).status(), "outside the 64x48 px image"));
  // On the edge (the image covers -0.5 .. w - 0.5) and within the 1 px margin: accepted.
  views = RealViews();
  views[2].pixels_px[16] = Eigen::Vector2d(-1.4, 479.4);
  EXPECT_TRUE(Calibrate(Board(), 640, 480, views).ok());
}

// Every corner scaled by 1e-9: fx = 5.3e-7 px, exit 0.
TEST(HostileInput, PointsThatSpanNoPixelsAreNotAView) {
  std::vector<CalibrationView> views = RealViews();
  for (CalibrationView& v : views) {
    for (Eigen::Vector2d& x : v.pixels_px) x *= 1e-9;
  }
  const StatusOr<Calibration> c = Calibrate(Board(), 640, 480, views);
  ASSERT_FALSE(c.ok());
  EXPECT_TRUE(Contains(c.status(), "only 0 usable views of 13")) << c.status().message();
  EXPECT_TRUE(Contains(c.status(), "points span only")) << c.status().message();
  EXPECT_TRUE(Contains(c.status(), "are they in pixels?")) << c.status().message();
}

// An image size of INT_MAX was taken; the cap is the decoder's, 2^28 px.
TEST(HostileInput, ImageSizesBeyondTheCapAreRefused) {
  for (const auto& [w, h] : std::vector<std::pair<int, int>>{{INT_MAX, 480}, {640, INT_MAX}, {65536, 65536}, {0, 480}}) {
    const Status s = Calibrate(Board(), w, h, RealViews()).status();
    EXPECT_TRUE(Contains(s, "each side must be positive and the image at most 268435456 px")) << w << "x" << h << ": " << s.message();
  }
  Intrinsics camera = testing::Seed().camera;
  camera.width_px = 65536;
  camera.height_px = 65536;
  EXPECT_TRUE(Contains(camera.Validate(), "at most 268435456 px"));
}

// A focal length below a pixel is no camera (a camera file, a design, a calibration's result).
TEST(HostileInput, FocalLengthsBelowAPixelAreRefused) {
  Intrinsics camera = testing::Seed().camera;
  camera.fx_px = 0.5;
  EXPECT_TRUE(Contains(camera.Validate(), "fx 0.5 px: must be at least 1 px"));
  camera.fx_px = 1.0;
  EXPECT_TRUE(camera.Validate().ok());
}

// --pixel-sigma 1e300 wrote an all-infinite covariance, 1e-300 one of exactly 0.
TEST(HostileInput, PixelSigmasOutsideTheirRangeAreRefusedEverywhere) {
  for (double sigma : {1e300, 1e-300, 2e3, 5e-7, -1.0}) {
    CalibrateOptions calibrate;
    calibrate.pixel_sigma_px = sigma;
    EXPECT_TRUE(Contains(calibrate.Validate(), "px is outside [1e-06, 1000] px")) << sigma;
    ImagePoseOptions pose;
    pose.pixel_sigma_px = sigma;
    EXPECT_TRUE(Contains(pose.Validate(), "is outside [1e-06, 1000] px")) << sigma;
    EstimatorOptions estimator;
    estimator.refine.pixel_sigma_px = sigma;
    EXPECT_FALSE(estimator.Validate().ok()) << sigma;
    CovarianceOptions covariance;
    covariance.point_sigmas_px.assign(4, sigma);
    EXPECT_TRUE(Contains(covariance.Validate(4), "sigma of point 1")) << sigma;
  }
  for (double sigma : {0.0, 1e-6, 0.2, 1e3}) {
    CalibrateOptions calibrate;
    calibrate.pixel_sigma_px = sigma;
    EXPECT_TRUE(calibrate.Validate().ok()) << sigma;
  }
}

// A design's error sizes beyond physical sense (image_noise_px 1e10 gave errors of 4e8 deg).
TEST(HostileInput, DesignErrorSizesBeyondPhysicalSenseAreRefused) {
  auto with = [](auto set) {
    ErrorSources e;
    set(&e);
    return e.Validate();
  };
  EXPECT_TRUE(Contains(with([](ErrorSources* e) { e->image_noise_px = 1e10; }), "image_noise_px 10000000000 px is beyond physical sense: at most 1000 px"));
  EXPECT_TRUE(Contains(with([](ErrorSources* e) { e->distortion_percent = 150; }), "distortion_percent 150 % is beyond"));
  EXPECT_TRUE(Contains(with([](ErrorSources* e) { e->focal_length_percent = 101; }), "focal_length_percent"));
  EXPECT_TRUE(Contains(with([](ErrorSources* e) { e->target_points_mm = 2e3; }), "target_points_mm"));
  EXPECT_TRUE(Contains(with([](ErrorSources* e) { e->principal_point_px = Eigen::Vector2d(0, -2e4); }), "principal_point_px"));
  EXPECT_TRUE(with([](ErrorSources* e) { *e = testing::Seed().errors; }).ok());
}

// A zero or non-orthonormal rotation was accepted as a pose.
TEST(HostileInput, RotationsThatAreNotRotationsAreRefused) {
  const Intrinsics camera = testing::Seed().camera;
  const PlanarTarget& square = testing::Seed().target;
  Pose pose = testing::SeedPose(10, 20, 30);
  ASSERT_TRUE(pose.Validate().ok());
  const Eigen::Matrix3d good = pose.rotation;
  for (const Eigen::Matrix3d& bad : {Eigen::Matrix3d(Eigen::Matrix3d::Zero()), Eigen::Matrix3d(2 * good),
                                     Eigen::Matrix3d(-good), Eigen::Matrix3d(good + 1e-4 * Eigen::Matrix3d::Ones())}) {
    pose.rotation = bad;
    EXPECT_TRUE(Contains(pose.Validate(), "is not a rotation"));
    EXPECT_TRUE(Contains(ProjectTarget(camera, pose, square).status(), "is not a rotation"));
    EXPECT_TRUE(Contains(ComputeBudget(Estimator::kRefined, camera, square, pose, testing::Seed().errors).status(),
                         "is not a rotation"));
    EXPECT_TRUE(Contains(RenderTarget(camera, square, pose).status(), "is not a rotation"));
  }
  pose.rotation = good;
  pose.translation_mm(0) = std::numeric_limits<double>::quiet_NaN();
  EXPECT_TRUE(Contains(pose.Validate(), "translation is not finite"));
}

// EstimatePose (Python's estimate_pose) returned pitch -89.3 deg for 54 collinear pixels.
TEST(HostileInput, CollinearPixelsDetermineNoPose) {
  const Intrinsics camera = LoadCameraFile(kSet + "/camera.yaml").value();
  std::vector<Eigen::Vector2d> line;
  for (int i = 0; i < Board().size(); ++i) line.emplace_back(100 + 7.0 * i, 50 + 3.0 * i);
  for (Estimator e : {Estimator::kRefined, Estimator::kClosedForm, Estimator::kPaper}) {
    EstimatorOptions options;
    options.estimator = e;
    const Status s = EstimatePose(camera, Board(), line, options).status();
    EXPECT_TRUE(Contains(s, "the 54 image points lie on one line")) << s.message();
  }
  // A real view passes.
  EXPECT_TRUE(EstimatePose(camera, Board(), RealViews()[0].pixels_px).ok());
}

// A bad image in a batch is that image's status, whatever the cause; the rest go on.
TEST(HostileInput, ABadImageNeverEndsABatch) {
  const fs::path dir = TempDir("batch");
  std::vector<std::string> files = {RealFiles()[0], (dir / "riff.jpg").string(), RealFiles()[1]};
  Write(files[1], "RIFF");
  const Intrinsics camera = LoadCameraFile(kSet + "/camera.yaml").value();
  ImagePoseOptions options;
  options.run.threads = 2;
  const std::vector<ImagePose> poses = EstimateImagePoses(files, camera, Board(), options);
  ASSERT_EQ(poses.size(), 3u);
  EXPECT_TRUE(poses[0].ok());
  EXPECT_EQ(poses[1].detection.status, DetectionStatus::kUnreadable);
  EXPECT_TRUE(poses[2].ok());
}

// A 1 x 1 PNG that sorted first set the calibration's image size and blamed the good images.
TEST(HostileInput, AStrayImageDoesNotSetTheImageSize) {
  const fs::path dir = TempDir("stray");
  std::vector<std::string> files = RealFiles();
  files.insert(files.begin(), (dir / "0000.png").string());
  ASSERT_TRUE(cv::imwrite(files[0], cv::Mat(1, 1, CV_8U, cv::Scalar(0))));
  const CalibrationInput input = CalibrationViewsFromImages(files, Board(), {}, 2).value();
  EXPECT_EQ(input.width_px, 640);
  EXPECT_EQ(input.height_px, 480);
  EXPECT_NE(input.views[0].status, DetectionStatus::kOk);
}

// Files the kernel sizes as 0 (/proc) were read as empty: "no corners".
TEST(HostileInput, PseudoFilesAreReadWhole) {
  const StatusOr<std::string> status = ReadFile("/proc/self/status");
  ASSERT_TRUE(status.ok()) << status.status().message();
  EXPECT_NE(status->find("Name:"), std::string::npos);
  EXPECT_FALSE(ReadFile("/proc/self/status", 16).ok());  // the cap still holds
}

// Outputs never touch inputs or each other, however the path is spelled.
TEST(HostileInput, OutputCollisionsAreFoundThroughLinksAndSpellings) {
  const fs::path dir = TempDir("collide");
  Write(dir / "in.txt", "input");
  fs::create_symlink(dir / "in.txt", dir / "link.txt");
  fs::create_hard_link(dir / "in.txt", dir / "hard.txt");
  const std::string in = (dir / "in.txt").string();
  for (const std::string& other : {in, (dir / "link.txt").string(), (dir / "hard.txt").string(),
                                  (dir / "." / "in.txt").string(), (dir / "sub" / ".." / "in.txt").string()}) {
    fs::create_directories(dir / "sub");
    const Status s = CheckOutputFiles({{"--corners", in}}, {{"--output", other}});
    EXPECT_TRUE(Contains(s, "--output " + other + " would overwrite the input --corners " + in)) << s.message();
  }
  const std::string a = (dir / "new.yaml").string(), a2 = (dir / "sub" / ".." / "new.yaml").string();
  EXPECT_TRUE(Contains(CheckOutputFiles({}, {{"--output", a}, {"--csv", a2}}), "--output " + a + " and --csv " + a2 + " are one file"));
  fs::create_symlink(dir / "dangling-target.yaml", dir / "dangling.yaml");
  EXPECT_TRUE(Contains(CheckOutputFiles({}, {{"--output", (dir / "dangling-target.yaml").string()},
                                            {"--ros", (dir / "dangling.yaml").string()}}),
                       "are one file"));
  EXPECT_TRUE(CheckOutputFiles({{"--corners", in}}, {{"--output", a}, {"--csv", "/dev/null"}, {"--ros", "/dev/null"}}).ok());
  // The writer refuses the same: nothing is written.
  EXPECT_FALSE(WriteFilesAtomically({{a, "1"}, {a2, "2"}}).ok());
  EXPECT_FALSE(fs::exists(a));
}

// ---- Issue 30: the third round ---------------------------------------------------------------

// Files that were read as something they are not: a camchain without cam0 used cam7 silently; a
// Basalt pinhole camera with k1..k4 dropped them; a Kalibr target of 1e308 m squares was
// accepted as inf mm (and a tag of 1e308 m was blamed on target_type).
TEST(HostileInput, FilesAreReadAsWhatTheySayOrRefused) {
  const std::string corpus = kSource + "/tests/fuzz/corpus/camera_file/";
  EXPECT_TRUE(Contains(LoadCameraFile(corpus + "regression_kalibr_no_cam0.yaml").status(),
                       "cam0: missing (the camchain holds cam7, cam3)"));
  EXPECT_TRUE(Contains(LoadCameraFile(corpus + "regression_basalt_pinhole_k1.json").status(),
                       "value0.intrinsics[0].intrinsics.k1: a pinhole camera has no such parameter"));
  const fs::path dir = TempDir("round3_kalibr_target");
  const std::string board = (dir / "board.yaml").string(), grid = (dir / "grid.yaml").string();
  Write(board, "target_type: checkerboard\ntargetCols: 6\ntargetRows: 4\nrowSpacingMeters: 1e308\ncolSpacingMeters: 1e308\n");
  EXPECT_TRUE(Contains(ParseTargetSpec(board).status(), "rowSpacingMeters: must be at most 1000 m"));
  Write(grid, "target_type: aprilgrid\ntagCols: 6\ntagRows: 6\ntagSize: 1e308\ntagSpacing: 0.3\n");
  EXPECT_TRUE(Contains(ParseTargetSpec(grid).status(), "tagSize: must be at most 1000 m"));
}

// Issue 30: a too-deep Kalibr, Basalt or design file said "line 1: bad file" (yaml-cpp's message
// at its 500 levels), a too-large one "not a p4pcal file". Each names the file, the line and the
// limit now, and the file kinds alike.
TEST(HostileInput, DeepAndLargeFilesSayWhatIsWrong) {
  const std::string deep = std::string(100000, '[') + std::string(100000, ']');
  std::string dashes;  // a sequence in a sequence ..., 100 000 deep, on one line
  for (int k = 0; k < 100000; ++k) dashes += "- ";
  for (const auto& [name, text] : {std::pair<std::string, std::string>{"camchain.yaml", "cam0:\n  camera_model: pinhole\n  intrinsics: " + deep + "\n"},
                                   {"calib.json", "{\"value0\": {\"intrinsics\": " + deep + "}}"},
                                   // OpenCV's FileStorage recursed to a stack overflow (SIGSEGV) on these two.
                                   {"camera.yaml", "%YAML:1.0\n---\ncamera_matrix: " + deep + "\n"},
                                   {"dashes.yaml", "%YAML:1.0\n---\ncamera_matrix:\n" + dashes + "1\n"}}) {
    const Status s = ParseCameraFile(text, name).status();
    EXPECT_TRUE(Contains(s, name + ": line ")) << s.message();
    EXPECT_TRUE(Contains(s, " levels deep: deeper than any file p4pcal reads")) << s.message();
  }
  const Status design = ParseSystemDesign("camera: " + deep + "\n", "design.yaml").status();
  EXPECT_TRUE(Contains(design, "design.yaml: line 1: nested 500 or more levels deep")) << design.message();
  // 2^20 aliased nodes in a camchain.
  std::string bomb = "a: &a [1, 1]\n";
  for (int level = 0; level < 20; ++level) {
    bomb += "l" + std::to_string(level) + ": &l" + std::to_string(level) + " [*" + (level == 0 ? std::string("a") : "l" + std::to_string(level - 1)) +
            ", *" + (level == 0 ? std::string("a") : "l" + std::to_string(level - 1)) + "]\n";
  }
  const Status large = ParseCameraFile("cam0:\n  camera_model: pinhole\n" + bomb, "bomb-camchain.yaml").status();
  EXPECT_TRUE(Contains(large, "bomb-camchain.yaml: more than 200000 YAML nodes (aliases included): larger than any file p4pcal reads"))
      << large.message();
}

// A pose was "ok" at residuals no detector makes: a camera file with k1 = 1e15 (an estimated
// pixel sigma of 3044 px) or fx = 5 px (45.8 px). The true camera's pose of the same points is ok.
TEST(HostileInput, APoseAtResidualsNoDetectorMakesIsNotOk) {
  Intrinsics truth = testing::DistortedCamera();
  truth.distortion = Distortion{};
  const PlanarTarget board = MakeCheckerboardTarget(9, 6, 100).value();
  const Pose pose = Pose::FromAttitude(Attitude::FromDegrees(10, 40, -30), Eigen::Vector3d(-100, -50, 1500));
  Detection d;
  d.status = DetectionStatus::kOk;
  d.pixels = ProjectTarget(truth, pose, board).value();
  for (int i = 0; i < board.size(); ++i) d.ids.push_back(i);
  EXPECT_TRUE(PoseFromDetection(truth, board, d, {}, "truth").ok());
  Intrinsics folded = truth, tiny = truth;
  folded.distortion.k1 = 1e15;
  tiny.fx_px = tiny.fy_px = 5;
  // k1 = 1e15 folds every one of these points (no undistortion): refused before the fit.
  EXPECT_EQ(PoseFromDetection(folded, board, d, {}, "folded").status, PoseStatus::kEstimationFailed);
  const ImagePose p = PoseFromDetection(tiny, board, d, {}, "tiny");
  EXPECT_EQ(p.status, PoseStatus::kEstimationFailed) << p.message;
  EXPECT_NE(p.message.find("px RMS, more than any detector's error (limit 5 px)"), std::string::npos) << p.message;
  ImagePoseOptions unlimited;
  unlimited.max_rms_px = 0;
  EXPECT_TRUE(PoseFromDetection(tiny, board, d, unlimited, "tiny").ok());
}

// pose --target square:450 on uniform noise said ok with sigmas of 0.2-0.4 deg (5 of 5 images,
// and on 4096 x 4096 binary noise): blobs that a threshold cuts out of noise are not markers.
TEST(HostileInput, NoiseHoldsNoSquare) {
  const PlanarTarget square = MakeSquareTarget(450).value();
  cv::RNG rng(20261223);
  for (int i = 0; i < 5; ++i) {
    cv::Mat noise(480, 640, CV_8U);
    rng.fill(noise, cv::RNG::UNIFORM, 0, 256);
    const Detection d = DetectTarget(noise, square);
    EXPECT_NE(d.status, DetectionStatus::kOk) << "uniform noise " << i << ": " << d.message;
  }
  cv::Mat binary(1024, 1024, CV_8U);
  rng.fill(binary, cv::RNG::UNIFORM, 0, 2);
  binary *= 255;
  EXPECT_NE(DetectTarget(binary, square).status, DetectionStatus::kOk);
  // The seed's rendered square is still found (the renders of data/seed-square-table4).
  const std::vector<std::string> renders =
      ExpandImagePaths({kSource + "/data/seed-square-table4"}).value();
  ASSERT_FALSE(renders.empty());
  for (const std::string& f : renders) {
    EXPECT_EQ(DetectTarget(cv::imread(f, cv::IMREAD_GRAYSCALE), MakeSquareTarget(450, 40).value()).status,
              DetectionStatus::kOk) << f;
  }
}

}  // namespace
}  // namespace p4pcal
