// SPDX-License-Identifier: Apache-2.0
// How long calls run (base/run_control.h: threads, progress, cancellation) and the kinds of a
// failed Status (base/error.h): what the Python module maps onto KeyboardInterrupt and
// ValueError / FileNotFoundError / OSError.
#include <atomic>
#include <filesystem>
#include <string>

#include "p4pcal/analysis/design_search.h"
#include "p4pcal/analysis/simulate.h"
#include "p4pcal/base/run_control.h"
#include "p4pcal/calibration/calibration.h"
#include "p4pcal/base/io.h"
#include "p4pcal/formats/calibration_views.h"
#include "p4pcal/vision/image_pose.h"

#include <gtest/gtest.h>

#include "calibration_scenes.h"
#include "test_scenes.h"

namespace p4pcal {
namespace {

// One thread rule for every options struct that runs on threads: 1 to 256, the same message; the
// design search took any count from 1 before, the others 1..256 with "threads must be in 1..256".
// 0 (every core) is the CLI's and Python's, made a count by ThreadsOrEveryCore.
template <typename Options>
void ExpectTheThreadRule(Options options, const char* name) {
  for (int threads : {0, -1, kMaxThreads + 1}) {
    options.run.threads = threads;
    EXPECT_EQ(options.Validate().message(), "threads: expected 1 to 256, got " + std::to_string(threads)) << name;
  }
  for (int threads : {1, kMaxThreads}) {
    options.run.threads = threads;
    EXPECT_TRUE(options.Validate().ok()) << name << " " << threads << ": " << options.Validate().message();
  }
}

TEST(RunControl, OneThreadRuleEverywhere) {
  ExpectTheThreadRule(ImagePoseOptions(), "ImagePoseOptions");
  ExpectTheThreadRule(SimulateOptions(), "SimulateOptions");
  DesignSearchOptions search;  // a valid search but for its threads
  search.requirement.max_sigma(0) = 1e-3;
  search.vary = DesignVariable::ParseList("target.side_mm=50:100").value();
  ExpectTheThreadRule(search, "DesignSearchOptions");
  ExpectTheThreadRule(CalibrateOptions(), "CalibrateOptions");
  EXPECT_EQ(ThreadsOrEveryCore(5), 5);
  EXPECT_EQ(ThreadsOrEveryCore(kMaxThreads + 1), kMaxThreads);
  const int every = ThreadsOrEveryCore(0);
  EXPECT_TRUE(every >= 1 && every <= kMaxThreads) << every;
}

TEST(Cancel, SimulateStopsWithinABlockAndSaysInterrupted) {
  SystemDesign design = testing::Seed();
  SimulateOptions options;
  options.trials = 10000000;  // 10^7 per row: minutes if it did not stop
  CancelFlag cancel{false};
  options.run.cancel = &cancel;
  long long last = 0;
  options.run.progress = [&](long long done, long long) {
    last = done;
    cancel = true;  // after the first block
  };
  const StatusOr<std::vector<SimulationRow>> rows = Simulate(design, options);
  ASSERT_FALSE(rows.ok());
  EXPECT_EQ(rows.status().kind(), StatusKind::kInterrupted);
  // One block of trials per thread at most after the flag (parallel.h: no thread takes another).
  EXPECT_LT(last, 1000000);
}

TEST(Cancel, ABatchOfImagesBeginsNoImageOnceSet) {
  const std::vector<std::string> files = testing::RealFiles();
  const PlanarTarget board = MakeCheckerboardTarget(9, 6, 25).value();
  ImagePoseOptions options;
  CancelFlag cancel{true};
  options.run.cancel = &cancel;
  const std::vector<ImagePose> poses = EstimateImagePoses(files, testing::SyntheticCamera(), board, options);
  ASSERT_EQ(poses.size(), files.size());
  for (const ImagePose& p : poses) EXPECT_TRUE(p.image.empty());  // none reached
  const StatusOr<CalibrationInput> views = CalibrationViewsFromImages(files, board, {}, {2, nullptr, &cancel});
  ASSERT_FALSE(views.ok());
  EXPECT_EQ(views.status().kind(), StatusKind::kInterrupted);
}

TEST(Cancel, CalibrateStopsAtTheSolveAndAnUnsetFlagChangesNothing) {
  const PlanarTarget board = MakeCheckerboardTarget(9, 6, 25).value();
  const std::vector<CalibrationView> views = testing::RealViews(board);
  CalibrateOptions options;
  const Calibration plain = Calibrate(board, 640, 480, views, options).value();
  CancelFlag cancel{false};
  options.run.cancel = &cancel;
  const Calibration watched = Calibrate(board, 640, 480, views, options).value();
  EXPECT_EQ(watched.camera.Parameters(), plain.camera.Parameters());  // bit for bit
  cancel = true;
  const StatusOr<Calibration> stopped = Calibrate(board, 640, 480, views, options);
  ASSERT_FALSE(stopped.ok());
  EXPECT_EQ(stopped.status().kind(), StatusKind::kInterrupted);
}

TEST(StatusKinds, FilesSayWhetherTheyAreMissingOrUnreadable) {
  const std::string dir = ::testing::TempDir() + "/status_kinds";
  std::filesystem::create_directories(dir);
  const StatusOr<std::string> missing = ReadFile(dir + "/nothing.yaml");
  EXPECT_EQ(missing.status().kind(), StatusKind::kFileNotFound);
  EXPECT_EQ(ReadFile(dir + "/nothing/below.yaml").status().kind(), StatusKind::kFileNotFound);
  EXPECT_EQ(ReadFile(dir).status().kind(), StatusKind::kFileError);  // a directory
  EXPECT_EQ(ExpandImagePaths({dir + "/nothing.jpg"}).status().kind(), StatusKind::kFileNotFound);
  EXPECT_EQ(ExpandImagePaths({dir + "/*.png"}).status().kind(), StatusKind::kFileNotFound);
  // Context keeps the kind; a value error is kInvalidInput.
  const Status wrapped = missing.status().WithContext("--camera");
  EXPECT_EQ(wrapped.kind(), StatusKind::kFileNotFound);
  EXPECT_EQ(wrapped.message().rfind("--camera: " + dir + "/nothing.yaml: cannot open", 0), 0u) << wrapped.message();
  EXPECT_EQ(Status::Error("x").kind(), StatusKind::kInvalidInput);
  EXPECT_TRUE(Status::Ok().ok());
  EXPECT_EQ(Status::Ok().kind(), StatusKind::kOk);
}

}  // namespace
}  // namespace p4pcal
