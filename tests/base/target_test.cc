// SPDX-License-Identifier: Apache-2.0
#include "p4pcal/base/target.h"

#include <gtest/gtest.h>

namespace p4pcal {
namespace {

TEST(Target, SeedSquareIsTable1) {
  const PlanarTarget t = MakeSquareTarget(450).value();
  ASSERT_EQ(t.size(), 4);
  const Eigen::Vector2d expected[4] = {{-225, -225}, {225, -225}, {225, 225}, {-225, 225}};
  for (int i = 0; i < 4; ++i) EXPECT_EQ(t.points_mm[i], expected[i]) << "point " << i + 1;
}

TEST(Target, CheckerboardIsRowMajorAndCentred) {
  const PlanarTarget t = MakeCheckerboardTarget(9, 6, 25).value();
  ASSERT_EQ(t.size(), 54);
  EXPECT_EQ(t.points_mm[0], Eigen::Vector2d(-100, -62.5));
  EXPECT_EQ(t.points_mm[1], Eigen::Vector2d(-75, -62.5));
  EXPECT_EQ(t.points_mm[9], Eigen::Vector2d(-100, -37.5));
  EXPECT_EQ(t.points_mm[53], Eigen::Vector2d(100, 62.5));
  const PlanarTarget raw = MakeCheckerboardTarget(9, 6, 25, false).value();
  EXPECT_EQ(raw.points_mm[0], Eigen::Vector2d(0, 0));
  EXPECT_EQ(raw.points_mm[10], Eigen::Vector2d(25, 25));
}

TEST(Target, AsymmetricCirclesFollowOpenCv) {
  // OpenCV's calibration sample: ((2 j + i % 2) * s, i * s) for row i, column j.
  const PlanarTarget t = MakeAsymmetricCirclesTarget(4, 11, 20, false).value();
  ASSERT_EQ(t.size(), 44);
  for (int i = 0; i < 11; ++i) {
    for (int j = 0; j < 4; ++j) {
      EXPECT_EQ(t.points_mm[i * 4 + j], Eigen::Vector2d((2 * j + i % 2) * 20.0, i * 20.0));
    }
  }
}

TEST(Target, BadArgumentsAreErrors) {
  EXPECT_FALSE(MakeSquareTarget(0).ok());
  EXPECT_FALSE(MakeSquareTarget(std::nan("")).ok());
  EXPECT_FALSE(MakeCheckerboardTarget(1, 6, 25).ok());
  EXPECT_FALSE(MakeCirclesTarget(4, 4, -1).ok());
  EXPECT_FALSE(MakePointsTarget({{0, 0}, {1, 0}, {0, 1}}).ok());
  const StatusOr<PlanarTarget> nan_point =
      MakePointsTarget({{0, 0}, {1, 0}, {0, 1}, {std::nan(""), 1}});
  ASSERT_FALSE(nan_point.ok());
  EXPECT_NE(nan_point.status().message().find("point 4"), std::string::npos);
}

}  // namespace
}  // namespace p4pcal
