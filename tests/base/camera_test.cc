// SPDX-License-Identifier: Apache-2.0
#include "p4pcal/base/camera.h"

#include <gtest/gtest.h>
#include <opencv2/calib3d.hpp>

#include "test_scenes.h"

namespace p4pcal {
namespace {

using testing::DistortedCamera;

TEST(Camera, FromFocalLengthAndPixelSize) {
  const Intrinsics c = Intrinsics::FromFocalLength(35, 5.5, 5.5, 1024.5, 1024.5, 4096, 4096);
  EXPECT_DOUBLE_EQ(c.fx_px, 35.0 / 0.0055);
  EXPECT_DOUBLE_EQ(c.fy_px, 35.0 / 0.0055);
  EXPECT_TRUE(c.Validate().ok());
}

TEST(Camera, ProjectionMatchesOpenCv) {
  const Intrinsics camera = DistortedCamera();
  auto rng = testing::MakeRng("ProjectionMatchesOpenCv");
  std::uniform_real_distribution<double> u(-0.6, 0.6);
  std::vector<cv::Point3d> points;
  std::vector<Eigen::Vector2d> normalized;
  for (int i = 0; i < 500; ++i) {
    normalized.emplace_back(u(rng), u(rng));
    points.emplace_back(normalized.back()(0), normalized.back()(1), 1.0);
  }
  const cv::Matx33d k(camera.fx_px, 0, camera.cx_px, 0, camera.fy_px, camera.cy_px, 0, 0, 1);
  const std::vector<double> dist = {camera.distortion.k1, camera.distortion.k2,
                                    camera.distortion.p1, camera.distortion.p2,
                                    camera.distortion.k3};
  std::vector<cv::Point2d> expected;
  cv::projectPoints(points, cv::Vec3d(0, 0, 0), cv::Vec3d(0, 0, 0), k, dist, expected);
  for (size_t i = 0; i < points.size(); ++i) {
    const Eigen::Vector2d pixel = PixelFromNormalized(camera, normalized[i]);
    // Same polynomial, different evaluation order: agreement to ~1e-12 of 2000 px.
    EXPECT_NEAR(pixel(0), expected[i].x, 1e-9);
    EXPECT_NEAR(pixel(1), expected[i].y, 1e-9);
  }
}

TEST(Camera, UndistortionInvertsProjection) {
  const Intrinsics camera = DistortedCamera();
  auto rng = testing::MakeRng("UndistortionInvertsProjection");
  std::uniform_real_distribution<double> u(-0.6, 0.6);
  for (int i = 0; i < 500; ++i) {
    const Eigen::Vector2d k(u(rng), u(rng));
    const StatusOr<Eigen::Vector2d> back = NormalizedFromPixel(camera, PixelFromNormalized(camera, k));
    ASSERT_TRUE(back.ok()) << back.status().message();
    // Newton stops at 1e-14 relative residual; the Jacobian is O(1): ~1e-14 in k.
    EXPECT_LT((*back - k).norm(), 1e-12);
  }
}

TEST(Camera, JacobianMatchesCentralDifferences) {
  const Intrinsics camera = DistortedCamera();
  auto rng = testing::MakeRng("JacobianMatchesCentralDifferences");
  std::uniform_real_distribution<double> u(-0.5, 0.5);
  const double h = 1e-6;
  for (int i = 0; i < 100; ++i) {
    const Eigen::Vector2d k(u(rng), u(rng));
    const Eigen::Matrix2d jacobian = PixelFromNormalizedJacobian(camera, k);
    for (int axis = 0; axis < 2; ++axis) {
      Eigen::Vector2d step = Eigen::Vector2d::Zero();
      step(axis) = h;
      const Eigen::Vector2d numeric =
          (PixelFromNormalized(camera, k + step) - PixelFromNormalized(camera, k - step)) / (2 * h);
      // Central differences: truncation h^2/6 |f'''| ~ 1e-12 * fx * O(10) and rounding
      // eps * |pixel| / h ~ 5e-7 px/unit; relative to |J| ~ fx = 2300, 1e-8 covers both.
      EXPECT_LT((jacobian.col(axis) - numeric).norm(), 1e-8 * jacobian.norm());
    }
  }
}

TEST(Camera, ValidationNamesTheProblem) {
  Intrinsics c = Intrinsics::FromFocalLength(35, 5.5, 5.5, 1024.5, 1024.5, 4096, 4096);
  c.fx_px = -1;
  EXPECT_NE(c.Validate().message().find("fx"), std::string::npos);
  c = Intrinsics::FromFocalLength(35, 5.5, 5.5, 1024.5, 1024.5, 0, 4096);
  EXPECT_NE(c.Validate().message().find("size"), std::string::npos);
  c = Intrinsics::FromFocalLength(35, 5.5, 5.5, 1024.5, 1024.5, 4096, 4096);
  c.distortion.k2 = std::nan("");
  EXPECT_NE(c.Validate().message().find("distortion"), std::string::npos);
}

TEST(Camera, UndistortionFailsCleanlyOutsideTheModel) {
  Intrinsics camera = DistortedCamera();
  camera.distortion = {-0.9, 0.0, 0.0, 0.0, 0.0};  // folds back beyond r ~ 0.6
  const StatusOr<Eigen::Vector2d> k = NormalizedFromPixel(camera, {1e5, 1e5});
  EXPECT_FALSE(k.ok());
  EXPECT_NE(k.status().message().find("undistort"), std::string::npos);
  EXPECT_FALSE(NormalizedFromPixel(camera, {std::nan(""), 0}).ok());
}

}  // namespace
}  // namespace p4pcal
