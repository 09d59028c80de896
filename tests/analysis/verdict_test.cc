// SPDX-License-Identifier: Apache-2.0
// The verdict on a calibration (analysis/verdict.h) and the residual tests it judges by
// (calibration/residual_tests.h): the issue's cases, the real sets, and the tests' own
// significance by Monte Carlo.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <random>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "p4pcal/analysis/cross_validation.h"
#include "p4pcal/analysis/judged_calibration.h"
#include "p4pcal/analysis/verdict.h"
#include "p4pcal/base/camera.h"
#include "p4pcal/base/pose.h"
#include "p4pcal/base/target.h"
#include "p4pcal/calibration/calibrate.h"
#include "p4pcal/formats/target_spec.h"
#include "p4pcal/vision/detect.h"
#include "../src/base/statistics.h"
#include "calibration_scenes.h"
#include "test_scenes.h"
#include "verdict_helpers.h"

namespace p4pcal {
namespace {

using testing::NoisyViews;
using testing::RandomViews;
using testing::Scene;
using testing::SyntheticCamera;

std::vector<CalibrationView> ImageViews(const std::string& set, const PlanarTarget& target, size_t limit = 1000) {
  std::vector<CalibrationView> views;
  std::vector<std::string> files;
  for (const auto& e : std::filesystem::directory_iterator(std::string(P4PCAL_SOURCE_DIR) + "/data/" + set)) {
    if (e.path().extension() == ".jpg") files.push_back(e.path().string());
  }
  std::sort(files.begin(), files.end());
  for (const std::string& f : files) {
    if (views.size() >= limit) break;
    const Detection d = DetectTarget(cv::imread(f, cv::IMREAD_GRAYSCALE), target);
    if (d.status == DetectionStatus::kOk) {
      views.push_back({f.substr(f.rfind('/') + 1), PixelsByTargetPoint(d, target.size()), {}, DetectionStatus::kOk, ""});
    }
  }
  return views;
}

using testing::Describe;
using testing::Get;

// The issue's set: six views parallel to the image plane. The focal length trades against the
// distance; with noise the normal matrix is only near-singular, so the calibration converges
// somewhere (fx ~ 1e4 +- 1e4 px) and the verdict must say that the views do not determine it.
// Tilting two of the views by 30 deg determines it (fx to about 1 %).
TEST(Verdict, FrontoParallelViewsDoNotDetermineTheFocalLength) {
  const PlanarTarget board = testing::Grid(9, 6, 30);
  for (CameraModel model : {CameraModel::kPinhole, CameraModel::kOpenCv5}) {
    CalibrateOptions o;
    o.model = model;
    std::mt19937_64 rng = testing::MakeRng("VerdictParallel");
    StatusOr<Calibration> c = Calibrate(board, 1280, 960, testing::FrontoParallelViews(0, rng), o);
    if (!c.ok()) {  // exactly singular: an error naming it (calibrate.h)
      EXPECT_NE(c.status().message().find("fx"), std::string::npos) << c.status().message();
      continue;
    }
    const Verdict v = JudgeCalibration(*c).value();
    const Finding& f = Get(v, "determined_parameters");
    EXPECT_EQ(f.severity, Severity::kFailure) << CameraModelName(model) << "\n" << Describe(v);
    EXPECT_NE(f.summary.find("fx"), std::string::npos) << f.summary;
    EXPECT_NE(f.summary.find("parallel to the image plane"), std::string::npos) << f.summary;
    EXPECT_NE(f.action.find("tilt"), std::string::npos) << f.action;
    EXPECT_EQ(v.headline.rfind("not usable", 0), 0u) << v.headline;

    rng = testing::MakeRng("VerdictParallel");
    const Verdict tilted = JudgeCalibration(Calibrate(board, 1280, 960, testing::FrontoParallelViews(30, rng), o).value()).value();
    // Determined (not "not usable"); two tilted views of six leave the uncertainty above 1 px over
    // more than half the image: "not usable yet", a failure with its action.
    EXPECT_NE(tilted.usability(), Usability::kNotUsable) << CameraModelName(model) << "\n" << Describe(tilted);
    EXPECT_NE(Get(tilted, "determined_parameters").severity, Severity::kFailure);
  }
}

// The real sets say where the uncertainty exceeds 1 px; three views of the chessboard set warn
// with the uncertainty in the corners and an action naming them. The chessboard set's opencv5
// model leaves a pattern whose offset exceeds 3 times the projection uncertainty in a corner (issue
// 31: F 3.66, 0.35 px in one cell): "not usable yet" there; the circle grid's does not.
TEST(Verdict, RealSetsSayWhereTheUncertaintyIsHighAndWhereTheModelMisses) {
  const PlanarTarget chess = testing::Grid(9, 6, 25);
  const std::vector<CalibrationView> views = ImageViews("opencv-chessboard-9x6-left", chess);
  ASSERT_EQ(views.size(), 13u);
  const Verdict all = JudgeCalibration(Calibrate(chess, 640, 480, views).value()).value();
  EXPECT_EQ(all.usability(), Usability::kNotUsableYet) << Describe(all);
  const Finding& miss = Get(all, "residual_pattern");
  EXPECT_EQ(miss.severity, Severity::kFailure) << Describe(all);
  EXPECT_NE(miss.summary.find("is not valid in the"), std::string::npos) << miss.summary;
  EXPECT_GT(miss.figure, 3.0);
  EXPECT_EQ(all.headline.rfind("not usable yet: the projection uncertainty", 0), 0u) << all.headline;
  const Finding& u = Get(all, "projection_uncertainty");
  EXPECT_EQ(u.severity, Severity::kWarning) << Describe(all);
  EXPECT_GT(u.figure, 1.0);
  EXPECT_NE(u.summary.find("above 1 px in"), std::string::npos) << u.summary;
  EXPECT_NE(u.action.find("corner"), std::string::npos) << u.action;

  const std::vector<CalibrationView> three(views.begin(), views.begin() + 3);
  const Verdict few = JudgeCalibration(Calibrate(chess, 640, 480, three).value()).value();
  EXPECT_EQ(few.severity(), Severity::kWarning) << Describe(few);
  EXPECT_EQ(Get(few, "view_count").severity, Severity::kWarning);
  const Finding& corners = Get(few, "projection_uncertainty");
  EXPECT_GT(corners.figure, 1.0);
  EXPECT_NE(corners.summary.find("corner"), std::string::npos) << corners.summary;
  EXPECT_NE(corners.action.find("corners"), std::string::npos) << corners.action;
  EXPECT_NE(few.headline.find(corners.action), std::string::npos) << few.headline;

  const PlanarTarget circles = MakeAsymmetricCirclesTarget(4, 11, 20, false).value();
  const std::vector<CalibrationView> circle_views = ImageViews("circles-asym-4x11-left", circles);
  ASSERT_EQ(circle_views.size(), 25u);
  const Verdict circle = JudgeCalibration(Calibrate(circles, 640, 512, circle_views).value()).value();
  EXPECT_NE(circle.severity(), Severity::kFailure) << Describe(circle);
}

// The issue's quoted cases. Three ChArUco views said "usable, with warnings" with the projection
// uncertainty <= 1 px over 2.7 % of the image (worst 40.9 px): not usable yet, one sentence with
// the worst figure and the action. The chessboard set's opencv5 k3 = 0.095 +- 0.080 passed
// unremarked: Wald's F for k3 = 0 is (0.095 / 0.080)^2 = 1.4, p 0.23, so opencv4 fits as well.
TEST(Verdict, UncertaintyOverMostOfTheImageAndUnneededTermsAreNamed) {
  const PlanarTarget charuco = ParseTargetSpec("charuco:5x7:40:20:DICT_6X6_250").value();
  const std::vector<CalibrationView> views = ImageViews("charuco-5x7-tutorial", charuco);
  ASSERT_EQ(views.size(), 3u);
  const Verdict three = JudgeCalibration(Calibrate(charuco, 640, 480, views).value()).value();
  EXPECT_EQ(three.usability(), Usability::kNotUsableYet) << Describe(three);
  const Finding& u = Get(three, "projection_uncertainty");
  EXPECT_EQ(u.severity, Severity::kFailure);
  EXPECT_GT(u.figure, 10.0);
  EXPECT_EQ(three.headline, "not usable yet: " + u.summary + ": " + u.action);
  EXPECT_NE(u.summary.find("above 1 px over 9"), std::string::npos) << u.summary;  // over 9x %
  VerdictOptions lenient;
  lenient.max_uncertain_share_percent = 100;  // the share gate off: the warning it was
  EXPECT_EQ(Get(JudgeCalibration(Calibrate(charuco, 640, 480, views).value(), lenient).value(), "projection_uncertainty").severity,
            Severity::kWarning);

  const PlanarTarget chess = testing::Grid(9, 6, 25);
  const Verdict all = JudgeCalibration(Calibrate(chess, 640, 480, ImageViews("opencv-chessboard-9x6-left", chess)).value()).value();
  const Finding& terms = Get(all, "distortion_terms");
  EXPECT_EQ(terms.severity, Severity::kWarning) << Describe(all);
  EXPECT_NE(terms.summary.find("k3 = 0.095"), std::string::npos) << terms.summary;
  EXPECT_NEAR(terms.figure, 0.23, 0.01);
  EXPECT_NE(terms.action.find("--model opencv4"), std::string::npos) << terms.action;
  CalibrateOptions lean;
  lean.model = CameraModel::kOpenCv4;  // p1 and p2 are needed: no leaner model named
  const Verdict four = JudgeCalibration(Calibrate(chess, 640, 480, ImageViews("opencv-chessboard-9x6-left", chess), lean).value()).value();
  EXPECT_EQ(Get(four, "distortion_terms").severity, Severity::kOk) << Describe(four);
}

// The radial test fires when the model is too simple for the lens (pinhole on the real sets)
// and is quiet for the model that fits them (opencv5).
TEST(Verdict, LensModelFindingFiresForPinholeOnRealSets) {
  const PlanarTarget chess = testing::Grid(9, 6, 25);
  const std::vector<CalibrationView> views = ImageViews("opencv-chessboard-9x6-left", chess);
  CalibrateOptions pinhole;
  pinhole.model = CameraModel::kPinhole;
  const Verdict simple = JudgeCalibration(Calibrate(chess, 640, 480, views, pinhole).value()).value();
  const Finding& fired = Get(simple, "lens_model");
  // The pinhole misses the lens by 5 px, 23 times the uncertainty there: a failure.
  EXPECT_EQ(fired.severity, Severity::kFailure) << Describe(simple);
  EXPECT_NE(fired.summary.find("the pinhole model misses by"), std::string::npos) << fired.summary;
  EXPECT_NE(fired.action.find("--model opencv5"), std::string::npos) << fired.action;
  const Verdict fitted = JudgeCalibration(Calibrate(chess, 640, 480, views).value()).value();
  EXPECT_EQ(Get(fitted, "lens_model").severity, Severity::kOk) << Describe(fitted);
  const PlanarTarget circles = MakeAsymmetricCirclesTarget(4, 11, 20, false).value();
  const std::vector<CalibrationView> circle_views = ImageViews("circles-asym-4x11-left", circles);
  EXPECT_NE(Get(JudgeCalibration(Calibrate(circles, 640, 512, circle_views, pinhole).value()).value(), "lens_model").severity,
            Severity::kOk);
  EXPECT_EQ(Get(JudgeCalibration(Calibrate(circles, 640, 512, circle_views).value()).value(), "lens_model").severity,
            Severity::kOk);
}

// Eight copies of each of the 25 real circle-grid views: the copies are left out, so the
// intrinsics and their standard deviations are the 25 views' (the same solve: to rounding), with
// a warning naming the copies. Kept on request, every sigma shrinks by about sqrt(8).
TEST(Verdict, CopiesOfViewsAreUsedOnceWithAWarning) {
  const PlanarTarget circles = MakeAsymmetricCirclesTarget(4, 11, 20, false).value();
  const std::vector<CalibrationView> views = ImageViews("circles-asym-4x11-left", circles);
  std::vector<CalibrationView> copies;
  for (int k = 0; k < 8; ++k) {
    for (CalibrationView v : views) {
      v.name += "#" + std::to_string(k);
      copies.push_back(v);
    }
  }
  const Calibration once = Calibrate(circles, 640, 512, views).value();
  const Calibration deduplicated = Calibrate(circles, 640, 512, copies).value();
  const Eigen::VectorXd sd = once.StdDev(), sd_copies = deduplicated.StdDev();
  for (int i = 0; i < sd.size(); ++i) {
    EXPECT_NEAR(deduplicated.camera.Parameters()[i], once.camera.Parameters()[i], 1e-9 * (1 + std::abs(once.camera.Parameters()[i])));
    EXPECT_NEAR(sd_copies(i), sd(i), 1e-9 * sd(i)) << i;
  }
  const Verdict verdict = JudgeCalibration(deduplicated).value();
  const Finding& f = Get(verdict, "duplicate_views");
  EXPECT_EQ(f.severity, Severity::kWarning);
  EXPECT_EQ(f.figure, 175);
  EXPECT_NE(f.summary.find("left01.jpg#1 = left01.jpg#0"), std::string::npos) << f.summary;

  CalibrateOptions keep;
  keep.keep_duplicates = true;
  const Calibration kept = Calibrate(circles, 640, 512, copies, keep).value();
  // 8x the information; the estimated sigma from 8x the degrees of freedom of the same residuals.
  EXPECT_NEAR(kept.StdDev()(0) / sd(0), 1 / std::sqrt(8.0), 0.05);
  EXPECT_EQ(Get(JudgeCalibration(kept).value(), "duplicate_views").severity, Severity::kWarning);
}

// Two renders of one pose with independent noise: the same-pose warning.
TEST(Verdict, TwoExposuresOfOnePoseWarn) {
  Scene scene{SyntheticCamera(), testing::Grid(9, 6, 30), {}};
  std::mt19937_64 rng = testing::MakeRng("VerdictSamePose");
  scene.poses = RandomViews(scene.camera, scene.board, 12, 35, 500, 900, rng);
  scene.poses.push_back(scene.poses[3]);
  const Verdict v = JudgeCalibration(Calibrate(scene.board, 1280, 960, NoisyViews(scene, 0.2, rng)).value()).value();
  const Finding& f = Get(v, "same_pose_views");
  EXPECT_EQ(f.severity, Severity::kWarning) << Describe(v);
  EXPECT_EQ(f.figure, 1);
  EXPECT_NE(f.summary.find("view4 ~ view13"), std::string::npos) << f.summary;
  EXPECT_EQ(Get(v, "duplicate_views").severity, Severity::kOk);
}

// Noise-free input: the estimated sigma is 0; the verdict names it with the action and judges
// no uncertainty (every one would be 0).
TEST(Verdict, NoiseFreeInputNamesTheMissingSigma) {
  Scene scene{SyntheticCamera(), testing::Grid(9, 6, 30), {}};
  std::mt19937_64 rng = testing::MakeRng("VerdictNoiseFree");
  scene.poses = RandomViews(scene.camera, scene.board, 12, 35, 500, 900, rng);
  const Verdict v = JudgeCalibration(Calibrate(scene.board, 1280, 960, NoisyViews(scene, 0.0, rng)).value()).value();
  const Finding& f = Get(v, "pixel_sigma");
  EXPECT_EQ(f.severity, Severity::kWarning);
  EXPECT_NE(f.action.find("--pixel-sigma"), std::string::npos);
  for (const Finding& g : v.findings) EXPECT_NE(g.check, VerdictCheck::kProjectionUncertainty);
  EXPECT_NE(v.headline.find("noise-free"), std::string::npos) << v.headline;
}

// Cross-validation by alternate halves. The real chessboard set's halves (7 and 6 views) agree
// (95 % of the image within 2.5 sigma). A capture whose focal length changed by 1 % between
// alternate views (a zoom touched every other frame: 0.3 px noise, 30 views), calibrated as one,
// averages the two; its halves differ far beyond their uncertainty (fx's sigma is about 0.1 %): a
// warning naming the cause to look for.
TEST(Verdict, AlternateHalvesAgreeOrSayTheUncertaintyIsTooSmall) {
  const PlanarTarget chess = testing::Grid(9, 6, 25);
  const std::vector<CalibrationView> real = ImageViews("opencv-chessboard-9x6-left", chess);
  const Calibration all = Calibrate(chess, 640, 480, real).value();
  const Finding agree = CrossValidationFinding(chess, 640, 480, real, {}, all);
  EXPECT_EQ(agree.severity, Severity::kOk) << agree.summary;
  EXPECT_LT(agree.figure, 3.0);
  EXPECT_NE(agree.summary.find("alternate halves of the views (7 and 6 views): consistent"), std::string::npos) << agree.summary;
  EXPECT_NE(agree.summary.find("agreement does not prove the model"), std::string::npos) << agree.summary;

  Scene scene{SyntheticCamera(), testing::Grid(9, 6, 30), {}};
  std::mt19937_64 rng = testing::MakeRng("VerdictHalves");
  scene.poses = RandomViews(scene.camera, scene.board, 30, 45, 450, 900, rng);
  std::vector<CalibrationView> views = NoisyViews(scene, 0.3, rng);
  Scene zoomed = scene;
  zoomed.camera.fx_px *= 1.01;
  zoomed.camera.fy_px *= 1.01;
  const std::vector<CalibrationView> other = NoisyViews(zoomed, 0.3, rng);
  for (size_t v = 1; v < views.size(); v += 2) views[v].pixels_px = other[v].pixels_px;
  const Calibration mixed = Calibrate(scene.board, 1280, 960, views).value();
  const Finding differ = CrossValidationFinding(scene.board, 1280, 960, views, {}, mixed);
  EXPECT_EQ(differ.severity, Severity::kWarning) << differ.summary;
  EXPECT_GT(differ.figure, 3.0);
  EXPECT_NE(differ.action.find("a lens or focus that changed between views"), std::string::npos) << differ.action;
  // Passed to the verdict, it is one of its findings (and its headline's worst, here).
  const Verdict v = JudgeCalibration(mixed, {}, {differ}).value();
  EXPECT_EQ(v.findings.back().check, VerdictCheck::kCrossValidation);
  // Five views: not made, and said.
  const std::vector<CalibrationView> five(real.begin(), real.begin() + 5);
  const Finding few = CrossValidationFinding(chess, 640, 480, five, {}, Calibrate(chess, 640, 480, five).value());
  EXPECT_EQ(few.severity, Severity::kOk);
  EXPECT_NE(few.summary.find("fewer than 6"), std::string::npos) << few.summary;
}

// The residual tests' false-alarm rate is their significance level: on synthetic sets whose
// model is right (opencv5 truth and fit, Gaussian 0.3 px) the F tests' p-values are uniform to
// first order. M = 300 calibrations: the rejection rate at 0.05 has a binomial standard error of
// sqrt(0.05 * 0.95 / 300) = 0.0126, so [0.05 - 3.5 se, 0.05 + 3.5 se] = [0.006, 0.094]; the
// Kolmogorov-Smirnov distance of the p-values from uniform stays below 1.95 / sqrt(300) = 0.113
// (its 0.1 % critical value). The verdict, which also asks for a 0.1 px effect, fires less.
TEST(Verdict, ResidualTestsFalseAlarmRateIsTheirSignificance) {
  Scene scene{SyntheticCamera(), testing::Grid(9, 6, 30), {}};
  std::mt19937_64 rng = testing::MakeRng("VerdictFalseAlarmViews");
  scene.poses = RandomViews(scene.camera, scene.board, 10, 40, 500, 900, rng);
  CalibrateOptions options;
  options.uncertainty_grid_cols = 4;
  options.uncertainty_grid_rows = 3;
  const int trials = 300;
  const std::vector<Calibration> runs = testing::MonteCarlo(scene, trials, 0.3, options, "VerdictFalseAlarm");
  for (const char* binning : {"image_cells", "radius"}) {
    std::vector<double> p;
    int verdict_alarms = 0;
    for (const Calibration& c : runs) {
      const ResidualStructureTest& t = std::string(binning) == "radius" ? c.residual_tests.radius : c.residual_tests.image_cells;
      ASSERT_TRUE(std::isfinite(t.p_value)) << binning;
      p.push_back(t.p_value);
      const Verdict v = JudgeCalibration(c).value();
      verdict_alarms += Get(v, std::string(binning) == "radius" ? "lens_model" : "residual_pattern").severity != Severity::kOk;
    }
    std::sort(p.begin(), p.end());
    double d = 0;
    for (int i = 0; i < trials; ++i) d = std::max({d, (i + 1.0) / trials - p[i], p[i] - double(i) / trials});
    const double rate = std::count_if(p.begin(), p.end(), [](double x) { return x < 0.05; }) / double(trials);
    EXPECT_GE(rate, 0.006) << binning;
    EXPECT_LE(rate, 0.094) << binning;
    EXPECT_LT(d, 0.113) << binning;
    // At the default 0.01: at most 0.01 + 3.5 sqrt(0.01 * 0.99 / 300) = 0.030. A failure of the
    // uncertainty claim is one of these alarms (the pattern significant first), so rarer still.
    EXPECT_LE(verdict_alarms / double(trials), 0.030) << binning;
  }
  // distortion_terms: Wald's F for the term opencv4 drops (k3), on a lens whose k3 is 0. Its
  // p-values are uniform to first order: "needed" (p < 0.05) at the rate bounds above.
  Scene lean = scene;
  lean.camera.distortion.k3 = 0.0;
  std::vector<double> p;
  for (const Calibration& c : testing::MonteCarlo(lean, trials, 0.3, options, "VerdictFalseAlarmK3")) {
    p.push_back(Get(JudgeCalibration(c).value(), "distortion_terms").figure);
  }
  std::sort(p.begin(), p.end());
  double d = 0;
  for (int i = 0; i < trials; ++i) d = std::max({d, (i + 1.0) / trials - p[i], p[i] - double(i) / trials});
  const double rate = std::count_if(p.begin(), p.end(), [](double x) { return x < 0.05; }) / double(trials);
  EXPECT_GE(rate, 0.006);
  EXPECT_LE(rate, 0.094);
  EXPECT_LT(d, 0.113);
}

// A lens no parametric model has (calibration_scenes.h, BumpedViews: the synthetic opencv5 lens plus
// a smooth bump of 1.5 px in the top-right corner), 0.3 px noise, 100 views. opencv5 cannot follow
// it: the calibrated model misses by 0.39-0.54 px at the points of a cell beside the bump, 3.3-5 times
// the projection uncertainty there (0.09-0.15 px; 5 seeds): the failure fires in every seed, on the
// image's right side (in the top-right corner, or in the right edge where the model bends towards
// the bump: residual_tests.h's miss is the calibrated model's error, which the bending spreads).
// (Without the bump the same fit fires at most at the significance: the false-alarm test above.
// opencv8 is no answer: on these views its k1, k2, k4 and k5 trade against each other.)
TEST(Verdict, AModelThatMissesBeyondItsUncertaintyFails) {
  Scene scene{SyntheticCamera(), testing::Grid(9, 6, 30), {}};
  const CalibrateOptions options;  // opencv5: the lens's own model, but for the bump
  for (int seed = 0; seed < 5; ++seed) {
    std::mt19937_64 rng = testing::MakeRng("VerdictBump", seed);
    scene.poses = RandomViews(scene.camera, scene.board, 100, 45, 450, 900, rng);
    const std::vector<CalibrationView> views = testing::BumpedViews(scene, 0.3, rng);
    const Verdict verdict = JudgeCalibration(Calibrate(scene.board, 1280, 960, views, options).value()).value();
    const Finding& miss = Get(verdict, "residual_pattern");
    EXPECT_EQ(miss.severity, Severity::kFailure) << seed << "\n" << Describe(verdict);
    EXPECT_TRUE(miss.summary.find("not valid in the top-right corner") != std::string::npos ||
                miss.summary.find("not valid in the right edge") != std::string::npos)
        << miss.summary;
    EXPECT_EQ(verdict.usability(), Usability::kNotUsableYet);
  }
}

// The distribution functions the residual tests use, against closed forms: for d1 = 2,
// P(F > f) = (1 + 2 f / d2)^(-d2 / 2); I_x(a, 1) = x^a and I_x(1, b) = 1 - (1 - x)^b; and
// Kolmogorov's tabulated critical values 1.3581 (5 %) and 1.6276 (1 %), to their 4 digits; chi^2's.
TEST(Statistics, DistributionFunctionsMatchClosedForms) {
  using internal::FDistributionUpperTail;
  using internal::RegularizedIncompleteBeta;
  for (double d2 : {3.0, 10.0, 57.0, 1234.0}) {
    for (double f : {0.01, 0.5, 1.0, 2.7, 9.0}) {
      const double exact = std::pow(1 + 2 * f / d2, -d2 / 2);
      EXPECT_NEAR(FDistributionUpperTail(f, 2, d2), exact, 1e-12 * std::max(1.0, exact)) << f << " " << d2;
    }
  }
  for (double x : {0.001, 0.2, 0.5, 0.93}) {
    for (double a : {0.5, 3.0, 40.0}) {
      EXPECT_NEAR(RegularizedIncompleteBeta(a, 1, x), std::pow(x, a), 1e-12) << a << " " << x;
      EXPECT_NEAR(RegularizedIncompleteBeta(1, a, x), 1 - std::pow(1 - x, a), 1e-12) << a << " " << x;
    }
  }
  // chi^2: k = 2, e^(-x/2); k = 1, 2 (1 - Phi(sqrt x)); the tabulated 99 % points 11.345 (k = 3) and
  // 16.812 (k = 6), to their 5 digits.
  for (double x : {0.3, 2.0, 11.0}) {
    EXPECT_NEAR(internal::ChiSquareUpperTail(x, 2), std::exp(-x / 2), 1e-15) << x;
    EXPECT_NEAR(internal::ChiSquareUpperTail(x, 1), 2 * (1 - internal::NormalCdf(std::sqrt(x))), 1e-14) << x;
  }
  EXPECT_NEAR(internal::ChiSquareUpperTail(11.345, 3), 0.01, 1e-5);
  EXPECT_NEAR(internal::ChiSquareUpperTail(16.812, 6), 0.01, 1e-5);
  EXPECT_NEAR(internal::KolmogorovUpperTail(1.3581), 0.05, 5e-5);
  EXPECT_NEAR(internal::KolmogorovUpperTail(1.6276), 0.01, 5e-5);
  EXPECT_NEAR(internal::NormalCdf(1.959963984540054), 0.975, 1e-15);
}

// Issue 32: "undetermined" is a Status kind, not a message prefix that callers match. Six views
// parallel to the image plane leave the focal length undetermined: the error's kind is
// kUndetermined (the CLI's exit 4, Python's UndeterminedError); before, it was kInvalidInput and
// only its first words said so. A bad option stays kInvalidInput.
TEST(JudgedCalibration, UndeterminedIsAKindOfError) {
  const PlanarTarget board = testing::Grid(9, 6, 30);
  std::mt19937_64 rng = testing::MakeRng("VerdictParallel");
  const std::vector<CalibrationView> views = testing::FrontoParallelViews(0, rng);
  CalibrateOptions o;
  o.model = CameraModel::kPinhole;
  o.pixel_sigma_px = 0.2;
  const StatusOr<Calibration> c = Calibrate(board, 1280, 960, views, o);
  ASSERT_FALSE(c.ok());  // S singular in fx, fy in correlation form (calibrate.h): an error, not a verdict
  EXPECT_EQ(c.status().kind(), StatusKind::kUndetermined) << c.status().message();
  EXPECT_EQ(c.status().message().rfind(kUndeterminedViews, 0), 0u) << c.status().message();
  o.max_iterations = 0;
  EXPECT_EQ(Calibrate(board, 1280, 960, views, o).status().kind(), StatusKind::kInvalidInput);
}

// Calibrate-then-judge is one library call, the one the CLI and Python make: the same numbers as
// Calibrate followed by JudgeWithCrossValidation (exactly: one thread, the same inputs), and without
// the halves when asked.
TEST(JudgedCalibration, CalibrateAndJudgeIsCalibrateThenTheVerdictWithHalves) {
  const PlanarTarget chess = testing::Grid(9, 6, 25);
  const std::vector<CalibrationView> real = ImageViews("opencv-chessboard-9x6-left", chess);
  const JudgedCalibration judged = CalibrateAndJudge(chess, 640, 480, real).value();
  const Calibration c = Calibrate(chess, 640, 480, real).value();
  const Verdict v = JudgeWithCrossValidation(chess, real, {}, c).value();
  EXPECT_EQ(judged.calibration.camera.Parameters(), c.camera.Parameters());
  EXPECT_EQ(judged.verdict.headline, v.headline);
  ASSERT_EQ(judged.verdict.findings.size(), v.findings.size());
  EXPECT_EQ(judged.verdict.findings.back().check, VerdictCheck::kCrossValidation);
  VerdictOptions no_halves;
  no_halves.skip_cross_validation = true;
  const JudgedCalibration alone = CalibrateAndJudge(chess, 640, 480, real, {}, no_halves).value();
  EXPECT_EQ(alone.verdict.findings.size(), v.findings.size() - 1);
  for (const Finding& f : alone.verdict.findings) EXPECT_NE(f.check, VerdictCheck::kCrossValidation);
  VerdictOptions bad;
  bad.significance = 2;  // checked before the solve
  EXPECT_EQ(CalibrateAndJudge(chess, 640, 480, real, {}, bad).status().kind(), StatusKind::kInvalidInput);
}

// "May this calibration be written" is one rule: not when the parameters are not determined (a
// failure of determined_parameters, not a warning), with one message for the CLI and Python.
TEST(JudgedCalibration, NoCameraFileWhereTheParametersAreNotDetermined) {
  Verdict v;
  Finding f;
  f.check = VerdictCheck::kDeterminedParameters;
  f.severity = Severity::kWarning;
  f.summary = "fx sigma 2 % of its value";
  f.action = "tilt the board";
  v.findings = {f};
  EXPECT_TRUE(CameraFileAllowed(v).ok());
  v.findings[0].severity = Severity::kFailure;
  const Status refused = CameraFileAllowed(v);
  EXPECT_EQ(refused.kind(), StatusKind::kUndetermined);
  EXPECT_EQ(refused.message(), "fx sigma 2 % of its value (no camera file written): tilt the board");
  v.findings[0].check = VerdictCheck::kCoverage;  // another check's failure does not refuse the file
  EXPECT_TRUE(CameraFileAllowed(v).ok());
}

}  // namespace
}  // namespace p4pcal
