// SPDX-License-Identifier: Apache-2.0
// The splined model as a model p4pcal fits (issue 31, section 1): on a lens no parametric model has,
// its uncertainty against Monte Carlo, its files.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <random>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <Eigen/Eigenvalues>

#include "p4pcal/analysis/projection_diff.h"
#include "p4pcal/analysis/verdict.h"
#include "p4pcal/base/camera.h"
#include "p4pcal/calibration/calibrate.h"
#include "p4pcal/formats/camera_file.h"
#include "calibration_scenes.h"
#include "test_scenes.h"
#include "verdict_helpers.h"

namespace p4pcal {
namespace {

using testing::NoisyViews;
using testing::RandomViews;
using testing::Scene;
using testing::SyntheticCamera;

using testing::Describe;
using testing::Get;

// Where opencv8 (with the warp) leaves the bump's pattern, the splined model fits: its residual
// pattern passes, its pixel sigma is the noise's, and the default grid
// is the documented rule (1280 px: 7 intervals, 10 knots across; 960 px of the same spacing: 8 down).
TEST(SplinedCalibrate, FitsTheLensNoParametricModelHas) {
  Scene scene{SyntheticCamera(), testing::Grid(9, 6, 30), {}};
  std::mt19937_64 rng = testing::MakeRng("SplinedBump");
  scene.poses = RandomViews(scene.camera, scene.board, 100, 45, 450, 900, rng);
  const std::vector<CalibrationView> views = testing::BumpedViews(scene, 0.3, rng);
  CalibrateOptions lean;
  lean.model = CameraModel::kOpenCv8;
  lean.board_warp = true;
  const Calibration rigid = Calibrate(scene.board, 1280, 960, views, lean).value();
  const Verdict rigid_verdict = JudgeCalibration(rigid).value();
  // The new failure fires: opencv8 misses by 0.44 px in the top-right corner, 3.4 times its 0.13 px
  // uncertainty there (residual_tests.h's miss: the calibrated model's error at the observations).
  ASSERT_EQ(Get(rigid_verdict, "residual_pattern").severity, Severity::kFailure) << Describe(rigid_verdict);
  // The action names p4pcal's own model with the grid it would use.
  EXPECT_NE(Get(rigid_verdict, "residual_pattern").action.find("--model splined:3:10:"), std::string::npos)
      << Get(rigid_verdict, "residual_pattern").action;

  CalibrateOptions splined = lean;
  splined.model = CameraModel::kSplined;
  const Calibration c = Calibrate(scene.board, 1280, 960, views, splined).value();
  ASSERT_TRUE(c.camera.spline);
  EXPECT_EQ(c.camera.spline->model.order, 3);
  EXPECT_EQ(c.camera.spline->model.nx, 10);
  std::printf("grid %s, RMS %.4f px (opencv8 %.4f), regularisation %.2g of the cost, P %d\n",
              c.camera.spline->model.Name().c_str(), c.rms_px, rigid.rms_px, c.regularization_share, c.n_parameters);
  const Verdict verdict = JudgeCalibration(c).value();
  std::printf("splined: %s\nopencv8: %s\n", Get(verdict, "residual_pattern").summary.c_str(),
              Get(rigid_verdict, "residual_pattern").summary.c_str());
  EXPECT_EQ(Get(verdict, "residual_pattern").severity, Severity::kOk) << Describe(verdict);
  // The pixel sigma the residuals estimate is the noise's, 0.3 px: its relative standard error from
  // 2N - P = 10000 degrees of freedom is 1 / sqrt(2 (2N - P)) = 0.7 %; 3 % is four of them.
  EXPECT_NEAR(c.sigma_px, 0.3, 0.03 * 0.3);
  // The regularisation is a small share of the cost (mrcal aims at 0.5 %).
  EXPECT_LT(c.regularization_share, 0.01);
}

// On a lens opencv8 represents (SyntheticCamera's opencv5 lens, 100 views, 0.3 px noise) the splined
// model agrees with opencv8 within their uncertainties (issue 31): p4pcal diff (mrcal's, a rotation
// fitted) finds 95 % of the image within 3 sigma of the two calibrations' joint uncertainty on
// every map. Both are fitted to the same points, so the difference's true spread is below the joint
// sigma (their errors are correlated): a lenient comparison, failed by a spline that bends where the
// data do not ask it to (or by a lean start the knots misrepresent).
TEST(SplinedCalibrate, AgreesWithOpencv8WhereOpencv8Fits) {
  Scene scene{SyntheticCamera(), testing::Grid(9, 6, 30), {}};
  std::mt19937_64 rng = testing::MakeRng("SplinedOnOpencv8");
  scene.poses = RandomViews(scene.camera, scene.board, 100, 45, 450, 900, rng);
  const std::vector<CalibrationView> views = NoisyViews(scene, 0.3, rng);
  CalibrateOptions options;
  options.model = CameraModel::kOpenCv8;
  const Calibration lean = Calibrate(scene.board, 1280, 960, views, options).value();
  options.model = CameraModel::kSplined;
  const Calibration splined = Calibrate(scene.board, 1280, 960, views, options).value();
  const Eigen::MatrixXd lean_covariance = lean.ParameterCovariance(), splined_covariance = splined.ParameterCovariance();
  ProjectionDiffOptions diff_options;
  diff_options.range_mm = 700;
  const ProjectionDiff diff = DiffProjections(lean.camera, &lean_covariance, splined.camera, &splined_covariance, diff_options).value();
  std::printf("%s\n", diff.summary.c_str());
  ASSERT_TRUE(diff.with_uncertainty);
  for (const ProjectionDiffMap& map : diff.maps) {
    EXPECT_LE(map.sigmas_p95, 3.0) << map.range_mm << ": " << diff.summary;
    // And no cell beyond 5 sigma: a consistent cell's squared distance is chi^2 with 2 degrees of
    // freedom, P(> 25) = exp(-12.5) = 4e-6, at most 0.3 % over the 768 cells. (Before rim cells whose
    // sensitivity a step of 1e-3 sigma could not evaluate were judged unknown, their rows counted as
    // zero: 4.7e10 sigma there, and weight 1e12 in the rotation's fit, median 3.8 px instead of 0.33.)
    EXPECT_LT(map.max_sigmas, 5.0) << map.range_mm << ": " << diff.summary;
  }
}

// Honest uncertainty, by Monte Carlo over 100 splined calibrations (30 views, 0.3 px, the default
// grid): where the
// observations constrain the knots (predicted < 0.5 px), the spread of the projection of points
// held in the views' frames (calibrate.h) matches the prediction to 20 % (the standard error of a
// standard deviation from 100 samples is 7 %; 20 % is 2.8 of them); where only the regularisation
// holds a knot the prediction is the larger (it counts the regularisation as information, mrcal's
// convention), never the smaller by more than that 20 %; and the mean over the trials is the truth.
TEST(SplinedCalibrate, SplinedUncertaintyMatchesMonteCarlo) {
  Scene scene{SyntheticCamera(), testing::Grid(9, 6, 30), {}};
  std::mt19937_64 rng = testing::MakeRng("SplinedMonteCarloViews");
  scene.poses = RandomViews(scene.camera, scene.board, 30, 40, 450, 900, rng);
  CalibrateOptions options;
  options.model = CameraModel::kSplined;
  options.uncertainty_grid_cols = 8;
  options.uncertainty_grid_rows = 6;
  options.working_range_mm = 700;
  const int trials = testing::kSanitized ? 10 : 100;
  const std::vector<Calibration> runs = testing::MonteCarlo(scene, trials, 0.3, options, "SplinedMonteCarlo");
  const ProjectionUncertainty& grid0 = runs[0].projection_uncertainty[0];
  const int cells = static_cast<int>(grid0.pixels_px.size());
  std::vector<Eigen::Vector2d> q_mean(cells, Eigen::Vector2d::Zero());
  std::vector<Eigen::Matrix2d> q_square(cells, Eigen::Matrix2d::Zero());
  std::vector<double> predicted(cells, 0.0);
  const std::vector<std::vector<Eigen::Vector3d>> in_views = testing::PointsInViews(scene, grid0.pixels_px, 700.0);
  for (const Calibration& c : runs) {
    for (int cell = 0; cell < cells; ++cell) {
      const Eigen::Vector3d p = testing::MeanOverViews(c, in_views[cell]);
      Eigen::Vector2d q;
      ASSERT_TRUE(PixelFromCamera(c.camera, p, &q));
      q_mean[cell] += q;
      q_square[cell] += q * q.transpose();
      predicted[cell] += c.projection_uncertainty[0].sigma_px[cell] / trials;
    }
  }
  if (testing::kSanitized) return;
  int constrained = 0, unprojectable = 0, loose = 0;
  for (int cell = 0; cell < cells; ++cell) {
    const Eigen::Vector2d m = q_mean[cell] / trials;
    const Eigen::Matrix2d cov = q_square[cell] / trials - m * m.transpose();
    const double spread = std::sqrt(Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d>(cov).eigenvalues()(1));
    std::printf("cell %d: spread %.4f px, predicted %.4f px\n", cell, spread, predicted[cell]);
    if (!std::isfinite(predicted[cell])) {
      ++unprojectable;  // some calibration's spline cannot unproject the cell (beyond the knots the views reach)
    } else if (predicted[cell] < 0.3) {
      ++constrained;
      EXPECT_NEAR(spread, predicted[cell], 0.2 * predicted[cell]) << "cell " << cell;
      // Truth: the held point projects through the true camera at the cell's pixel. The spline
      // recovers it: the mean over the trials (standard error predicted / 10) within half a sigma
      // of one calibration (the regularisation's bias and the spline's approximation of the
      // opencv5 lens included; measured below).
      const double bias = (m - grid0.pixels_px[cell]).norm();
      std::printf("  bias %.4f px (%.2f sigma)\n", bias, bias / predicted[cell]);
      EXPECT_LT(bias, 0.5 * predicted[cell]) << "cell " << cell;
    } else if (predicted[cell] <= 1.0) {
      // At the views' reach the first-order prediction is a linearisation of a spline the data hold
      // loosely (measured: at most 1.2 x smaller than the spread).
      EXPECT_LT(spread, 1.5 * predicted[cell]) << "cell " << cell;
    } else {
      // Beyond 1 px the verdict calls the projection uncertain there (projection_uncertainty); the
      // linearisation no longer holds (measured: the spread up to 2.2 x the prediction in the rim).
      ++loose;
    }
  }
  std::printf("%d of %d cells constrained, %d above 1 px, %d not unprojected in every calibration\n", constrained, cells,
              loose, unprojectable);
  EXPECT_GE(constrained, cells / 3);  // the test checks a third of the image at least (measured: 19 of 48)
  EXPECT_LE(unprojectable, cells / 3);  // the image's rim only (measured: 10-12 of 48, the right column and corners)
}

// The p4pcal camera file holds the grid and the knots and reads back to the same projection; the
// formats that cannot represent the model say so by name.
TEST(SplinedCalibrate, CameraFilesHoldTheKnots) {
  Intrinsics c = SyntheticCamera();
  c.lens = LensModel::kSplined;
  c.distortion = {};
  const SplinedModel m{3, 9, 7, 80};
  std::mt19937_64 rng = testing::MakeRng("SplinedFile");
  std::normal_distribution<double> knot(0.0, 0.01);
  std::vector<double> knots(2 * m.nx * m.ny);
  for (double& k : knots) k = knot(rng);
  c.spline = std::make_shared<const SplineSurface>(SplineSurface{m, knots});
  ASSERT_TRUE(c.Validate().ok()) << c.Validate().message();
  const Intrinsics back = ParseCameraFile(OpenCvCameraYaml(c), "camera.yaml").value();
  ASSERT_EQ(back.lens, LensModel::kSplined);
  ASSERT_TRUE(back.spline);
  EXPECT_EQ(back.spline->model.Name(), m.Name());
  EXPECT_EQ(back.spline->knots, knots);  // 17 digits: the doubles themselves
  EXPECT_NE(RosCameraInfoYaml(c, "cam").status().message().find("has no splined model"), std::string::npos);
  EXPECT_NE(KalibrCamchainYaml(c, "/cam").status().message().find("has no splined model"), std::string::npos);
  EXPECT_NE(BasaltCalibrationJson(c).status().message().find("has no splined model"), std::string::npos);
  // The knots' covariance is written beside the intrinsics' and read back (17 digits), so that diff
  // of two splined files has both uncertainties (a knot's negative variance is named).
  CameraCalibrationInfo info;
  info.model = "splined";
  info.intrinsics_names = {"fx", "fy", "cx", "cy"};
  info.intrinsics_covariance = Eigen::MatrixXd::Zero(4, 4);
  const Eigen::MatrixXd a = Eigen::MatrixXd::Random(knots.size(), knots.size());
  info.knots_covariance = 1e-6 * a * a.transpose();
  const std::string text = OpenCvCameraYaml(c, &info);
  const CameraFile file = ParseCameraFileWithCalibration(text, "camera.yaml").value();
  ASSERT_TRUE(file.calibration);
  EXPECT_LE((file.calibration->knots_covariance - info.knots_covariance).cwiseAbs().maxCoeff(), 1e-15 * info.knots_covariance.cwiseAbs().maxCoeff());
  EXPECT_EQ(file.calibration->ParameterCovariance().rows(), kNumIntrinsicParameters + static_cast<int>(knots.size()));
  CameraCalibrationInfo negative = info;
  negative.knots_covariance(3, 3) = -1;
  EXPECT_NE(ParseCameraFileWithCalibration(OpenCvCameraYaml(c, &negative), "camera.yaml").status().message().find(
                "splined_knots_covariance: negative variance of knot parameter 3"),
            std::string::npos);
  Intrinsics wrong = c;
  wrong.spline = std::make_shared<const SplineSurface>(SplineSurface{m, std::vector<double>(5, 0.0)});
  EXPECT_NE(wrong.Validate().message().find("126 knot values (2 per knot), got 5"), std::string::npos) << wrong.Validate().message();
}

}  // namespace
}  // namespace p4pcal
