// SPDX-License-Identifier: Apache-2.0
#include "p4pcal/vision/image_pose.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include <opencv2/calib3d.hpp>
#include <opencv2/imgcodecs.hpp>

#include "p4pcal/base/camera.h"
#include "p4pcal/base/io.h"
#include "p4pcal/base/target.h"
#include "p4pcal/formats/camera_file.h"
#include "p4pcal/formats/pose_report.h"
#include "p4pcal/formats/target_spec.h"
#include "test_cli.h"

namespace p4pcal {
namespace {

const std::string kSet = P4PCAL_SOURCE_DIR "/data/opencv-chessboard-9x6-left";

Intrinsics SetCamera() { return LoadCameraFile(kSet + "/camera.yaml").value(); }
PlanarTarget Board() { return ParseTargetSpec("checkerboard:9x6:25").value(); }

std::vector<std::string> SetImages() { return ExpandImagePaths({kSet}).value(); }

TEST(ImagePose, ExpandsDirectoriesAndGlobsSorted) {
  const std::vector<std::string> all = SetImages();
  ASSERT_EQ(all.size(), 13u);
  EXPECT_TRUE(std::is_sorted(all.begin(), all.end()));
  EXPECT_EQ(ExpandImagePaths({kSet + "/left1*.jpg"}).value().size(), 4u);
  const auto empty_dir = p4pcal::testing::TempDir("no_images");
  const StatusOr<std::vector<std::string>> none = ExpandImagePaths({empty_dir.string()});
  ASSERT_FALSE(none.ok());
  EXPECT_NE(none.status().message().find("has no images"), std::string::npos);
  EXPECT_FALSE(ExpandImagePaths({kSet + "/*.png"}).ok());
  EXPECT_FALSE(ExpandImagePaths({"/nonexistent.jpg"}).ok());
}

// On the real set, with the shipped camera file: every view succeeds, and the attitude is
// OpenCV solvePnP's (ITERATIVE) on the same corners within 1e-4 deg: both minimise the same
// reprojection error through the same distortion model.
TEST(ImagePose, RealSetMatchesOpenCvSolvePnP) {
  const Intrinsics camera = SetCamera();
  const PlanarTarget board = Board();
  const std::vector<ImagePose> poses = EstimateImagePoses(SetImages(), camera, board, {});
  const cv::Matx33d k(camera.fx_px, 0, camera.cx_px, 0, camera.fy_px, camera.cy_px, 0, 0, 1);
  const std::vector<double> dist = {camera.distortion.k1, camera.distortion.k2, camera.distortion.p1,
                                    camera.distortion.p2, camera.distortion.k3};
  std::vector<cv::Point3d> object;
  for (const auto& p : board.points_mm) object.emplace_back(p(0), p(1), 0);
  for (const ImagePose& p : poses) {
    ASSERT_TRUE(p.ok()) << p.image << ": " << p.message;
    std::vector<cv::Point2d> image;
    for (const auto& px : p.detection.pixels) image.emplace_back(px(0), px(1));
    cv::Vec3d rvec, tvec;
    cv::solvePnP(object, image, k, dist, rvec, tvec, false, cv::SOLVEPNP_ITERATIVE);
    const Attitude expected = AttitudeFromRotation(RotationFromRvec({rvec[0], rvec[1], rvec[2]}));
    EXPECT_NEAR(DegFromRad(p.estimate.attitude.azimuth_rad), DegFromRad(expected.azimuth_rad), 1e-4) << p.image;
    EXPECT_NEAR(DegFromRad(p.estimate.attitude.pitch_rad), DegFromRad(expected.pitch_rad), 1e-4) << p.image;
    EXPECT_NEAR(DegFromRad(p.estimate.attitude.roll_rad), DegFromRad(expected.roll_rad), 1e-4) << p.image;
    EXPECT_LT(p.rms_px, 0.5) << p.image;
    ASSERT_TRUE(p.covariance);
    EXPECT_TRUE(p.covariance->sigma_estimated);
  }
}

// The views whose outermost corners defeat an 11x11 cornerSubPix window: with per-corner
// windows every corner fits the refined pose within 1 px (with the fixed 11x11 window the
// worst corners are 2.8 and 4.9 px off).
TEST(ImagePose, EdgeCornersOfLeft02AndLeft13) {
  const Intrinsics camera = SetCamera();
  ImagePoseOptions options;
  options.detect.detector = ChessboardDetector::kClassic;
  for (const char* name : {"/left02.jpg", "/left13.jpg"}) {
    const ImagePose p = EstimateImagePose(kSet + name, camera, Board(), options);
    ASSERT_TRUE(p.ok()) << p.message;
    for (size_t i = 0; i < p.reprojected.size(); ++i) {
      EXPECT_LT((p.reprojected[i] - p.detection.pixels[i]).norm(), 1.0) << name << " corner " << i + 1;
    }
  }
}

TEST(ImagePose, ThreadsKeepOrderAndResults) {
  const Intrinsics camera = SetCamera();
  ImagePoseOptions two;
  two.run.threads = 2;
  const auto a = EstimateImagePoses(SetImages(), camera, Board(), {});
  const auto b = EstimateImagePoses(SetImages(), camera, Board(), two);
  ASSERT_EQ(a.size(), b.size());
  for (size_t i = 0; i < a.size(); ++i) {
    EXPECT_EQ(a[i].image, b[i].image);
    EXPECT_EQ(a[i].estimate.camera_from_target.rotation, b[i].estimate.camera_from_target.rotation);
  }
}

// A detection from which no pose can be estimated is its own status, not a detection status
// (issue 9: kEstimationFailed left DetectionStatus): the detection stays "ok".
TEST(ImagePose, EstimationFailureIsNotADetectionStatus) {
  Detection detection;
  detection.status = DetectionStatus::kOk;
  detection.pixels.assign(Board().size(), Eigen::Vector2d(320, 240));  // every point on one pixel
  const ImagePose pose = PoseFromDetection(SetCamera(), Board(), detection, {}, "one_pixel");
  EXPECT_FALSE(pose.ok());
  EXPECT_EQ(pose.status, PoseStatus::kEstimationFailed);
  EXPECT_EQ(pose.detection.status, DetectionStatus::kOk);
  EXPECT_STREQ(pose.StatusName(), "estimation_failed");
  EXPECT_FALSE(pose.message.empty());
  const std::string csv = ImagePosesCsv({pose});
  EXPECT_NE(csv.find("\none_pixel,estimation_failed,0,"), std::string::npos) << csv;
  // A detection that failed keeps its own status name.
  detection.status = DetectionStatus::kNotFound;
  detection.message = "no board";
  const ImagePose missed = PoseFromDetection(SetCamera(), Board(), detection, {});
  EXPECT_EQ(missed.status, PoseStatus::kDetectionFailed);
  EXPECT_STREQ(missed.StatusName(), "not_found");
  EXPECT_EQ(missed.message, "no board");
}

// Each bad input gets its status and reason; the good image among them is unaffected.
TEST(ImagePose, BadImagesAreReportedAndTheBatchGoesOn) {
  const auto dir = p4pcal::testing::TempDir("bad_images");
  const std::string good = kSet + "/left01.jpg";
  const std::string jpeg = ReadFile(good).value();
  ASSERT_TRUE(WriteFileAtomically((dir / "corrupt.jpg").string(), jpeg.substr(0, jpeg.size() / 3)).ok());
  ASSERT_TRUE(WriteFileAtomically((dir / "empty.png").string(), "").ok());
  ASSERT_TRUE(WriteFileAtomically((dir / "text.png").string(), "this is not a PNG\n").ok());
  cv::imwrite((dir / "blank.png").string(), cv::Mat(480, 640, CV_8U, cv::Scalar(200)));
  cv::imwrite((dir / "small.png").string(), cv::Mat(240, 320, CV_8U, cv::Scalar(200)));
  const std::vector<std::string> images = {
      (dir / "corrupt.jpg").string(), (dir / "empty.png").string(), good, (dir / "text.png").string(),
      (dir / "blank.png").string(), (dir / "small.png").string()};
  const Intrinsics camera = SetCamera();
  const auto poses = EstimateImagePoses(images, camera, Board(), {});
  ASSERT_EQ(poses.size(), images.size());
  const ImagePose alone = EstimateImagePose(good, camera, Board(), {});
  EXPECT_TRUE(poses[2].ok());
  EXPECT_EQ(poses[2].estimate.camera_from_target.rotation, alone.estimate.camera_from_target.rotation);
  EXPECT_EQ(poses[0].detection.status, DetectionStatus::kUnreadable);
  EXPECT_NE(poses[0].message.find("truncated JPEG"), std::string::npos);
  EXPECT_NE(poses[1].message.find("empty file"), std::string::npos);
  EXPECT_EQ(poses[1].detection.status, DetectionStatus::kUnreadable);
  EXPECT_EQ(poses[3].detection.status, DetectionStatus::kUnreadable);
  EXPECT_EQ(poses[4].detection.status, DetectionStatus::kNotFound);
  EXPECT_EQ(poses[5].detection.status, DetectionStatus::kSizeMismatch);
  EXPECT_NE(poses[5].message.find("320x240"), std::string::npos);
  for (const ImagePose& p : poses) EXPECT_FALSE(p.message.empty()) << p.image;
  // The CSV keeps every row, with the documented header.
  const std::string csv = ImagePosesCsv(poses);
  EXPECT_EQ(csv.substr(0, csv.find('\n')), kPoseCsvHeader);
  EXPECT_EQ(std::count(csv.begin(), csv.end(), '\n'), 7);
  EXPECT_NE(ImagePosesYaml(poses).find("covariance:"), std::string::npos);
}

TEST(ImagePose, CovarianceOfTheChosenEstimator) {
  const Intrinsics camera = SetCamera();
  ImagePoseOptions paper;
  paper.estimator = Estimator::kPaper;
  paper.pixel_sigma_px = 0.2;
  ImagePoseOptions refined = paper;
  refined.estimator = Estimator::kRefined;
  const ImagePose a = EstimateImagePose(kSet + "/left03.jpg", camera, Board(), paper);
  const ImagePose b = EstimateImagePose(kSet + "/left03.jpg", camera, Board(), refined);
  ASSERT_TRUE(a.covariance && b.covariance);
  EXPECT_EQ(a.covariance->sigma_px, 0.2);
  EXPECT_FALSE(a.covariance->sigma_estimated);
  // The refined covariance is the Cramer-Rao bound: no unbiased linear estimator does better.
  for (int q = 0; q < 6; ++q) EXPECT_GE(a.covariance->quantities(q, q), b.covariance->quantities(q, q) * (1 - 1e-9));
}

// An ImagePose made by hand (a pose from elsewhere, status ok) has no refinement and no covariance:
// its CSV row and YAML say so (not ambiguous, no sigmas). Before, the writers dereferenced the empty
// refinement: undefined behaviour that read zeros in a release build (so this passed there too) and
// aborts under _GLIBCXX_ASSERTIONS.
TEST(ImagePose, AHandMadePoseWritesWithoutARefinement) {
  ImagePose p;
  p.image = "given";
  p.status = PoseStatus::kOk;
  p.estimate.camera_from_target = Pose::FromAttitude(Attitude::FromDegrees(10, 20, 30), Eigen::Vector3d(1, 2, 300));
  p.estimate.attitude = p.estimate.camera_from_target.attitude();
  p.points_px = {{1, 2}, {3, 4}, {5, 6}, {7, 8}};
  const std::string csv = ImagePosesCsv({p});
  EXPECT_NE(csv.find("given,ok,4,"), std::string::npos) << csv;
  const std::string yaml = ImagePosesYaml({p});
  EXPECT_NE(yaml.find("ambiguous: false"), std::string::npos) << yaml;
  EXPECT_EQ(yaml.find("pixel_sigma_px"), std::string::npos) << yaml;  // no covariance block
}

}  // namespace
}  // namespace p4pcal
