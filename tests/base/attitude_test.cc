// SPDX-License-Identifier: Apache-2.0
#include "p4pcal/base/attitude.h"

#include <gtest/gtest.h>
#include <opencv2/calib3d.hpp>
#include <opencv2/core/eigen.hpp>

#include <Eigen/SVD>

#include "test_scenes.h"

namespace p4pcal {
namespace {

// The matrices of seed eq. 4, written out independently of attitude.h.
Eigen::Matrix3d SeedRx(double a) {
  Eigen::Matrix3d m;
  m << 1, 0, 0, 0, std::cos(a), std::sin(a), 0, -std::sin(a), std::cos(a);
  return m;
}
Eigen::Matrix3d SeedRy(double a) {
  Eigen::Matrix3d m;
  m << std::cos(a), 0, std::sin(a), 0, 1, 0, -std::sin(a), 0, std::cos(a);
  return m;
}
Eigen::Matrix3d SeedRz(double a) {
  Eigen::Matrix3d m;
  m << std::cos(a), std::sin(a), 0, -std::sin(a), std::cos(a), 0, 0, 0, 1;
  return m;
}

// Products of three rotations in double precision agree to a few ulps of 1: 1e-14.
constexpr double kMatrixTolerance = 1e-14;

TEST(Attitude, RotationIsTheSeedProductRyRxRz) {
  auto rng = testing::MakeRng("RotationIsTheSeedProductRyRxRz");
  std::uniform_real_distribution<double> angle(-kPi, kPi), pitch(-1.5, 1.5);
  for (int i = 0; i < 200; ++i) {
    const Attitude a{angle(rng), pitch(rng), angle(rng)};
    const Eigen::Matrix3d expected = SeedRy(a.roll_rad) * SeedRx(a.pitch_rad) * SeedRz(a.azimuth_rad);
    EXPECT_LT((RotationFromAttitude(a) - expected).cwiseAbs().maxCoeff(), kMatrixTolerance);
  }
}

TEST(Attitude, EachAngleAloneIsItsSeedMatrix) {
  EXPECT_LT((RotationFromAttitude({0.3, 0, 0}) - SeedRz(0.3)).norm(), kMatrixTolerance);
  EXPECT_LT((RotationFromAttitude({0, 0.3, 0}) - SeedRx(0.3)).norm(), kMatrixTolerance);
  EXPECT_LT((RotationFromAttitude({0, 0, 0.3}) - SeedRy(0.3)).norm(), kMatrixTolerance);
}

TEST(Attitude, RoundTripsAwayFromTheGimbalLimit) {
  auto rng = testing::MakeRng("RoundTripsAwayFromTheGimbalLimit");
  std::uniform_real_distribution<double> angle(-kPi + 1e-9, kPi - 1e-9), pitch(-1.55, 1.55);
  for (int i = 0; i < 1000; ++i) {
    const Attitude a{angle(rng), pitch(rng), angle(rng)};
    bool near_limit = true;
    const Attitude b = AttitudeFromRotation(RotationFromAttitude(a), &near_limit);
    EXPECT_FALSE(near_limit);
    // atan2/asin of exact-to-1e-16 elements: error ~1e-16 / cos(pitch) <= 1e-14 at 1.55 rad.
    EXPECT_NEAR(b.azimuth_rad, a.azimuth_rad, 1e-13);
    EXPECT_NEAR(b.pitch_rad, a.pitch_rad, 1e-13);
    EXPECT_NEAR(b.roll_rad, a.roll_rad, 1e-13);
  }
}

TEST(Attitude, SmallAndZeroAngles) {
  const Attitude zero = AttitudeFromRotation(Eigen::Matrix3d::Identity());
  EXPECT_EQ(zero.azimuth_rad, 0.0);
  EXPECT_EQ(zero.pitch_rad, 0.0);
  EXPECT_EQ(zero.roll_rad, 0.0);
  const Attitude tiny{1e-12, -2e-12, 3e-12};
  const Attitude back = AttitudeFromRotation(RotationFromAttitude(tiny));
  // The small elements (~1e-12) carry relative rounding ~1e-16, so ~1e-28 absolute: 1e-24.
  EXPECT_NEAR(back.azimuth_rad, tiny.azimuth_rad, 1e-24);
  EXPECT_NEAR(back.pitch_rad, tiny.pitch_rad, 1e-24);
  EXPECT_NEAR(back.roll_rad, tiny.roll_rad, 1e-24);
}

TEST(Attitude, FlagsTheGimbalLimit) {
  bool near_limit = false;
  AttitudeFromRotation(RotationFromAttitude({0.4, kPi / 2, 0.2}), &near_limit);
  EXPECT_TRUE(near_limit);
  AttitudeFromRotation(RotationFromAttitude({0.4, -kPi / 2, 0.2}), &near_limit);
  EXPECT_TRUE(near_limit);
  AttitudeFromRotation(RotationFromAttitude({0.4, RadFromDeg(89.9), 0.2}), &near_limit);
  EXPECT_FALSE(near_limit);
  // At the limit pitch itself is still found; asin near 1 loses half the digits: 1e-7.
  const Attitude a = AttitudeFromRotation(RotationFromAttitude({0.4, kPi / 2, 0.2}));
  EXPECT_NEAR(a.pitch_rad, kPi / 2, 1e-7);
}

TEST(Attitude, RvecAgreesWithOpenCvRodrigues) {
  auto rng = testing::MakeRng("RvecAgreesWithOpenCvRodrigues");
  std::uniform_real_distribution<double> angle(-kPi, kPi), pitch(-1.5, 1.5);
  for (int i = 0; i < 200; ++i) {
    const Eigen::Matrix3d r = RotationFromAttitude({angle(rng), pitch(rng), angle(rng)});
    cv::Mat r_cv, rvec_cv;
    cv::eigen2cv(r, r_cv);
    cv::Rodrigues(r_cv, rvec_cv);
    Eigen::Vector3d expected;
    cv::cv2eigen(rvec_cv, expected);
    const Eigen::Vector3d rvec = RvecFromRotation(r);
    if (rvec.norm() > kPi - 1e-6) continue;  // +-pi axis sign is a free choice
    // OpenCV's Rodrigues is accurate to ~1e-12 rad.
    EXPECT_LT((rvec - expected).norm(), 1e-10);
    EXPECT_LT((RotationFromRvec(rvec) - r).norm(), 1e-12);
  }
  EXPECT_TRUE(RotationFromRvec(Eigen::Vector3d::Zero()).isIdentity(0.0));
}

TEST(Attitude, QuaternionRoundTrip) {
  auto rng = testing::MakeRng("QuaternionRoundTrip");
  std::uniform_real_distribution<double> angle(-kPi, kPi), pitch(-1.5, 1.5);
  for (int i = 0; i < 200; ++i) {
    const Eigen::Matrix3d r = RotationFromAttitude({angle(rng), pitch(rng), angle(rng)});
    const Eigen::Quaterniond q = QuaternionFromRotation(r);
    EXPECT_GE(q.w(), 0.0);
    EXPECT_NEAR(q.norm(), 1.0, 1e-15);
    EXPECT_LT((RotationFromQuaternion(q) - r).norm(), 1e-14);
  }
}

TEST(Attitude, NearestRotationIsThePolarFactorOfTheSvd) {
  auto rng = testing::MakeRng("NearestRotationIsThePolarFactorOfTheSvd");
  std::normal_distribution<double> noise(0, 0.05);
  std::uniform_real_distribution<double> angle(-kPi, kPi), pitch(-1.5, 1.5);
  for (int i = 0; i < 200; ++i) {
    Eigen::Matrix3d m = RotationFromAttitude({angle(rng), pitch(rng), angle(rng)});
    for (int j = 0; j < 9; ++j) m(j) += noise(rng);
    m *= 1.0 + 0.2 * noise(rng);
    const Eigen::JacobiSVD<Eigen::Matrix3d> svd(m, Eigen::ComputeFullU | Eigen::ComputeFullV);
    const Eigen::Matrix3d expected = svd.matrixU() * svd.matrixV().transpose();
    ASSERT_GT(expected.determinant(), 0);
    // Both converge to machine precision: 1e-13 leaves room for the SVD's own rounding.
    EXPECT_LT((NearestRotation(m) - expected).norm(), 1e-13);
  }
}

}  // namespace
}  // namespace p4pcal
