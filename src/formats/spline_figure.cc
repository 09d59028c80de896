// SPDX-License-Identifier: Apache-2.0
// A splined lens's correction and where observations constrain its knots (calibration_figures.h),
// after mrcal-show-splined-model-correction.
#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include "p4pcal/base/camera.h"
#include "p4pcal/base/io.h"
#include "p4pcal/calibration/calibrate.h"
#include "formats/calibration_figures.h"
#include "formats/svg_plot.h"

namespace p4pcal::internal {

std::string SplineCorrectionFigure(const Calibration& c) {
  const Intrinsics& k = c.camera;
  const SplinedModel& grid = k.spline->model;
  const CameraProjection projection(k);
  constexpr int kCols = 48, kRows = 36;
  std::vector<Eigen::Vector2d> pixels;
  std::vector<double> correction;  // |f Delta u| (px): the pixel against the stereographic base f u + c
  double top = 0;
  for (int r = 0; r < kRows; ++r) {
    for (int col = 0; col < kCols; ++col) {
      const Eigen::Vector2d p((col + 0.5) * k.width_px / kCols - 0.5, (r + 0.5) * k.height_px / kRows - 0.5);
      const StatusOr<Eigen::Vector3d> b = projection.Bearing(p);
      SplinedPatch<double> patch;  // its stereographic u (splined_model.h)
      double d = NAN;
      if (b.ok() && SplinedPatchOf(grid, *b, &patch)) {
        d = (p - Eigen::Vector2d(k.fx_px * patch.ux + k.cx_px, k.fy_px * patch.uy + k.cy_px)).norm();
        top = std::max(top, d);
      }
      pixels.push_back(p);
      correction.push_back(d);
    }
  }
  SvgFigure figure = ImageFigure(k.width_px, k.height_px,
                                 "Splined correction |f du| (px); knots filled where observations constrain them");
  const double high = std::max(NiceTicks(0, std::max(top, 1e-9), 5).back(), 1e-9);
  const double cw = static_cast<double>(k.width_px) / kCols, ch = static_cast<double>(k.height_px) / kRows;
  for (size_t i = 0; i < pixels.size(); ++i) {
    figure.Rect(pixels[i](0) - cw / 2, pixels[i](1) - ch / 2, pixels[i](0) + cw / 2, pixels[i](1) + ch / 2,
                ColourMap(correction[i] / high));
  }
  const SplinedGridSupport support = SupportOfGrid(c, grid);
  const double s = grid.KnotsPerU();
  int constrained = 0, shown = 0;
  for (int row = 0; row < grid.ny; ++row) {
    for (int col = 0; col < grid.nx; ++col) {
      // Where the knot sits on the stereographic base f u + c (a regular grid, as mrcal draws it).
      const Eigen::Vector2d px(k.fx_px * (col - (grid.nx - 1) / 2.0) / s + k.cx_px, k.fy_px * (row - (grid.ny - 1) / 2.0) / s + k.cy_px);
      if (px(0) < -0.5 || px(1) < -0.5 || px(0) > k.width_px - 0.5 || px(1) > k.height_px - 0.5) continue;
      const bool held = support.knot_points[static_cast<size_t>(row) * grid.nx + col] > 0;
      figure.Dot(px(0), px(1), 3.5, "#000000");
      figure.Dot(px(0), px(1), 2.5, held ? "#000000" : "#ffffff");
      constrained += held ? 1 : 0;
      ++shown;
    }
  }
  figure.Axes("x (px)", "y (px)");
  figure.Colourbar(0, high, false, "correction (px)");
  figure.Legend({{{"#000000", "knot with observations (" + std::to_string(constrained) + ")", "dot"}},
                 {{"#ffffff", "knot without (" + std::to_string(shown - constrained) + ")", "dot"}},
                 {{"#cccccc", "no unprojection (a fold, or beyond the knots)", "box"}}});
  return figure.Finish();
}

}  // namespace p4pcal::internal
