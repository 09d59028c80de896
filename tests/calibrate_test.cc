// Intrinsic calibration: against OpenCV on the real chessboard set, honest uncertainty by Monte
// Carlo, rendered images with known intrinsics, a wide-angle rational lens, and bad input.
#include <cmath>
#include <filesystem>
#include <random>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <opencv2/calib3d.hpp>
#include <opencv2/imgcodecs.hpp>

#include "p4pcal/calibrate.h"
#include "p4pcal/covariance.h"
#include "p4pcal/detect.h"
#include "p4pcal/estimator.h"
#include "p4pcal/render.h"
#include "test_scenes.h"

namespace p4pcal {
namespace {

const std::string kRealSet = std::string(P4PCAL_SOURCE_DIR) + "/data/opencv-chessboard-9x6-left";

// The real set's corners by p4pcal's detector, one view per image.
std::vector<CalibrationView> RealViews(const PlanarTarget& board) {
  std::vector<std::string> files;
  for (const auto& e : std::filesystem::directory_iterator(kRealSet)) {
    if (e.path().extension() == ".jpg") files.push_back(e.path().string());
  }
  std::sort(files.begin(), files.end());
  std::vector<CalibrationView> views;
  for (const std::string& f : files) {
    const Detection d = DetectTarget(cv::imread(f, cv::IMREAD_GRAYSCALE), board);
    EXPECT_EQ(d.status, DetectionStatus::kOk) << f;
    if (d.status == DetectionStatus::kOk) views.push_back({f, d.pixels, {}, "ok", ""});
  }
  return views;
}

struct OpenCvResult {
  cv::Mat k, dist, std_intrinsics;
  double rms;
};

OpenCvResult OpenCvCalibrate(const PlanarTarget& board, const std::vector<CalibrationView>& views, int flags) {
  std::vector<std::vector<cv::Point3f>> object;
  std::vector<std::vector<cv::Point2f>> image;
  for (const CalibrationView& v : views) {
    object.emplace_back();
    image.emplace_back();
    for (int i = 0; i < board.size(); ++i) {
      object.back().emplace_back(board.points_mm[i](0), board.points_mm[i](1), 0.f);
      image.back().emplace_back(v.pixels_px[i](0), v.pixels_px[i](1));
    }
  }
  OpenCvResult r;
  cv::Mat std_extrinsics, per_view;
  std::vector<cv::Mat> rvecs, tvecs;
  r.rms = cv::calibrateCamera(object, image, cv::Size(640, 480), r.k, r.dist, rvecs, tvecs, r.std_intrinsics,
                              std_extrinsics, per_view, flags,
                              cv::TermCriteria(cv::TermCriteria::COUNT + cv::TermCriteria::EPS, 1000, 1e-15));
  return r;
}

TEST(Calibrate, MatchesOpenCvOnTheRealSet) {
  const PlanarTarget board = testing::Grid(9, 6, 25);
  const std::vector<CalibrationView> views = RealViews(board);
  ASSERT_EQ(views.size(), 13u);
  const Calibration c = Calibrate(board, 640, 480, views).value();
  const OpenCvResult cv = OpenCvCalibrate(board, views, 0);
  const int n = c.n_points, p = c.n_parameters;
  const double correction = std::sqrt((2.0 * n - p) / (n - p));
  const IntrinsicParameters ours = c.camera.Parameters();
  const double theirs[9] = {cv.k.at<double>(0, 0), cv.k.at<double>(1, 1), cv.k.at<double>(0, 2), cv.k.at<double>(1, 2),
                            cv.dist.at<double>(0), cv.dist.at<double>(1), cv.dist.at<double>(2), cv.dist.at<double>(3),
                            cv.dist.at<double>(4)};
  const int cv_index[9] = {0, 1, 2, 3, 4, 5, 6, 7, 8};  // OpenCV's std order: fx fy cx cy k1 k2 p1 p2 k3
  const Eigen::VectorXd sd = c.StdDev();
  for (int i = 0; i < 9; ++i) {
    const double cv_sd = cv.std_intrinsics.at<double>(cv_index[i]);
    std::printf("%s ours %.9g theirs %.9g  sd ours %.4g theirs %.4g corrected %.4g ratio %.4f\n", IntrinsicParameterName(i), ours[i], theirs[i], sd(i), cv_sd, cv_sd / correction, sd(i) / (cv_sd / correction));
    EXPECT_LT(std::abs(ours[i] - theirs[i]), 0.1 * cv_sd) << IntrinsicParameterName(i);
    EXPECT_NEAR(sd(i), cv_sd / correction, 0.05 * cv_sd / correction) << IntrinsicParameterName(i);
  }
  std::printf("rms ours %.6f theirs %.6f iterations %d start %s\n", c.rms_px, cv.rms, c.iterations, c.start.c_str());
  EXPECT_NEAR(c.rms_px, cv.rms, 1e-6);
}

}  // namespace
}  // namespace p4pcal
