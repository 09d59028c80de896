// SPDX-License-Identifier: Apache-2.0
// The splined model on the real sets in data/ (issue 31, section 4): a grid that fits the data, the
// verdict's actions that lead to it, and no grid recommended that the views cannot determine.
#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "p4pcal/analysis/verdict.h"
#include "p4pcal/calibration/calibrate.h"
#include "p4pcal/calibration/residual_tests.h"
#include "calibration_scenes.h"
#include "verdict_helpers.h"

namespace p4pcal {
namespace {

using testing::Describe;
using testing::Get;

const std::string kFisheyeSet = std::string(P4PCAL_SOURCE_DIR) + "/data/fisheye-chessboard-9x6-left";

Calibration CalibrateSplined(const PlanarTarget& board, int width_px, int height_px, const std::vector<CalibrationView>& views,
                             const std::string& grid, CameraModel start) {
  CalibrateOptions o;
  o.model = CameraModel::kSplined;
  o.spline_start = start;
  if (!grid.empty()) o.splined = SplinedModel::Parse(grid).value();
  const StatusOr<Calibration> c = Calibrate(board, width_px, height_px, views, o);
  EXPECT_TRUE(c.ok()) << c.status().message();
  return c.value();
}

// The residual_pattern test's per-cell miss is the largest over the cell's points of the fitted
// offsets' part the model cannot take up, a_i^T delta (residual_tests.cc), whose squares sum over the
// points to at most dSSR <= SSR (the hat matrix of a regularised fit has eigenvalues in [0, 1), so
// (I - H)^2 <= I - H). Every point has relative sigma 1 here, so in px: offset_b^2 <= sum |r_i|^2.
// Before, the offsets delta themselves were reported: 440 px in a cell of the fisheye set's 12 x 12
// spline, beside residuals of 0.16 px RMS (SSR 40 px^2).
void ExpectMissesWithinTheResiduals(const Calibration& c) {
  const ResidualStructureTest& t = c.residual_tests.image_cells;
  double ssr_px = 0;
  for (const CalibratedView& v : c.views) {
    for (const Eigen::Vector2d& r : v.residuals_px) {
      if (r.allFinite()) ssr_px += r.squaredNorm();
    }
  }
  for (size_t b = 0; b < t.bin_offset_px.size(); ++b) {
    if (!std::isfinite(t.bin_offset_px[b])) continue;
    EXPECT_LE(t.bin_offset_px[b] * t.bin_offset_px[b], ssr_px * (1 + 1e-9)) << "cell " << b;
  }
}

// The fisheye set: the default grid on kb4's core (8 x 8 over 186 deg) leaves a pattern (p 2e-6) and
// the verdict names a grid half as fine again (12 x 12, p 3e-9 still), which names 18 x 18: there the
// pattern is gone (p 0.16). Each grid holds at least 4 observations per knot cell
// where the views reach (23 at 18 x 18), so each recommendation is one the views determine.
TEST(SplinedRealSets, FisheyeVerdictLeadsToAGridThatFits) {
  const PlanarTarget board = MakeCheckerboardTarget(9, 6, 24.23).value();
  const std::vector<CalibrationView> views = testing::RealViews(board, kFisheyeSet);
  ASSERT_EQ(views.size(), 29u);
  struct Step {
    std::string action, grid;  // the grid the verdict names, as an option and by mrcal's name
  };
  const std::vector<Step> steps = {
      {"--model splined:3:12:12:186 --spline-start kb4", "LENSMODEL_SPLINED_STEREOGRAPHIC_order=3_Nx=12_Ny=12_fov_x_deg=186"},
      {"--model splined:3:18:18:186 --spline-start kb4", "LENSMODEL_SPLINED_STEREOGRAPHIC_order=3_Nx=18_Ny=18_fov_x_deg=186"}};
  std::string grid;  // the default rule first
  for (const Step& step : steps) {
    const Calibration c = CalibrateSplined(board, 960, 600, views, grid, CameraModel::kKb4);
    ExpectMissesWithinTheResiduals(c);
    const Verdict v = JudgeCalibration(c).value();
    const Finding& pattern = Get(v, "residual_pattern");
    std::printf("%s: %s\n", c.camera.spline->model.Name().c_str(), pattern.summary.c_str());
    EXPECT_NE(pattern.severity, Severity::kOk) << Describe(v);
    EXPECT_NE(pattern.action.find("compare with " + step.action + " and --board-warp"), std::string::npos) << pattern.action;
    grid = step.grid;
  }
  const Calibration fitted = CalibrateSplined(board, 960, 600, views, grid, CameraModel::kKb4);
  ExpectMissesWithinTheResiduals(fitted);
  const Verdict v = JudgeCalibration(fitted).value();
  std::printf("%s: %s\n", grid.c_str(), Get(v, "residual_pattern").summary.c_str());
  EXPECT_EQ(Get(v, "residual_pattern").severity, Severity::kOk) << Describe(v);
  EXPECT_GT(fitted.residual_tests.image_cells.p_value, 0.01);
  EXPECT_EQ(Get(v, "distortion_terms").severity, Severity::kOk) << Describe(v);
  EXPECT_GE(SupportOfGrid(fitted, fitted.camera.spline->model).points_per_cell, kMinPointsPerKnotCell);
}

// The chessboard set: the default grid (7 x 6 over 82 deg on opencv8's core) leaves no pattern
// (p 0.10). A grid of 36 x 32 knots holds 3 observations per knot cell where the views reach: a
// calibration with it warns that its knots fit the noise, and names the first grid two thirds as
// fine (24 x 21, 6 per cell) that the views determine.
TEST(SplinedRealSets, NoGridTheViewsCannotDetermineIsRecommended) {
  const PlanarTarget board = testing::Grid(9, 6, 25);
  const std::vector<CalibrationView> views = testing::RealViews(board);
  ASSERT_EQ(views.size(), 13u);
  const Calibration fits = CalibrateSplined(board, 640, 480, views, "", CameraModel::kOpenCv8);
  ExpectMissesWithinTheResiduals(fits);
  const Verdict fits_verdict = JudgeCalibration(fits).value();
  EXPECT_EQ(Get(fits_verdict, "residual_pattern").severity, Severity::kOk) << Describe(fits_verdict);
  EXPECT_GT(fits.residual_tests.image_cells.p_value, 0.01);

  const SplinedModel fine = SplinedModel::Parse("LENSMODEL_SPLINED_STEREOGRAPHIC_order=3_Nx=36_Ny=32_fov_x_deg=82").value();
  const SplinedGridSupport support = SupportOfGrid(fits, fine);
  std::printf("36 x 32: %.1f observations per knot cell over %d cells\n", support.points_per_cell, support.cells_observed);
  EXPECT_LT(support.points_per_cell, kMinPointsPerKnotCell);
  const Calibration overfit = CalibrateSplined(board, 640, 480, views, fine.Name(), CameraModel::kOpenCv8);
  const Verdict v = JudgeCalibration(overfit).value();
  const Finding& terms = Get(v, "distortion_terms");
  EXPECT_EQ(terms.severity, Severity::kWarning) << Describe(v);
  EXPECT_NE(terms.summary.find("the views do not determine the splined grid's knots"), std::string::npos) << terms.summary;
  EXPECT_NE(terms.action.find("a coarser grid, --model splined:3:24:21:82"), std::string::npos) << terms.action;
}

}  // namespace
}  // namespace p4pcal
