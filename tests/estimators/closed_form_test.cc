// SPDX-License-Identifier: Apache-2.0
#include "p4pcal/estimators/closed_form.h"

#include <gtest/gtest.h>

#include <Eigen/Dense>

#include "p4pcal/analysis/design.h"
#include "p4pcal/base/pose.h"
#include "p4pcal/base/target.h"
#include "p4pcal/estimators/estimator.h"
#include "p4pcal/estimators/sensitivity.h"
#include "test_scenes.h"

namespace p4pcal {
namespace {

using testing::MakeRng;

std::vector<Eigen::Vector2d> Normalized(const Pose& pose, const PlanarTarget& target) {
  return NormalizedTargetImage(pose, target).value();
}

// Noise-free data: the solution is exact up to rounding amplified by the system's condition
// (<1e3 here), i.e. ~1e-13 rad; 1e-9 rad and 1e-6 mm at 3 m leave a wide margin.
TEST(ClosedForm, ExactOnNoiseFreeData) {
  auto rng = MakeRng("ExactOnNoiseFreeData");
  const PlanarTarget targets[] = {MakeSquareTarget(450).value(), testing::Grid(9, 6, 50),
                                  MakeAsymmetricCirclesTarget(4, 11, 40, false).value()};
  for (const PlanarTarget& target : targets) {
    for (int i = 0; i < 100; ++i) {
      const Pose truth = testing::RandomPose(rng);
      for (auto variant : {ClosedFormVariant::kPaper, ClosedFormVariant::kNearestRotation}) {
        const StatusOr<ClosedFormSolution> s = SolveClosedForm(variant, target, Normalized(truth, target));
        ASSERT_TRUE(s.ok()) << s.status().message();
        EXPECT_LT((s->camera_from_target.rotation - truth.rotation).norm(), 1e-9);
        EXPECT_LT((s->camera_from_target.translation_mm - truth.translation_mm).norm(), 1e-6);
      }
    }
  }
}

// Seed eq. 8 written out literally for the 4-point square (unknowns K r0, K r1, K r3, K r4,
// K r6, K r7, Tx/Tz, Ty/Tz with K = a / Tz), solved without normalisation: an independent
// oracle for the `paper` azimuth of eq. 11.
TEST(ClosedForm, PaperIsSeedEquation8ForTheSquare) {
  auto rng = MakeRng("PaperIsSeedEquation8ForTheSquare");
  const PlanarTarget square = MakeSquareTarget(450).value();
  std::normal_distribution<double> noise(0, 0.3 / 6363.6);
  const double sx[4] = {-1, 1, 1, -1}, sy[4] = {-1, -1, 1, 1};
  for (int trial = 0; trial < 200; ++trial) {
    std::vector<Eigen::Vector2d> k = Normalized(testing::RandomPose(rng), square);
    for (auto& p : k) p += Eigen::Vector2d(noise(rng), noise(rng));
    Eigen::Matrix<double, 8, 8> a = Eigen::Matrix<double, 8, 8>::Zero();
    Eigen::Matrix<double, 8, 1> b;
    for (int i = 0; i < 4; ++i) {
      a.row(2 * i) << sx[i], sy[i], 0, 0, -k[i](0) * sx[i], -k[i](0) * sy[i], 1, 0;
      a.row(2 * i + 1) << 0, 0, sx[i], sy[i], -k[i](1) * sx[i], -k[i](1) * sy[i], 0, 1;
      b(2 * i) = k[i](0);
      b(2 * i + 1) = k[i](1);
    }
    const Eigen::Matrix<double, 8, 1> u = a.fullPivLu().solve(b);
    const double azimuth_eq11 = std::atan2(-u(2), u(3));  // -arctan(r3 / r4), K cancels
    const StatusOr<ClosedFormSolution> s = SolveClosedForm(ClosedFormVariant::kPaper, square, k);
    ASSERT_TRUE(s.ok());
    EXPECT_NEAR(AttitudeFromRotation(s->camera_from_target.rotation).azimuth_rad, azimuth_eq11, 1e-12);
    // Pitch and roll depend on K: with closed_form.h's choice, K = sqrt(|c0| |c1|) of the
    // columns (K r0, K r3, K r6) and (K r1, K r4, K r7) of eq. 9's solution (r6, r7 come scaled
    // by K^2 / K = K as well: the unknowns are K r_j except Tx/Tz, Ty/Tz), then eq. 10's cross
    // product and attitude.h's element formulas: pitch = asin(r5), roll = atan2(r2, r8).
    const Eigen::Vector3d c0(u(0), u(2), u(4)), c1(u(1), u(3), u(5));
    const double scale = std::sqrt(c0.norm() * c1.norm());
    const Eigen::Vector3d r_col2 = (c0 / scale).cross(c1 / scale);  // (r2, r5, r8)
    EXPECT_NEAR(AttitudeFromRotation(s->camera_from_target.rotation).pitch_rad, std::asin(r_col2(1)), 1e-12);
    EXPECT_NEAR(AttitudeFromRotation(s->camera_from_target.rotation).roll_rad, std::atan2(r_col2(0), r_col2(2)), 1e-12);
    // Tx/Tz and Ty/Tz are scale-free as well.
    EXPECT_NEAR(s->camera_from_target.translation_mm(0) / s->camera_from_target.translation_mm(2), u(6), 1e-12);
    EXPECT_NEAR(s->camera_from_target.translation_mm(1) / s->camera_from_target.translation_mm(2), u(7), 1e-12);
  }
}

// Eq. 8 over n points as the least-squares problem it is, in target millimetres about the
// target's centroid (over its extent) and raw normalised image coordinates, solved by Eigen's
// column-pivoted QR: an oracle independent of the normalisation, the normal equations and their
// block elimination. Eq. 8 fixes the homography's element at the target origin to 1: with the
// origin at the centroid, as the closed form's normalisation puts it, a uniform scale of either
// point set scales every residual by one constant, so both solve the same problem (a shifted
// origin would weight the residuals differently). Tolerance: the normal equations lose
// cond(A)^2 eps ~ 1e-10 relative at the condition numbers asserted (< 1e3; QR takes over from
// 1e4), applied to rotation elements and Tx/Tz ~ 1; 1e-8 leaves margin. Views from frontal to 85
// degrees of tilt, 0.3 px of noise at f = 6364 px.
TEST(ClosedForm, LeastSquaresOfEquation8OnNoisyTargets) {
  auto rng = MakeRng("LeastSquaresOfEquation8OnNoisyTargets");
  std::normal_distribution<double> noise(0, 0.3 / 6363.6);
  std::uniform_real_distribution<double> angle(-1, 1);
  const PlanarTarget targets[] = {MakeSquareTarget(450).value(), testing::Grid(9, 6, 50),
                                  MakeAsymmetricCirclesTarget(4, 11, 40, false).value(),
                                  MakeCheckerboardTarget(30, 20, 10, false).value()};
  for (const PlanarTarget& target : targets) {
    const int n = target.size();
    Eigen::Vector2d centroid = Eigen::Vector2d::Zero();
    for (const auto& p : target.points_mm) centroid += p / n;
    double extent = 0;
    for (const auto& p : target.points_mm) extent = std::max(extent, (p - centroid).cwiseAbs().maxCoeff());
    for (int trial = 0; trial < 50; ++trial) {
      const double tilt_deg = 85.0 * trial / 49;
      const Pose pose = Pose::FromAttitude(Attitude::FromDegrees(30 * angle(rng), tilt_deg, 20 * angle(rng)),
                                           {100 * angle(rng), 100 * angle(rng), 2000});
      std::vector<Eigen::Vector2d> k = Normalized(pose, target);
      for (auto& p : k) p += Eigen::Vector2d(noise(rng), noise(rng));
      Eigen::MatrixXd a(2 * n, 8);
      Eigen::VectorXd b(2 * n);
      for (int i = 0; i < n; ++i) {
        const double x = (target.points_mm[i](0) - centroid(0)) / extent;
        const double y = (target.points_mm[i](1) - centroid(1)) / extent;
        a.row(2 * i) << x, y, 0, 0, -k[i](0) * x, -k[i](0) * y, 1, 0;
        a.row(2 * i + 1) << 0, 0, x, y, -k[i](1) * x, -k[i](1) * y, 0, 1;
        b.segment<2>(2 * i) = k[i];
      }
      const Eigen::VectorXd u = a.colPivHouseholderQr().solve(b);
      const StatusOr<ClosedFormSolution> s = SolveClosedForm(ClosedFormVariant::kPaper, target, k);
      ASSERT_TRUE(s.ok()) << s.status().message();
      ASSERT_LT(s->condition_number, 1e3) << "tilt " << tilt_deg;
      // The homography's columns up to their common scale, compared as the pose they give.
      const Eigen::Vector3d c0(u(0), u(2), u(4)), c1(u(1), u(3), u(5));
      const double scale = std::sqrt(c0.norm() * c1.norm());
      const Eigen::Vector3d r0 = c0 / scale, r1 = c1 / scale;
      const Eigen::Matrix3d& r = s->camera_from_target.rotation;
      // The translation to the centroid, whose Tx/Tz and Ty/Tz eq. 8 solves for.
      const Eigen::Vector3d t = r.leftCols<2>() * centroid + s->camera_from_target.translation_mm;
      EXPECT_LT((r.col(0) - r0).norm(), 1e-8) << "tilt " << tilt_deg << ", " << n << " points";
      EXPECT_LT((r.col(1) - r1).norm(), 1e-8) << "tilt " << tilt_deg << ", " << n << " points";
      EXPECT_NEAR(t(0) / t(2), u(6), 1e-8);
      EXPECT_NEAR(t(1) / t(2), u(7), 1e-8);
    }
  }
}

// The condition estimate against the SVD of the normalised design matrix A (Hartley
// normalisation of both point sets, as the closed form normalises them): the pivots of any
// LDL^T of the positive definite N = A^T A lie within [lambda_min(N), lambda_max(N)], so the
// estimate sqrt(max / min pivot) never exceeds cond(A) (1e-9 relative for rounding). It must also
// grow with cond(A), or it could not refuse a degenerate view: the square seen from frontal to
// 89.99 deg takes cond(A) from 2.6 to 1.2e4 (a 54-point grid stays near 4.5 there: its many
// points keep the normalised system well posed), and the estimate must rise at each step and
// pass 1e3, a twelfth of cond(A), at the end.
TEST(ClosedForm, ConditionEstimateIsALowerBoundThatFollowsDegeneracy) {
  const PlanarTarget targets[] = {MakeSquareTarget(450).value(), testing::Grid(9, 6, 50)};
  auto normalization = [](const std::vector<Eigen::Vector2d>& points) {
    Eigen::Vector2d mean = Eigen::Vector2d::Zero();
    for (const auto& p : points) mean += p / static_cast<double>(points.size());
    double distance = 0;
    for (const auto& p : points) distance += (p - mean).norm() / static_cast<double>(points.size());
    return std::make_pair(mean, std::sqrt(2.0) / distance);
  };
  for (const PlanarTarget& target : targets) {
    double previous = 0;
    for (double tilt_deg : {0.0, 60.0, 85.0, 89.0, 89.9, 89.99}) {
      const Pose pose = Pose::FromAttitude(Attitude::FromDegrees(10, tilt_deg, 5), {0, 0, 1500});
      const std::vector<Eigen::Vector2d> k = Normalized(pose, target);
      const auto [target_mean, target_scale] = normalization(target.points_mm);
      const auto [image_mean, image_scale] = normalization(k);
      const int n = target.size();
      Eigen::MatrixXd a(2 * n, 8);
      for (int i = 0; i < n; ++i) {
        const Eigen::Vector2d u = target_scale * (target.points_mm[i] - target_mean);
        const Eigen::Vector2d kk = image_scale * (k[i] - image_mean);
        a.row(2 * i) << u(0), u(1), 0, 0, -kk(0) * u(0), -kk(0) * u(1), 1, 0;
        a.row(2 * i + 1) << 0, 0, u(0), u(1), -kk(1) * u(0), -kk(1) * u(1), 0, 1;
      }
      const Eigen::VectorXd singular = Eigen::JacobiSVD<Eigen::MatrixXd>(a).singularValues();
      const double condition = singular(0) / singular(7);
      const StatusOr<ClosedFormSolution> s = SolveClosedForm(ClosedFormVariant::kPaper, target, k);
      ASSERT_TRUE(s.ok()) << s.status().message();
      EXPECT_LE(s->condition_number, condition * (1 + 1e-9)) << "tilt " << tilt_deg << ", " << n << " points";
      if (n == 4) {
        EXPECT_GT(s->condition_number, previous) << "tilt " << tilt_deg;
      }
      previous = s->condition_number;
    }
    if (target.size() == 4) {
      EXPECT_GT(previous, 1e3);
    }
  }
}

// Hartley normalisation: 600 points far from the target origin (a 30x20 grid whose corner is
// the origin, seen 20 m away) stay well conditioned and exact.
TEST(ClosedForm, NormalisationKeepsLargeTargetsWellConditioned) {
  const PlanarTarget target = MakeCheckerboardTarget(30, 20, 100, false).value();
  const Pose truth = Pose::FromAttitude(Attitude::FromDegrees(12, -8, 5), {-1500, -1000, 20000});
  for (auto variant : {ClosedFormVariant::kPaper, ClosedFormVariant::kNearestRotation}) {
    const StatusOr<ClosedFormSolution> s = SolveClosedForm(variant, target, Normalized(truth, target));
    ASSERT_TRUE(s.ok()) << s.status().message();
    EXPECT_LT(s->condition_number, 1e3);
    EXPECT_LT((s->camera_from_target.rotation - truth.rotation).norm(), 1e-9);
    EXPECT_LT((s->camera_from_target.translation_mm - truth.translation_mm).norm(), 1e-5);
  }
}

TEST(ClosedForm, BadInputIsAnErrorNamingTheProblem) {
  const PlanarTarget square = MakeSquareTarget(450).value();
  const Pose pose = testing::SeedPose(5, 3, 3);
  const std::vector<Eigen::Vector2d> k = Normalized(pose, square);
  auto message = [](const StatusOr<ClosedFormSolution>& s) {
    EXPECT_FALSE(s.ok());
    return s.ok() ? std::string() : s.status().message();
  };
  const auto variant = ClosedFormVariant::kPaper;

  PlanarTarget three = square;
  three.points_mm.pop_back();
  EXPECT_NE(message(SolveClosedForm(variant, three, {k[0], k[1], k[2]})).find("at least 4"),
            std::string::npos);
  EXPECT_NE(message(SolveClosedForm(variant, square, {k[0], k[1], k[2]})).find("3 image points"),
            std::string::npos);

  std::vector<Eigen::Vector2d> nan_k = k;
  nan_k[2](1) = std::nan("");
  EXPECT_NE(message(SolveClosedForm(variant, square, nan_k)).find("image point 3"), std::string::npos);

  PlanarTarget duplicate = square;
  duplicate.points_mm[3] = duplicate.points_mm[1];
  EXPECT_NE(message(SolveClosedForm(variant, duplicate, k)).find("points 2 and 4 coincide"),
            std::string::npos);

  const PlanarTarget collinear =
      MakePointsTarget({{0, 0}, {100, 0}, {200, 0}, {300, 1e-7}}).value();
  EXPECT_NE(message(SolveClosedForm(variant, collinear, k)).find("collinear"), std::string::npos);

  const std::vector<Eigen::Vector2d> same(4, k[0]);
  EXPECT_NE(message(SolveClosedForm(variant, square, same)).find("condition number"),
            std::string::npos);

  // A large target tilted 80 deg whose far half lies behind the camera: the k of those points
  // (X_c / Z_c with Z_c < 0) fit a homography whose solution puts them behind the camera.
  const PlanarTarget big = MakeSquareTarget(4000).value();
  const Pose tilted = Pose::FromAttitude(Attitude::FromDegrees(10, 80, 0), {0, 0, 1000});
  std::vector<Eigen::Vector2d> mixed;
  for (const Eigen::Vector2d& p : big.points_mm) {
    const Eigen::Vector3d x = tilted.Apply({p(0), p(1), 0});
    mixed.push_back(x.head<2>() / x(2));
  }
  EXPECT_NE(message(SolveClosedForm(variant, big, mixed)).find("behind the camera"),
            std::string::npos);
}

// Implicit-function derivatives against central differences. The solver is smooth; with k ~ 0.1 and
// h = 1e-7 the truncation error h^2/6 |q'''| is ~1e-14 |S| and rounding ~eps |q| / h ~ 1e-9
// |q| (q up to 3000 mm for tz): 1e-6 of the largest entry of each row covers both.
TEST(ClosedForm, SensitivityMatchesCentralDifferences) {
  auto rng = MakeRng("SensitivityMatchesCentralDifferences");
  // The 100 x 100 grid (the largest supported target) checks every 997th input only.
  const PlanarTarget targets[] = {MakeSquareTarget(450).value(), testing::Grid(5, 5, 100), testing::Grid(100, 100, 4.5)};
  for (const PlanarTarget& target : targets) {
    const int stride = target.size() > 1000 ? 997 : 1;
    for (int trial = 0; trial < (target.size() > 1000 ? 2 : 10); ++trial) {
      const std::vector<Eigen::Vector2d> k = Normalized(testing::RandomPose(rng), target);
      for (auto variant : {ClosedFormVariant::kPaper, ClosedFormVariant::kNearestRotation}) {
        const Eigen::Matrix<double, 6, Eigen::Dynamic> s = ClosedFormSensitivity(variant, target, k);
        auto quantities = [&](const std::vector<Eigen::Vector2d>& kk) {
          const ClosedFormSolution sol = SolveClosedForm(variant, target, kk).value();
          Vector6d q;
          q << AttitudeFromRotation(sol.camera_from_target.rotation).Vector(), sol.camera_from_target.translation_mm;
          return q;
        };
        // 10 000 points: each moves q by ~1/n as much, so rounding (sqrt(2n) eps |q| / h over the
        // 20 000-term sums) needs h = 1e-4; its truncation h^2/6 |q'''| is as small relative to S.
        const double h = target.size() > 1000 ? 1e-4 : 1e-7;
        for (int j = 0; j < 2 * target.size(); j += stride) {
          std::vector<Eigen::Vector2d> plus = k, minus = k;
          plus[j / 2](j % 2) += h;
          minus[j / 2](j % 2) -= h;
          const Vector6d numeric = (quantities(plus) - quantities(minus)) / (2 * h);
          for (int q = 0; q < 6; ++q) {
            EXPECT_NEAR(s(q, j), numeric(q), 1e-6 * s.row(q).cwiseAbs().maxCoeff())
                << "quantity " << q << " input " << j << " of " << target.size() << " points";
          }
        }
      }
    }
  }
}

// The orthonormal projection uses the constraint the seed's eq. 11 ignores. Measured over the
// seed's nine attitudes with 0.3 px Gaussian noise (2000 seeded trials each): the mean-square
// azimuth error of closed_form is lower; pitch and roll are the same to Monte Carlo precision.
TEST(ClosedForm, MorePreciseThanPaperInAzimuth) {
  const SystemDesign seed = testing::Seed();
  auto rng = MakeRng("MorePreciseThanPaperInAzimuth");
  std::normal_distribution<double> noise(0, 0.3);
  double paper_sq = 0, closed_sq = 0;
  for (const Attitude& attitude : seed.attitudes) {
    const Pose truth = Pose::FromAttitude(attitude, seed.translation_mm);
    const auto pixels = testing::Pixels(seed.camera, truth, seed.target);
    for (int trial = 0; trial < 2000; ++trial) {
      auto noisy = pixels;
      for (auto& p : noisy) p += Eigen::Vector2d(noise(rng), noise(rng));
      const double paper = EstimatePose(seed.camera, seed.target, noisy, EstimatorOptionsFor(Estimator::kPaper))->attitude.azimuth_rad;
      const double closed =
          EstimatePose(seed.camera, seed.target, noisy, EstimatorOptionsFor(Estimator::kClosedForm))->attitude.azimuth_rad;
      paper_sq += std::pow(paper - attitude.azimuth_rad, 2);
      closed_sq += std::pow(closed - attitude.azimuth_rad, 2);
    }
  }
  // Measured ratio ~0.64; the standard error of each mean square at 18000 trials is ~1 %, so
  // a ratio below 0.8 is a real difference, not noise.
  EXPECT_LT(closed_sq / paper_sq, 0.8);
}

}  // namespace
}  // namespace p4pcal
