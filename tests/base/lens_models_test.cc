// SPDX-License-Identifier: Apache-2.0
// The fisheye lens models of lens_models.h (issue 20): kb4 against OpenCV's cv::fisheye, both
// models past 90 deg off the axis, their valid regions, special cases with closed forms, and the
// derivatives Ceres takes through them against finite differences.
#include "p4pcal/base/lens_models.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <vector>

#include <ceres/jet.h>
#include <opencv2/calib3d.hpp>

#include "p4pcal/base/attitude.h"
#include "test_scenes.h"

namespace p4pcal {
namespace {

// The real fisheye set's cv::fisheye::calibrate result (data/fisheye-chessboard-9x6-left/README.md).
const double kKb4[kKb4Parameters] = {227.438, 226.608, 471.412, 305.757, 0.02538, -0.02553, 0.02230, -0.00797};
// A wider kb4 lens whose theta_d grows up to pi (the real lens's fit turns near 90 deg: past its
// board's reach the polynomial is an extrapolation).
const double kWide[kKb4Parameters] = {300, 300, 480, 300, 0.01, -0.002, 0.0003, 0};
// A double-sphere lens of about 195 deg (the paper's Table 2 magnitudes).
const double kDs[kDsParameters] = {313.2, 313.0, 480.1, 301.7, -0.18, 0.59};

// A unit direction `theta` off the axis, at azimuth `phi`.
Eigen::Vector3d Direction(double theta, double phi) {
  return Eigen::Vector3d(std::sin(theta) * std::cos(phi), std::sin(theta) * std::sin(phi), std::cos(theta));
}

// Where OpenCV's model is defined (Z > 0, theta < 90 deg): the same pixels and the same bearings.
// Both evaluate the same polynomial in a different order: 1e-9 px is 10^4 times their rounding.
TEST(LensModels, Kb4IsOpenCvsFisheyeInFrontOfTheCamera) {
  auto rng = testing::MakeRng("Kb4IsOpenCvsFisheye");
  std::uniform_real_distribution<double> theta(0, 89 * kPi / 180), phi(-kPi, kPi), depth(0.2, 5);
  std::vector<cv::Point3d> points;
  for (int i = 0; i < 500; ++i) {
    const Eigen::Vector3d x = depth(rng) * Direction(theta(rng), phi(rng));
    points.emplace_back(x(0), x(1), x(2));
  }
  const cv::Matx33d k(kKb4[0], 0, kKb4[2], 0, kKb4[1], kKb4[3], 0, 0, 1);
  const cv::Vec4d d(kKb4[4], kKb4[5], kKb4[6], kKb4[7]);
  std::vector<cv::Point2d> opencv;
  cv::fisheye::projectPoints(points, opencv, cv::Vec3d::all(0), cv::Vec3d::all(0), k, d);
  std::vector<cv::Point2d> undistorted;
  cv::fisheye::undistortPoints(opencv, undistorted, k, d);
  for (size_t i = 0; i < points.size(); ++i) {
    const Eigen::Vector3d x(points[i].x, points[i].y, points[i].z);
    Eigen::Vector2d pixel;
    ASSERT_TRUE(ProjectKb4(kKb4, x, Kb4MaxTheta(kKb4), &pixel)) << i;
    EXPECT_NEAR(pixel(0), opencv[i].x, 1e-9) << i;
    EXPECT_NEAR(pixel(1), opencv[i].y, 1e-9) << i;
    Eigen::Vector3d bearing;
    ASSERT_TRUE(UnprojectKb4(kKb4, pixel, Kb4MaxTheta(kKb4), &bearing)) << i;
    // OpenCV returns (X / Z, Y / Z) after its 10 Newton steps; 1e-7 covers its convergence there.
    const Eigen::Vector3d theirs = Eigen::Vector3d(undistorted[i].x, undistorted[i].y, 1).normalized();
    EXPECT_LT((bearing - theirs).norm(), 1e-7) << i;
    EXPECT_LT((bearing - x.normalized()).norm(), 1e-12) << i;
  }
}

// Past 90 deg: the round trip holds, the image radius keeps growing with the angle, and the field
// ends where theta_d turns (a lens with k1 < 0 turns before pi; so does the real lens's fit).
TEST(LensModels, Kb4PastNinetyDegreesAndItsValidField) {
  double last_radius = 0;
  for (double deg = 1; deg <= 179; deg += 1) {
    const Eigen::Vector3d x = 2.0 * Direction(deg * kPi / 180, 0.7);
    Eigen::Vector2d pixel;
    ASSERT_TRUE(ProjectKb4(kWide, x, Kb4MaxTheta(kWide), &pixel)) << deg;
    const double radius = std::hypot((pixel(0) - kWide[2]) / kWide[0], (pixel(1) - kWide[3]) / kWide[1]);
    EXPECT_GT(radius, last_radius) << deg;
    last_radius = radius;
    Eigen::Vector3d bearing;
    ASSERT_TRUE(UnprojectKb4(kWide, pixel, Kb4MaxTheta(kWide), &bearing)) << deg;
    EXPECT_LT((bearing - x.normalized()).norm(), 1e-11) << deg;
  }
  EXPECT_EQ(Kb4MaxTheta(kWide), kPi);
  // The real lens's fit: its field ends where d theta_d / d theta = 0 (between 80 and 100 deg).
  const double real_max = Kb4MaxTheta(kKb4);
  double slope = 0;
  internal::Kb4Radius(kKb4, real_max, &slope);
  EXPECT_NEAR(slope, 0.0, 1e-9);
  EXPECT_GT(real_max, 80 * kPi / 180);
  EXPECT_LT(real_max, 100 * kPi / 180);
  double turning[kKb4Parameters] = {300, 300, 500, 400, -0.3, 0.0, 0.0, 0.0};
  // theta (1 - 0.3 theta^2) turns at theta = 1 / sqrt(0.9).
  const double max_theta = Kb4MaxTheta(turning);
  EXPECT_NEAR(max_theta, 1 / std::sqrt(0.9), 1e-9);
  Eigen::Vector2d pixel;
  EXPECT_TRUE(ProjectKb4(turning, Direction(max_theta - 1e-6, 0.3), max_theta, &pixel));
  EXPECT_FALSE(ProjectKb4(turning, Direction(max_theta + 1e-3, 0.3), max_theta, &pixel));
  const double rim = internal::Kb4Radius(turning, max_theta);
  Eigen::Vector3d bearing;
  EXPECT_TRUE(UnprojectKb4(turning, Eigen::Vector2d(500 + 300 * (rim - 1e-6), 400), max_theta, &bearing));
  EXPECT_FALSE(UnprojectKb4(turning, Eigen::Vector2d(500 + 300 * (rim + 1e-3), 400), max_theta, &bearing));
  EXPECT_FALSE(ProjectKb4(kKb4, Eigen::Vector3d(0, 0, -1), Kb4MaxTheta(kKb4), &pixel));  // straight behind
}

// Double sphere: xi = 0, alpha = 0 is the pinhole; xi = 0, alpha = 0.5 is the stereographic
// projection, r = 2 f tan(theta / 2) (the unified model with its xi = alpha / (1 - alpha) = 1).
TEST(LensModels, DoubleSphereSpecialCasesAreTheirClosedForms) {
  const double pinhole[kDsParameters] = {400, 410, 320, 240, 0, 0};
  const double stereographic[kDsParameters] = {400, 400, 320, 240, 0, 0.5};
  for (double deg = 1; deg < 89; deg += 4) {
    const Eigen::Vector3d x = 3.0 * Direction(deg * kPi / 180, 1.1);
    Eigen::Vector2d pixel;
    ASSERT_TRUE(ProjectDs(pinhole, x, &pixel));
    EXPECT_NEAR(pixel(0), 400 * x(0) / x(2) + 320, 1e-9);
    EXPECT_NEAR(pixel(1), 410 * x(1) / x(2) + 240, 1e-9);
  }
  for (double deg = 1; deg < 179; deg += 4) {
    const double theta = deg * kPi / 180;
    Eigen::Vector2d pixel;
    ASSERT_TRUE(ProjectDs(stereographic, Direction(theta, -0.4), &pixel)) << deg;
    EXPECT_NEAR(std::hypot(pixel(0) - 320, pixel(1) - 240), 2 * 400 * std::tan(theta / 2), 1e-9 * (1 + std::tan(theta / 2))) << deg;
  }
}

// The closed-form unprojection is the projection's inverse over the valid region, both ways, and
// the region's two bounds (eq. 43 and 46) refuse what lies beyond them.
TEST(LensModels, DoubleSphereUnprojectionInvertsTheProjection) {
  auto rng = testing::MakeRng("DoubleSphereUnprojection");
  std::uniform_real_distribution<double> theta(0, 97 * kPi / 180), phi(-kPi, kPi), depth(0.3, 4), u(-1, 1);
  for (int i = 0; i < 500; ++i) {
    const Eigen::Vector3d x = depth(rng) * Direction(theta(rng), phi(rng));
    Eigen::Vector2d pixel;
    ASSERT_TRUE(ProjectDs(kDs, x, &pixel)) << i;
    Eigen::Vector3d bearing;
    ASSERT_TRUE(UnprojectDs(kDs, pixel, &bearing)) << i;
    EXPECT_LT((bearing - x.normalized()).norm(), 1e-12) << i;
    // A pixel within the valid image region goes there and back (1e-9 px: 10^4 times rounding).
    const Eigen::Vector2d q(kDs[2] + 300 * u(rng), kDs[3] + 300 * u(rng));
    if (!UnprojectDs(kDs, q, &bearing)) continue;
    Eigen::Vector2d back;
    ASSERT_TRUE(ProjectDs(kDs, bearing, &back)) << i;
    EXPECT_LT((back - q).norm(), 1e-9) << i;
  }
  // alpha = 0.59: r^2 <= 1 / 0.18 in normalised units (eq. 46).
  const double r_max = 1 / std::sqrt(2 * kDs[5] - 1);
  Eigen::Vector3d bearing;
  EXPECT_TRUE(UnprojectDs(kDs, Eigen::Vector2d(kDs[2] + kDs[0] * r_max * 0.999, kDs[3]), &bearing));
  EXPECT_FALSE(UnprojectDs(kDs, Eigen::Vector2d(kDs[2] + kDs[0] * r_max * 1.001, kDs[3]), &bearing));
  // eq. 43: w1 = (1 - alpha) / alpha, w2 = (w1 + xi) / sqrt(2 w1 xi + xi^2 + 1); Z > -w2 d1.
  const double w1 = (1 - kDs[5]) / kDs[5], w2 = (w1 + kDs[4]) / std::sqrt(2 * w1 * kDs[4] + kDs[4] * kDs[4] + 1);
  const double limit = std::acos(-w2);  // the field's half-angle
  Eigen::Vector2d pixel;
  EXPECT_TRUE(ProjectDs(kDs, Direction(limit - 1e-6, 0.2), &pixel));
  EXPECT_FALSE(ProjectDs(kDs, Direction(limit + 1e-6, 0.2), &pixel));
}

// Ceres' Jets through both projections (point and parameters) against central differences; the
// step 1e-6 leaves a truncation of ~1e-12 relative and a rounding of ~1e-10: 1e-6 relative holds.
template <int N, typename Project>
void ExpectJetsMatchDifferences(const double* params, const Eigen::Vector3d& x, Project project) {
  using Jet = ceres::Jet<double, 3 + N>;
  Jet p[N];
  for (int k = 0; k < N; ++k) p[k] = Jet(params[k], 3 + k);
  const Eigen::Matrix<Jet, 3, 1> xj(Jet(x(0), 0), Jet(x(1), 1), Jet(x(2), 2));
  Eigen::Matrix<Jet, 2, 1> pj;
  ASSERT_TRUE((project(p, xj, &pj)));
  for (int k = 0; k < 3 + N; ++k) {
    double plus[N], minus[N];
    std::copy(params, params + N, plus);
    std::copy(params, params + N, minus);
    Eigen::Vector3d xp = x, xm = x;
    const double h = 1e-6 * (k < 3 ? 1.0 : std::max(1.0, std::abs(params[k - 3])));
    if (k < 3) {
      xp(k) += h;
      xm(k) -= h;
    } else {
      plus[k - 3] += h;
      minus[k - 3] -= h;
    }
    Eigen::Vector2d a, b;
    ASSERT_TRUE((project(plus, xp, &a)) && (project(minus, xm, &b)));
    const Eigen::Vector2d numeric = (a - b) / (2 * h);
    for (int c = 0; c < 2; ++c) {
      EXPECT_NEAR(pj(c).v(k), numeric(c), 1e-6 * (1 + std::abs(numeric(c)))) << "column " << k << " row " << c;
    }
  }
}

TEST(LensModels, JetDerivativesMatchFiniteDifferences) {
  for (double deg : {0.0, 20.0, 85.0, 100.0, 160.0}) {
    const Eigen::Vector3d x = 1.7 * Direction(deg * kPi / 180, 0.9);
    ExpectJetsMatchDifferences<kKb4Parameters>(kWide, x, [](const auto* p, const auto& point, auto* pixel) {
      return ProjectKb4(p, point, kPi, pixel);  // kWide's field is the whole sphere
    });
    if (deg <= 100) {
      ExpectJetsMatchDifferences<kDsParameters>(kDs, x, [](const auto* p, const auto& point, auto* pixel) {
        return ProjectDs(p, point, pixel);
      });
    }
  }
}

}  // namespace
}  // namespace p4pcal
