// SPDX-License-Identifier: Apache-2.0
#include "p4pcal/estimators/refine.h"

#include <gtest/gtest.h>

#include <limits>

#include <ceres/tiny_solver.h>

#include "p4pcal/analysis/design.h"
#include "p4pcal/base/camera.h"
#include "p4pcal/base/pose.h"
#include "p4pcal/base/target.h"
#include "p4pcal/estimators/covariance.h"
#include "p4pcal/estimators/estimator.h"
#include "../src/base/projection.h"
#include "test_scenes.h"

namespace p4pcal {
namespace {

double RotationAngle(const Eigen::Matrix3d& a, const Eigen::Matrix3d& b) {
  return Eigen::AngleAxisd(a.transpose() * b).angle();
}

TEST(Refine, OptionsAreValidated) {
  RefineOptions o;
  EXPECT_TRUE(o.Validate().ok());
  o.max_iterations = 0;
  EXPECT_NE(o.Validate().message().find("max_iterations"), std::string::npos);
  o = {};
  o.loss_scale_px = -1;
  EXPECT_NE(o.Validate().message().find("loss_scale_px"), std::string::npos);
  o = {};
  o.pixel_sigma_px = std::nan("");
  EXPECT_FALSE(o.Validate().ok());
  EXPECT_TRUE(ParseRobustLoss("huber").ok());
  EXPECT_FALSE(ParseRobustLoss("tukey").ok());
}

// From the closed form and from starts 5 deg and 10 % of the distance off, at every seed
// attitude; noise-free data, so convergence is to the truth (1e-9 rad, 1e-6 mm: the solver's
// tolerances are 1e-14 relative).
TEST(Refine, ConvergesFromPerturbedStarts) {
  const SystemDesign seed = testing::Seed();
  auto rng = testing::MakeRng("ConvergesFromPerturbedStarts");
  std::uniform_real_distribution<double> unit(-1, 1);
  for (const PlanarTarget& target : {seed.target, testing::Grid(9, 6, 50)}) {
    for (const Attitude& attitude : seed.attitudes) {
      const Pose truth = Pose::FromAttitude(attitude, seed.translation_mm);
      const auto pixels = testing::Pixels(seed.camera, truth, target);
      for (int trial = 0; trial < 4; ++trial) {
        const Eigen::Vector3d axis = Eigen::Vector3d(unit(rng), unit(rng), unit(rng)).normalized();
        Pose start = truth;
        start.rotation = Eigen::AngleAxisd(RadFromDeg(5), axis).toRotationMatrix() * truth.rotation;
        start.translation_mm += 0.1 * truth.translation_mm.norm() *
                                Eigen::Vector3d(unit(rng), unit(rng), unit(rng)).normalized();
        const StatusOr<RefinedPose> r = RefinePose(seed.camera, target, pixels, start);
        ASSERT_TRUE(r.ok()) << r.status().message();
        EXPECT_TRUE(r->summary.converged) << r->summary.message;
        EXPECT_LT(RotationAngle(r->camera_from_target.rotation, truth.rotation), 1e-9);
        EXPECT_LT((r->camera_from_target.translation_mm - truth.translation_mm).norm(), 1e-6);
        EXPECT_LT(r->summary.rms_px, 1e-8);
        EXPECT_GE(r->summary.initial_cost, r->summary.final_cost);
      }
    }
  }
}

// The residuals of n points at (rvec, t), with their Jacobian analytic, by Jets and by central
// differences, on cameras with and without distortion, at rotations from 1e-9 rad (the series
// branch of J_l) to 3 rad.
struct JacobianCase {
  internal::AllPointsResiduals residuals;
  std::array<double, 6> x;
};

std::vector<JacobianCase> JacobianCases() {
  auto rng = testing::MakeRng("AnalyticJacobian");
  std::uniform_real_distribution<double> unit(-1, 1);
  Intrinsics rational = testing::DistortedCamera();
  rational.distortion.k4 = 0.05;
  rational.distortion.k5 = -0.01;
  rational.distortion.k6 = 0.002;
  std::vector<JacobianCase> cases;
  for (const Intrinsics& camera : {testing::Seed().camera, testing::DistortedCamera(), rational}) {
    const PlanarTarget target = testing::Grid(5, 4, 40);
    for (const double angle : {1e-9, 1e-4, 5e-3, 0.02, 0.7, 3.0}) {
      const Eigen::Vector3d axis = Eigen::Vector3d(unit(rng), unit(rng), unit(rng)).normalized();
      // Seen from 900 mm along the target's normal, so every point is in front at any angle.
      const Eigen::Matrix3d r = Eigen::AngleAxisd(angle, axis).toRotationMatrix();
      const Eigen::Vector3d t = r * Eigen::Vector3d(-80, -60, 0) + Eigen::Vector3d(10 * unit(rng), 10 * unit(rng), 900);
      const Pose pose{r, t};
      const std::vector<Eigen::Vector2d> pixels = testing::Pixels(camera, pose, target);
      std::vector<internal::ReprojectionResidual> points;
      for (int i = 0; i < target.size(); ++i) {
        points.emplace_back(camera, target.points_mm[i],
                            pixels[i] + Eigen::Vector2d(unit(rng), unit(rng)), 0.3);
      }
      const Eigen::Vector3d w = angle * axis;  // the rvec, exactly (RvecFromRotation would round)
      cases.push_back({internal::AllPointsResiduals(std::move(points)), {w(0), w(1), w(2), t(0), t(1), t(2)}});
    }
  }
  return cases;
}

// The rotation of a double rvec (one sincos of a / 2, shared with J_l) against Ceres' Rodrigues
// formula for Jets and Eigen's AngleAxis, at angles from 0 through the series' switch at 1e-2 to
// near pi: equal to 2e-15 per element. Each element sums at most three terms of magnitude <= 2
// (1 - cos a <= 2), each from about two roundings of 1.1e-16 relative: 1.3e-15 for either side, no
// cancellation (1 - cos a = 2 sin^2(a / 2)). Below a ~ 1.5e-8 Ceres' formula is I + [rvec]x, off
// the exact rotation by a^2 / 2 < 1.2e-16, within the same bound.
TEST(RefineJacobian, RotationOfPoseIsRodrigues) {
  const Eigen::Vector3d axis = Eigen::Vector3d(0.3, -0.8, 0.52).normalized();
  for (double a : {0.0, 1e-12, 1e-8, 1e-4, 0.00999999, 0.01, 0.0100001, 0.5, 2.0, 3.0, kPi - 1e-6}) {
    const Eigen::Vector3d w = a * axis;
    double r[9];
    internal::RotationOfPose(w.data(), r);
    const Eigen::Matrix3d ours = Eigen::Map<const Eigen::Matrix<double, 3, 3, Eigen::RowMajor>>(r);
    using Jet = ceres::Jet<double, 1>;
    const Jet w_jet[3] = {Jet(w(0)), Jet(w(1)), Jet(w(2))};
    Jet r_jet[9];
    internal::RotationOfPose(w_jet, r_jet);
    Eigen::Matrix3d ceres_rotation;
    for (int i = 0; i < 9; ++i) ceres_rotation(i / 3, i % 3) = r_jet[i].a;
    const Eigen::Matrix3d eigen_rotation = Eigen::AngleAxisd(a, axis).toRotationMatrix();
    EXPECT_LT((ours - ceres_rotation).cwiseAbs().maxCoeff(), 2e-15) << "angle " << a;
    EXPECT_LT((ours - eigen_rotation).cwiseAbs().maxCoeff(), 2e-15) << "angle " << a;
  }
}

using RowJacobian = Eigen::Matrix<double, Eigen::Dynamic, 6, Eigen::RowMajor>;

// Analytic against Jets: the same derivative by two routes, equal to rounding. Tolerance 1e-9
// of the Jacobian's largest entry: a few hundred operations each at 1e-16 relative, and J_l's
// closed form, whose (a - sin a) / a^3 keeps 1e-16 / a^2 relative (at most 2.5e-12 at a = 0.02);
// plus a = |rvec|: below a = 1.5e-8 Ceres' rotation is I + [rvec]x, whose Jet derivative departs
// from the exact one (the analytic) by O(a).
TEST(RefineJacobian, AnalyticEqualsJets) {
  for (const JacobianCase& c : JacobianCases()) {
    const int m = c.residuals.size();
    Eigen::VectorXd r_analytic(m), r_jets(m);
    RowJacobian analytic(m, 6), jets(m, 6);
    ASSERT_TRUE(c.residuals.Evaluate(c.x.data(), r_analytic.data(), analytic.data(), true));
    ASSERT_TRUE(c.residuals.EvaluateWithJets(c.x.data(), r_jets.data(), jets.data(), true));
    EXPECT_LT((r_analytic - r_jets).cwiseAbs().maxCoeff(), 1e-12 * (1 + r_jets.cwiseAbs().maxCoeff()));
    const double angle = Eigen::Vector3d(c.x[0], c.x[1], c.x[2]).norm();
    EXPECT_LT((analytic - jets).cwiseAbs().maxCoeff(), (1e-9 + angle) * jets.cwiseAbs().maxCoeff())
        << "rvec " << c.x[0] << " " << c.x[1] << " " << c.x[2];
  }
}

// Analytic against central differences with step h = 1e-6 (rad, mm): truncation error h^2/6
// times the third derivative, rounding 1e-16 |r| / h; together below 1e-6 of the largest entry
// for residuals of a few hundred (0.3 px whitening, pixels near 1e3).
TEST(RefineJacobian, AnalyticEqualsCentralDifferences) {
  for (const JacobianCase& c : JacobianCases()) {
    const int m = c.residuals.size();
    Eigen::VectorXd r(m), plus(m), minus(m);
    RowJacobian analytic(m, 6);
    ASSERT_TRUE(c.residuals.Evaluate(c.x.data(), r.data(), analytic.data(), true));
    RowJacobian numeric(m, 6);
    const double h = 1e-6;
    for (int k = 0; k < 6; ++k) {
      std::array<double, 6> xp = c.x, xm = c.x;
      xp[k] += h;
      xm[k] -= h;
      ASSERT_TRUE(c.residuals.Evaluate(xp.data(), plus.data(), nullptr, true));
      ASSERT_TRUE(c.residuals.Evaluate(xm.data(), minus.data(), nullptr, true));
      numeric.col(k) = (plus - minus) / (2 * h);
    }
    EXPECT_LT((analytic - numeric).cwiseAbs().maxCoeff(), 1e-6 * analytic.cwiseAbs().maxCoeff())
        << "rvec " << c.x[0] << " " << c.x[1] << " " << c.x[2];
  }
}

// The accumulated normal equations are J^T J, J^T r and |r|^2 / 2 of the stored Jacobian.
TEST(RefineJacobian, AccumulatedNormalEquationsEqualTheStoredJacobians) {
  for (const JacobianCase& c : JacobianCases()) {
    const int m = c.residuals.size();
    Eigen::VectorXd r(m);
    RowJacobian j(m, 6);
    ASSERT_TRUE(c.residuals.Evaluate(c.x.data(), r.data(), j.data(), true));
    internal::NormalEquations normal;
    ASSERT_TRUE(c.residuals.Accumulate(c.x.data(), &normal));
    const Matrix6d jtj = j.transpose() * j;
    EXPECT_LT((normal.jtj - jtj).cwiseAbs().maxCoeff(), 1e-12 * jtj.cwiseAbs().maxCoeff());
    EXPECT_LT((normal.jtr - j.transpose() * r).cwiseAbs().maxCoeff(), 1e-12 * (j.transpose() * r).cwiseAbs().maxCoeff());
    EXPECT_NEAR(normal.cost, 0.5 * r.squaredNorm(), 1e-12 * r.squaredNorm());
    EXPECT_NEAR(c.residuals.Cost(c.x.data()), normal.cost, 1e-12 * normal.cost);
  }
}

// The refinement runs ceres::TinySolver's iteration on accumulated normal equations: from the
// same starts, on the seed's square and a 9 x 6 grid with noise and distortion, it reaches
// TinySolver's minimum (on the Jet residuals) in the same number of iterations. Tolerance: both
// stop within the parameter tolerance (1e-8 of |x|) of one minimum; 1e-7 rad and 1e-7 of the
// distance allow for two stopping points on either side of it.
struct TinyJets {
  using Scalar = double;
  enum { NUM_RESIDUALS = Eigen::Dynamic, NUM_PARAMETERS = 6 };
  const internal::AllPointsResiduals* residuals;
  int NumResiduals() const { return residuals->size(); }
  bool operator()(const double* x, double* r, double* j) const { return residuals->EvaluateWithJets(x, r, j, false); }
};

TEST(Refine, SameMinimumAndIterationsAsCeresTinySolver) {
  auto rng = testing::MakeRng("SameAsTinySolver");
  std::normal_distribution<double> noise(0, 0.3);
  std::uniform_real_distribution<double> unit(-1, 1);
  int same_iterations = 0, runs = 0;
  for (const Intrinsics& camera : {testing::Seed().camera, testing::DistortedCamera()}) {
    for (const PlanarTarget& target : {testing::Seed().target, testing::Grid(9, 6, 25)}) {
      for (int trial = 0; trial < 25; ++trial) {
        const Pose truth = testing::RandomPoseInView(rng, camera, target);
        std::vector<Eigen::Vector2d> pixels = testing::Pixels(camera, truth, target);
        for (auto& p : pixels) p += Eigen::Vector2d(noise(rng), noise(rng));
        Pose start = truth;
        start.rotation = Eigen::AngleAxisd(RadFromDeg(2), Eigen::Vector3d(unit(rng), unit(rng), unit(rng)).normalized())
                             .toRotationMatrix() * truth.rotation;
        start.translation_mm *= 1.02;
        RefineOptions options;
        options.refine_mirror = false;
        const StatusOr<RefinedPose> ours = RefinePose(camera, target, pixels, start, options);
        ASSERT_TRUE(ours.ok()) << ours.status().message();
        std::vector<internal::ReprojectionResidual> points;
        for (int i = 0; i < target.size(); ++i) points.emplace_back(camera, target.points_mm[i], pixels[i], 1.0);
        const internal::AllPointsResiduals residuals(std::move(points));
        ceres::TinySolver<TinyJets> tiny;
        tiny.options.max_num_iterations = options.max_iterations;
        tiny.options.gradient_tolerance = options.gradient_tolerance;
        tiny.options.parameter_tolerance = options.parameter_tolerance;
        tiny.options.function_tolerance = options.function_tolerance * target.size();
        const std::array<double, 6> x0 = internal::PoseParameters(start);
        Eigen::Matrix<double, 6, 1> x = Eigen::Map<const Eigen::Matrix<double, 6, 1>>(x0.data());
        const auto& summary = tiny.Solve(TinyJets{&residuals}, &x);
        const Pose theirs{RotationFromRvec(x.head<3>()), x.tail<3>()};
        EXPECT_LT(RotationAngle(ours->camera_from_target.rotation, theirs.rotation), 1e-7);
        EXPECT_LT((ours->camera_from_target.translation_mm - theirs.translation_mm).norm(),
                  1e-7 * theirs.translation_mm.norm());
        EXPECT_NEAR(ours->summary.final_cost, summary.final_cost, 1e-9 * (1 + summary.final_cost));
        same_iterations += ours->summary.iterations == summary.iterations;
        ++runs;
      }
    }
  }
  // Rounding may move a stopping test by one iteration on a rare run, never on most.
  std::printf("%d of %d runs in the same number of iterations\n", same_iterations, runs);
  EXPECT_GE(same_iterations, runs * 9 / 10);
}

TEST(Refine, StartOnTheMirrorBranchIsDetected) {
  const SystemDesign seed = testing::Seed();
  const PlanarTarget grid = testing::Grid(9, 6, 50);
  const Pose truth = Pose::FromAttitude(Attitude::FromDegrees(10, 25, -15), {100, 50, 1500});
  const auto pixels = testing::Pixels(seed.camera, truth, grid);
  RefineOptions options;
  options.pixel_sigma_px = 0.3;
  const StatusOr<RefinedPose> r = RefinePose(seed.camera, grid, pixels, MirrorPose(truth), options);
  ASSERT_TRUE(r.ok()) << r.status().message();
  EXPECT_TRUE(r->started_on_mirror);
  EXPECT_TRUE(r->has_mirror);
  EXPECT_LT(RotationAngle(r->camera_from_target.rotation, truth.rotation), 1e-9);
  EXPECT_FALSE(r->ambiguous);
  EXPECT_GT(r->chi2_difference, 9.0);
}

// The same start with sigma estimated (0.3 px noise): the mirror's solve wins, and sigma_hat and the
// chi-square difference are the kept solution's, sigma^2 = SSR / (2n - 6) with SSR = n rms^2 (issue
// 32: they were the first solve's, the worse one's, whose larger SSR shrank the difference towards
// "ambiguous" and was reported as sigma_px).
TEST(Refine, AWinningMirrorSetsTheEstimatedSigma) {
  const SystemDesign seed = testing::Seed();
  const PlanarTarget grid = testing::Grid(9, 6, 50);
  const Pose truth = Pose::FromAttitude(Attitude::FromDegrees(10, 25, -15), {100, 50, 1500});
  auto pixels = testing::Pixels(seed.camera, truth, grid);
  auto rng = testing::MakeRng("AWinningMirrorSetsTheEstimatedSigma");
  std::normal_distribution<double> noise(0, 0.3);
  for (auto& p : pixels) p += Eigen::Vector2d(noise(rng), noise(rng));
  const StatusOr<RefinedPose> r = RefinePose(seed.camera, grid, pixels, MirrorPose(truth), RefineOptions{});
  ASSERT_TRUE(r.ok()) << r.status().message();
  ASSERT_TRUE(r->started_on_mirror);
  const int n = grid.size();
  const double ssr = n * r->summary.rms_px * r->summary.rms_px, mirror_ssr = n * r->mirror_rms_px * r->mirror_rms_px;
  const double sigma_sq = ssr / (2 * n - 6);
  EXPECT_NEAR(r->sigma_px, std::sqrt(sigma_sq), 1e-12 * r->sigma_px);
  EXPECT_NEAR(r->sigma_px, 0.3, 0.3 * 0.25);  // 102 degrees of freedom: sigma_hat within 7 % (1 sd), 25 % is 3.5 sd
  EXPECT_NEAR(r->chi2_difference, (mirror_ssr - ssr) / sigma_sq, 1e-9 * r->chi2_difference);
}

// A small target nearly face-on and far away: both planar solutions explain 1 px noise.
TEST(Refine, FlagsTheAmbiguityOfSmallFaceOnTargets) {
  const SystemDesign seed = testing::Seed();
  const PlanarTarget small = MakeSquareTarget(40).value();
  const Pose truth = Pose::FromAttitude(Attitude::FromDegrees(0, 2, 1), {0, 0, 5000});
  auto pixels = testing::Pixels(seed.camera, truth, small);
  auto rng = testing::MakeRng("FlagsTheAmbiguityOfSmallFaceOnTargets");
  std::normal_distribution<double> noise(0, 1.0);
  for (auto& p : pixels) p += Eigen::Vector2d(noise(rng), noise(rng));
  RefineOptions options;
  options.pixel_sigma_px = 1.0;
  const StatusOr<RefinedPose> r = RefinePose(seed.camera, small, pixels, truth, options);
  ASSERT_TRUE(r.ok());
  EXPECT_TRUE(r->has_mirror);
  EXPECT_TRUE(r->ambiguous) << "chi2 difference " << r->chi2_difference;
}

// The mirror is refined only when its start is a contender (issue 9: half the cost of a
// clear pose). Over 3000 seeded views of 4 to 54 points, 0.5 to 20 m away at up to 60 deg,
// the shortcut changes neither the pose nor any ambiguity flag against refining every mirror.
TEST(Refine, MirrorShortcutNeverHidesAnAmbiguity) {
  const SystemDesign seed = testing::Seed();
  const PlanarTarget targets[] = {seed.target, testing::Grid(9, 6, 50), testing::Grid(3, 3, 20)};
  auto rng = testing::MakeRng("MirrorShortcut");
  std::normal_distribution<double> noise(0, 0.3);
  std::uniform_real_distribution<double> depth(500, 20000), azimuth(-60, 60), tilt(-40, 40);
  RefineOptions fast, full;
  fast.pixel_sigma_px = full.pixel_sigma_px = 0.3;
  full.mirror_contender_chi2 = std::numeric_limits<double>::infinity();
  int skipped = 0, ambiguous = 0;
  for (int trial = 0; trial < 3000; ++trial) {
    const PlanarTarget& target = targets[trial % 3];
    const Pose truth =
        Pose::FromAttitude(Attitude::FromDegrees(azimuth(rng), tilt(rng), tilt(rng)), Eigen::Vector3d(0, 0, depth(rng)));
    StatusOr<std::vector<Eigen::Vector2d>> pixels = ProjectTarget(seed.camera, truth, target);
    if (!pixels.ok()) continue;
    for (auto& p : *pixels) p += Eigen::Vector2d(noise(rng), noise(rng));
    const StatusOr<RefinedPose> a = RefinePose(seed.camera, target, *pixels, truth, fast);
    const StatusOr<RefinedPose> b = RefinePose(seed.camera, target, *pixels, truth, full);
    ASSERT_EQ(a.ok(), b.ok());
    if (!a.ok()) continue;
    EXPECT_EQ(a->ambiguous, b->ambiguous) << trial;
    EXPECT_LT((a->camera_from_target.rotation - b->camera_from_target.rotation).norm(), 1e-12) << trial;
    skipped += b->has_mirror && !a->has_mirror;
    ambiguous += b->ambiguous;
  }
  // Both kinds occur, or the test proves nothing.
  EXPECT_GT(skipped, 300);
  EXPECT_GT(ambiguous, 300);
}

TEST(Refine, BadInputIsAnError) {
  const SystemDesign seed = testing::Seed();
  const auto pixels = testing::Pixels(seed.camera, testing::SeedPose(0, 0, 0), seed.target);
  EXPECT_FALSE(RefinePose(seed.camera, seed.target, {pixels[0]}, testing::SeedPose(0, 0, 0)).ok());
  auto nan_pixels = pixels;
  nan_pixels[1](0) = std::nan("");
  const auto r = RefinePose(seed.camera, seed.target, nan_pixels, testing::SeedPose(0, 0, 0));
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.status().message().find("image point 2"), std::string::npos);
  const std::vector<double> sigmas = {1, 1, 0, 1};
  EXPECT_FALSE(RefinePose(seed.camera, seed.target, pixels, testing::SeedPose(0, 0, 0), {}, &sigmas).ok());
}

// The refined estimate at the seed's nine attitudes under Gaussian 0.3 px noise: the Monte
// Carlo standard deviation of each angle is within 3 % of the Jacobian covariance's sigma
// (standard error of a standard deviation at N = 20000 is 1/sqrt(2N) = 0.5 %; the
// nonlinearity at 0.3 px is ~1e-3 relative), and the mean error is within 4 standard errors
// (sigma / sqrt(N)) of zero. Efficiency: the RMS error over the Cramer-Rao bound (the same
// covariance) is at most 1.02 for n = 4 and a 9x6 grid. Started from the closed form, with the
// mirror refined as in EstimatePose.
TEST(RefineMonteCarlo, MatchesTheJacobianCovariance) {
  const SystemDesign seed = testing::Seed();
  RefineOptions options;
  options.pixel_sigma_px = 0.3;
  const int trials = 20000;
  struct Case {
    PlanarTarget target;
    std::vector<Attitude> attitudes;
  };
  const Case cases[] = {{seed.target, seed.attitudes},
                        {testing::Grid(9, 6, 50), {seed.attitudes[0], seed.attitudes[5]}}};
  for (const Case& c : cases) {
    for (size_t a = 0; a < c.attitudes.size(); ++a) {
      const Pose truth = Pose::FromAttitude(c.attitudes[a], seed.translation_mm);
      const auto pixels = testing::Pixels(seed.camera, truth, c.target);
      const PoseCovariance cov =
          ComputePoseCovariance(seed.camera, c.target, pixels, truth, 0.3).value();
      auto rng = testing::MakeRng("RefineMonteCarlo", a + 100 * c.target.size());
      std::normal_distribution<double> noise(0, 0.3);
      Eigen::Vector3d sum = Eigen::Vector3d::Zero(), sum_sq = Eigen::Vector3d::Zero();
      for (int t = 0; t < trials; ++t) {
        auto noisy = pixels;
        for (auto& p : noisy) p += Eigen::Vector2d(noise(rng), noise(rng));
        // The whole pipeline: closed form, refinement and the mirror check.
        const PoseEstimate start = EstimatePose(seed.camera, c.target, noisy, EstimatorOptionsFor(Estimator::kClosedForm)).value();
        const RefinedPose r =
            RefinePose(seed.camera, c.target, noisy, start.camera_from_target, options).value();
        Eigen::Vector3d error = AttitudeFromRotation(r.camera_from_target.rotation).Vector() -
                                c.attitudes[a].Vector();
        sum += error;
        sum_sq += error.cwiseAbs2();
      }
      for (int q = 0; q < 3; ++q) {
        const double sigma = std::sqrt(cov.quantities(q, q));
        const double mean = sum(q) / trials;
        const double std_dev = std::sqrt(sum_sq(q) / trials - mean * mean);
        const double rms = std::sqrt(sum_sq(q) / trials);
        EXPECT_NEAR(std_dev / sigma, 1.0, 0.03) << "n " << c.target.size() << " attitude " << a << " q " << q;
        EXPECT_LT(std::abs(mean), 4 * sigma / std::sqrt(trials)) << "attitude " << a << " q " << q;
        EXPECT_LE(rms / sigma, 1.02) << "n " << c.target.size() << " attitude " << a << " q " << q;
      }
    }
  }
}

}  // namespace
}  // namespace p4pcal

namespace p4pcal {
namespace {

// EstimatePose(kRefined) reports the refined rotation and its attitude, not the start's.
TEST(Refine, EstimatePoseReportsTheRefinedAttitude) {
  const SystemDesign seed = testing::Seed();
  auto rng = testing::MakeRng("EstimatePoseReportsTheRefinedAttitude");
  std::normal_distribution<double> noise(0, 0.3);
  auto pixels = testing::Pixels(seed.camera, testing::SeedPose(30, 5, 5), seed.target);
  for (auto& p : pixels) p += Eigen::Vector2d(noise(rng), noise(rng));
  const PoseEstimate closed = EstimatePose(seed.camera, seed.target, pixels, EstimatorOptionsFor(Estimator::kClosedForm)).value();
  const PoseEstimate refined = EstimatePose(seed.camera, seed.target, pixels, EstimatorOptionsFor(Estimator::kRefined)).value();
  const RefinedPose direct =
      RefinePose(seed.camera, seed.target, pixels, closed.camera_from_target).value();
  // The same minimum from starts that differ by rounding (EstimatePose re-orthonormalises the
  // start): equal to the solver's convergence, ~1e-9 rad at the default tolerances; 1e-8 allowed.
  EXPECT_LT((refined.camera_from_target.rotation - direct.camera_from_target.rotation).norm(), 1e-8);
  const Attitude expected = AttitudeFromRotation(direct.camera_from_target.rotation);
  EXPECT_NEAR(refined.attitude.azimuth_rad, expected.azimuth_rad, 1e-8);
  EXPECT_NEAR(refined.attitude.pitch_rad, expected.pitch_rad, 1e-8);
  EXPECT_NEAR(refined.attitude.roll_rad, expected.roll_rad, 1e-8);
  // With 0.3 px noise the refinement moves the closed form by ~0.01-0.1 deg.
  EXPECT_GT(std::abs(refined.attitude.pitch_rad - closed.attitude.pitch_rad), 1e-7);
}

// At the seed's small tilts the mirror start returns to the same minimum: no second solution,
// not ambiguous.
TEST(Refine, NoDistinctMirrorAtSmallTilts) {
  const SystemDesign seed = testing::Seed();
  auto rng = testing::MakeRng("NoDistinctMirrorAtSmallTilts");
  std::normal_distribution<double> noise(0, 0.3);
  for (const Attitude& attitude : seed.attitudes) {
    auto pixels = testing::Pixels(seed.camera, Pose::FromAttitude(attitude, seed.translation_mm), seed.target);
    for (auto& p : pixels) p += Eigen::Vector2d(noise(rng), noise(rng));
    const PoseEstimate closed = EstimatePose(seed.camera, seed.target, pixels, EstimatorOptionsFor(Estimator::kClosedForm)).value();
    const RefinedPose r =
        RefinePose(seed.camera, seed.target, pixels, closed.camera_from_target).value();
    EXPECT_FALSE(r.ambiguous);
  }
}

}  // namespace
}  // namespace p4pcal

namespace p4pcal {
namespace {

// The robust path (ceres::Problem, one block and loss per point) and the least-squares path
// (ceres::TinySolver) minimise the same cost when the loss scale is far above every residual:
// Huber is then exactly quadratic, so both converge to the same pose, each to its parameter
// tolerance: steps below 1e-12 |x| with |x| ~ 2000 (mm) stop them, ~2e-9 in rvec each, so the
// two agree to 1e-8 rad and 1e-6 mm.
TEST(Refine, RobustAndLeastSquaresPathsAgreeWithoutOutliers) {
  const SystemDesign seed = testing::Seed();
  const PlanarTarget grid = testing::Grid(9, 6, 50);
  const Pose truth = testing::SeedPose(30, 5, 5);
  auto pixels = testing::Pixels(seed.camera, truth, grid);
  auto rng = testing::MakeRng("RobustAndLeastSquaresPathsAgree");
  std::normal_distribution<double> noise(0, 0.3);
  for (auto& p : pixels) p += Eigen::Vector2d(noise(rng), noise(rng));
  RefineOptions plain, huber;
  huber.loss = RobustLoss::kHuber;
  huber.loss_scale_px = 1e6;
  const RefinedPose a = RefinePose(seed.camera, grid, pixels, truth, plain).value();
  const RefinedPose b = RefinePose(seed.camera, grid, pixels, truth, huber).value();
  EXPECT_LT(RotationAngle(a.camera_from_target.rotation, b.camera_from_target.rotation), 1e-8);
  EXPECT_LT((a.camera_from_target.translation_mm - b.camera_from_target.translation_mm).norm(), 1e-6);
  EXPECT_NEAR(a.summary.rms_px, b.summary.rms_px, 1e-9);
}

// One corner 30 px off: least squares is pulled away, Huber and Cauchy at 1 px are not. The
// outlier moves the least-squares azimuth by ~0.05 deg; robust fits stay within 4 sigma
// (sigma ~0.006 deg for this grid at 0.3 px).
TEST(Refine, RobustLossesResistAnOutlier) {
  const SystemDesign seed = testing::Seed();
  const PlanarTarget grid = testing::Grid(9, 6, 50);
  const Pose truth = testing::SeedPose(30, 5, 5);
  auto pixels = testing::Pixels(seed.camera, truth, grid);
  auto rng = testing::MakeRng("RobustLossesResistAnOutlier");
  std::normal_distribution<double> noise(0, 0.3);
  for (auto& p : pixels) p += Eigen::Vector2d(noise(rng), noise(rng));
  pixels[0] += Eigen::Vector2d(30, -30);
  const double sigma = std::sqrt(
      ComputePoseCovariance(seed.camera, grid, testing::Pixels(seed.camera, truth, grid), truth, 0.3)
          .value().quantities(0, 0));
  auto azimuth_error = [&](RobustLoss loss) {
    RefineOptions o;
    o.loss = loss;
    o.loss_scale_px = 1.0;
    const RefinedPose r = RefinePose(seed.camera, grid, pixels, truth, o).value();
    EXPECT_TRUE(r.summary.converged) << RobustLossName(loss) << ": " << r.summary.message;
    return std::abs(AttitudeFromRotation(r.camera_from_target.rotation).azimuth_rad -
                    truth.attitude().azimuth_rad);
  };
  EXPECT_GT(azimuth_error(RobustLoss::kNone), 6 * sigma);
  EXPECT_LT(azimuth_error(RobustLoss::kHuber), 4 * sigma);
  EXPECT_LT(azimuth_error(RobustLoss::kCauchy), 4 * sigma);
}

}  // namespace
}  // namespace p4pcal

namespace p4pcal {
namespace {

// The ambiguity flag against its stated significance (issue 8, section 6), with the sigma known
// (as EstimateImagePose now passes it). For the mirror hypothesis at offset d from the truth in
// whitened observation space, delta^2 = |P d|^2 (the mirror's chi-square on noise-free pixels),
// the chi-square difference is Delta = delta^2 + 2 delta z, z ~ N(0, 1), to first order. The flag
// (|Delta| < 9) then fires with probability Phi((9 - delta^2) / 2 delta) - Phi((-9 - delta^2) / 2 delta),
// and the estimate is the wrong solution yet unflagged (a miss) with Phi((-9 - delta^2) / 2 delta),
// at most Phi(-3) = 0.135 %. Tolerance: 4 binomial standard errors over 2000 trials, plus 0.03
// for the first-order model (its error at these separations, by the largest delta's rate).
TEST(RefineMonteCarlo, AmbiguityFlagMatchesItsSignificance) {
  const SystemDesign seed = testing::Seed();
  const PlanarTarget square = MakeSquareTarget(100).value();
  const double sigma = 0.3;
  RefineOptions options;
  options.pixel_sigma_px = sigma;
  auto phi = [](double x) { return 0.5 * std::erfc(-x / std::sqrt(2.0)); };
  for (double tilt : {6.0, 9.0, 12.0}) {
    const Pose truth = Pose::FromAttitude(Attitude::FromDegrees(20, tilt, 0.5 * tilt), Eigen::Vector3d(40, -30, 3000));
    const std::vector<Eigen::Vector2d> exact = testing::Pixels(seed.camera, truth, square);
    // delta^2: the mirror refined against the noise-free pixels.
    const RefinedPose clean = RefinePose(seed.camera, square, exact, truth, options).value();
    ASSERT_TRUE(clean.has_mirror) << tilt;
    const double delta2 = clean.chi2_difference, delta = std::sqrt(delta2);
    const double flag_rate = phi((9 - delta2) / (2 * delta)) - phi((-9 - delta2) / (2 * delta));
    const double miss_rate = phi((-9 - delta2) / (2 * delta));
    auto rng = testing::MakeRng("AmbiguityFlag", static_cast<uint64_t>(tilt));
    std::normal_distribution<double> noise(0, sigma);
    const int trials = 2000;
    int flagged = 0, missed = 0;
    for (int t = 0; t < trials; ++t) {
      std::vector<Eigen::Vector2d> px = exact;
      for (auto& p : px) p += Eigen::Vector2d(noise(rng), noise(rng));
      const RefinedPose r = RefinePose(seed.camera, square, px, truth, options).value();
      flagged += r.ambiguous;
      // The wrong solution: its rotation farther from the truth than the mirror's.
      const bool wrong = r.has_mirror && Eigen::AngleAxisd(r.camera_from_target.rotation.transpose() * truth.rotation).angle() >
                                             Eigen::AngleAxisd(r.mirror.rotation.transpose() * truth.rotation).angle();
      missed += wrong && !r.ambiguous;
    }
    const double rate = static_cast<double>(flagged) / trials;
    const double se = std::sqrt(flag_rate * (1 - flag_rate) / trials);
    std::printf("tilt %.0f deg: delta^2 %.2f, flagged %.4f (predicted %.4f), missed %.4f (predicted %.5f)\n", tilt,
                delta2, rate, flag_rate, static_cast<double>(missed) / trials, miss_rate);
    EXPECT_NEAR(rate, flag_rate, 4 * se + 0.03) << tilt;
    EXPECT_LE(static_cast<double>(missed) / trials, miss_rate + 4 * std::sqrt(0.00135 / trials) + 1e-9) << tilt;
  }
}

}  // namespace
}  // namespace p4pcal
