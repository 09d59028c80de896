// SPDX-License-Identifier: Apache-2.0
// The calibration report's figures (calibration_figures.h).
#include "formats/calibration_figures.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include "p4pcal/analysis/verdict.h"
#include "p4pcal/base/camera.h"
#include "p4pcal/base/io.h"
#include "p4pcal/calibration/calibrate.h"
#include "p4pcal/calibration/residual_tests.h"
#include "formats/svg_plot.h"

namespace p4pcal::internal {

namespace {

std::string N(double v, int digits = 3) { return FormatNumber(v, digits); }

std::string ViewName(const CalibratedView& v) { return v.name.substr(v.name.find_last_of('/') + 1); }

double LargestResidual(const Calibration& c) {
  double largest = 0;
  for (const CalibratedView& v : c.views) {
    for (const Eigen::Vector2d& r : v.residuals_px) {
      if (r.allFinite()) largest = std::max(largest, r.norm());
    }
  }
  return largest;
}

// The residual vectors of `views` (indices) drawn into `figure`: magnified `gain` times, coloured
// by length on [0, top] px.
void DrawResiduals(const Calibration& c, const std::vector<size_t>& views, double gain, double top, SvgFigure* figure) {
  for (size_t v : views) {
    const CalibratedView& view = c.views[v];
    for (size_t i = 0; i < view.residuals_px.size(); ++i) {
      const Eigen::Vector2d& r = view.residuals_px[i];
      const Eigen::Vector2d& p = view.points_px[i];
      if (!r.allFinite() || !p.allFinite()) continue;
      figure->Line(p(0), p(1), p(0) + gain * r(0), p(1) + gain * r(1), ColourMap(r.norm() / top), 1.2);
      figure->Dot(p(0), p(1), 1.0, "#333");
    }
  }
}

// Magnification: the largest residual drawn as 5 % of the image's larger side; the scale arrow a
// round length near half the largest residual.
struct Magnification {
  double gain, arrow_px;
};

Magnification Magnify(const Calibration& c) {
  const double largest = std::max(LargestResidual(c), 1e-12);
  return {0.05 * std::max(c.camera.width_px, c.camera.height_px) / largest, RoundDown125(largest / 2)};
}

std::vector<size_t> UsedViews(const Calibration& c) {
  std::vector<size_t> used;
  for (size_t v = 0; v < c.views.size(); ++v) {
    if (c.views[v].used) used.push_back(v);
  }
  return used;
}

}  // namespace

std::string ResidualsFigure(const Calibration& c) {
  const Magnification m = Magnify(c);
  const double top = RoundDown125(LargestResidual(c)) * 2;
  SvgFigure figure = ImageFigure(c.camera.width_px, c.camera.height_px,
                                 "Residuals (projection - observation), all views, drawn " + N(m.gain) + " times longer");
  DrawResiduals(c, UsedViews(c), m.gain, top, &figure);
  figure.Axes("x (px)", "y (px)");
  figure.Colourbar(0, top, false, "residual length (px)");
  figure.ScaleArrow(0.03 * c.camera.width_px, 0.96 * c.camera.height_px, (figure.X(m.gain * m.arrow_px) - figure.X(0)),
                    N(m.arrow_px) + " px");
  return figure.Finish();
}

std::string WorstViewsFigure(const Calibration& c) {
  std::vector<size_t> views = UsedViews(c);
  std::sort(views.begin(), views.end(), [&](size_t a, size_t b) { return c.views[a].rms_px > c.views[b].rms_px; });
  if (views.size() > 4) views.resize(4);
  const Magnification m = Magnify(c);
  const double top = RoundDown125(LargestResidual(c)) * 2;
  std::vector<std::string> panels;
  for (size_t v : views) {
    SvgFigure figure = ImageFigure(c.camera.width_px, c.camera.height_px,
                                   ViewName(c.views[v]) + ": RMS " + N(c.views[v].rms_px) + " px (x" + N(m.gain) + ")", 300);
    DrawResiduals(c, {v}, m.gain, top, &figure);
    figure.Axes("x (px)", "y (px)");
    figure.Colourbar(0, top, false, "px");
    figure.ScaleArrow(0.03 * c.camera.width_px, 0.94 * c.camera.height_px, (figure.X(m.gain * m.arrow_px) - figure.X(0)),
                      N(m.arrow_px) + " px");
    panels.push_back(figure.Finish());
  }
  return ComposePanels(panels, 2);
}

std::string HistogramFigure(const Calibration& c) {
  std::vector<double> values;
  for (const CalibratedView& v : c.views) {
    for (const Eigen::Vector2d& r : v.residuals_px) {
      if (r.allFinite()) values.insert(values.end(), {r(0), r(1)});
    }
  }
  const double sigma = std::max(c.sigma_px, 1e-12), range = 4 * sigma;
  const int bins = 40;
  std::vector<int> counts(bins, 0);
  for (double x : values) {
    const int b = static_cast<int>(std::floor((x + range) / (2 * range) * bins));
    if (b >= 0 && b < bins) ++counts[b];
  }
  const double bin_width = 2 * range / bins;
  const double peak = values.size() * bin_width / (std::sqrt(2 * M_PI) * sigma);
  const double top = std::max<double>(peak, *std::max_element(counts.begin(), counts.end())) * 1.1;
  SvgFigure figure(560, 280, "Residuals x and y, " + std::to_string(values.size()) + " values, against N(0, " + N(sigma) + " px)");
  figure.SetRange(-range, range, 0, top, false);
  for (int b = 0; b < bins; ++b) {
    figure.Rect(-range + b * bin_width + 0.05 * bin_width, 0, -range + (b + 0.95) * bin_width, counts[b], "#9ecae1");
  }
  std::vector<Eigen::Vector2d> curve;
  for (int k = 0; k <= 200; ++k) {
    const double x = -range + 2 * range * k / 200;
    curve.emplace_back(x, peak * std::exp(-0.5 * x * x / (sigma * sigma)));
  }
  figure.Polyline(curve, "#d62728");
  figure.Axes("residual (px)", "count per bin of " + N(bin_width) + " px");
  figure.Legend({{{"#9ecae1", "residuals (x and y)", "box"}}, {{"#d62728", "N(0, sigma) expected", "line"}}});
  return figure.Finish();
}

std::string CoverageFigure(const Calibration& c) {
  constexpr int kCols = kCoverageCols, kRows = kCoverageRows;  // the coverage check's cells
  std::vector<int> counts(kCols * kRows, 0);
  int most = 1;
  for (size_t v : UsedViews(c)) {
    for (const Eigen::Vector2d& p : c.views[v].points_px) {
      if (!p.allFinite()) continue;
      most = std::max(most, ++counts[ImageCell(p, c.camera.width_px, c.camera.height_px, kCols, kRows)]);
    }
  }
  SvgFigure figure = ImageFigure(c.camera.width_px, c.camera.height_px,
                                 "Where the points fell: observations per cell (" + std::to_string(kCols) + " x " +
                                     std::to_string(kRows) + "), white: none");
  const double cw = static_cast<double>(c.camera.width_px) / kCols, ch = static_cast<double>(c.camera.height_px) / kRows;
  for (int i = 0; i < kCols * kRows; ++i) {
    const double x = (i % kCols) * cw - 0.5, y = (i / kCols) * ch - 0.5;
    figure.Rect(x, y, x + cw, y + ch, counts[i] == 0 ? "#ffffff" : ColourMap(static_cast<double>(counts[i]) / most));
  }
  for (size_t v : UsedViews(c)) {
    for (const Eigen::Vector2d& p : c.views[v].points_px) {
      if (p.allFinite()) figure.Dot(p(0), p(1), 0.8, "#222");
    }
  }
  figure.Axes("x (px)", "y (px)");
  figure.Colourbar(0, most, false, "observations per cell");
  return figure.Finish();
}

std::string UncertaintyFigure(const Calibration& c, const ProjectionUncertainty& u) {
  const auto [lo, hi] = u.Range();
  const std::string where = std::isfinite(u.range_mm) ? "at " + N(u.range_mm, 4) + " mm" : "at infinity";
  SvgFigure figure = ImageFigure(c.camera.width_px, c.camera.height_px,
                                 "Projection uncertainty " + where + " (px, worst direction): " + N(lo) + " .. " + N(hi) + " px");
  const double log_lo = std::log10(std::max(lo, 1e-6)), log_hi = std::log10(std::max(hi, lo * 1.001 + 1e-9));
  const double cw = static_cast<double>(c.camera.width_px) / u.cols, ch = static_cast<double>(c.camera.height_px) / u.rows;
  for (size_t i = 0; i < u.sigma_px.size(); ++i) {
    const double v = u.sigma_px[i];
    const double t = v > 0 ? (std::log10(v) - log_lo) / (log_hi - log_lo) : NAN;
    figure.Rect(u.pixels_px[i](0) - cw / 2, u.pixels_px[i](1) - ch / 2, u.pixels_px[i](0) + cw / 2,
                u.pixels_px[i](1) + ch / 2, ColourMap(t));
  }
  for (double decade = 1e-4; decade < 1e4; decade *= 10) {
    for (double m : {1.0, 2.0, 5.0}) {
      if (m * decade > lo && m * decade < hi) figure.Contour(u.pixels_px, u.sigma_px, u.cols, u.rows, m * decade, N(m * decade, 2) + " px");
    }
  }
  for (size_t v : UsedViews(c)) {
    for (const Eigen::Vector2d& p : c.views[v].points_px) {
      if (p.allFinite()) figure.Dot(p(0), p(1), 0.8, "#ff4d4d");
    }
  }
  figure.Axes("x (px)", "y (px)");
  figure.Colourbar(std::pow(10.0, log_lo), std::pow(10.0, log_hi), true, "projection uncertainty (px)");
  figure.Legend({{{"#ff4d4d", "observations", "dot"}}, {{"#ffffff", "contours (px)", "line"}}});
  return figure.Finish();
}

std::string ResidualPatternFigure(const Calibration& c) {
  // The residual-pattern test's cells (residual_tests.h): the mean residual of each, pooled over
  // the views, from its centre; the magnification makes the largest mean 40 % of a cell.
  constexpr int kCols = kResidualCellCols, kRows = kResidualCellRows;
  std::vector<Eigen::Vector2d> sum(kCols * kRows, Eigen::Vector2d::Zero());
  std::vector<int> count(kCols * kRows, 0);
  for (size_t v : UsedViews(c)) {
    for (size_t i = 0; i < c.views[v].points_px.size(); ++i) {
      const Eigen::Vector2d& p = c.views[v].points_px[i];
      const Eigen::Vector2d& r = c.views[v].residuals_px[i];
      if (!p.allFinite() || !r.allFinite()) continue;
      const int cell = ImageCell(p, c.camera.width_px, c.camera.height_px, kCols, kRows);
      sum[cell] += r;
      ++count[cell];
    }
  }
  double largest = 1e-12;
  for (int k = 0; k < kCols * kRows; ++k) {
    if (count[k] > 0) largest = std::max(largest, (sum[k] / count[k]).norm());
  }
  const double cw = static_cast<double>(c.camera.width_px) / kCols, ch = static_cast<double>(c.camera.height_px) / kRows;
  const double gain = 0.4 * std::min(cw, ch) / largest, top = RoundDown125(largest) * 2;
  const ResidualStructureTest& t = c.residual_tests.image_cells;
  SvgFigure figure = ImageFigure(c.camera.width_px, c.camera.height_px,
                                 "Mean residual per cell (" + std::to_string(kCols) + " x " + std::to_string(kRows) + "), " +
                                     N(gain) + "x longer; z: fitted offset / its sigma; F " + N(t.f_statistic) + ", p " +
                                     N(t.p_value, 2));
  for (int k = 0; k < kCols * kRows; ++k) {
    const double x = (k % kCols + 0.5) * cw - 0.5, y = (k / kCols + 0.5) * ch - 0.5;
    figure.Rect(x - cw / 2, y - ch / 2, x + cw / 2, y + ch / 2, count[k] == 0 ? "#f0f0f0" : "#ffffff");
    if (count[k] == 0) continue;
    const Eigen::Vector2d m = sum[k] / count[k];
    figure.Line(x, y, x + gain * m(0), y + gain * m(1), ColourMap(m.norm() / top), 2.0);
    figure.Dot(x, y, 2.0, "#333");
    if (static_cast<size_t>(k) < t.bin_offset_px.size() && t.bin_offset_sigma_px[k] > 0) {
      figure.Text(x, y + 0.4 * ch, "z " + N(t.bin_offset_px[k] / t.bin_offset_sigma_px[k], 2), "middle", 9);
    }
  }
  figure.Axes("x (px)", "y (px)");
  figure.Colourbar(0, top, false, "mean residual (px)");
  const double arrow = RoundDown125(largest / 2);
  figure.ScaleArrow(0.03 * c.camera.width_px, 0.96 * c.camera.height_px, figure.X(gain * arrow) - figure.X(0), N(arrow) + " px");
  return figure.Finish();
}

namespace {

// A colour of hue `angle` (rad; 0 red, 2 pi / 3 green, 4 pi / 3 blue), saturated.
std::string HueColour(double angle) {
  const double h = std::fmod(angle / (2 * M_PI) + 1.0, 1.0) * 6.0;
  const double x = 1.0 - std::abs(std::fmod(h, 2.0) - 1.0);
  const double rgb[6][3] = {{1, x, 0}, {x, 1, 0}, {0, 1, x}, {0, x, 1}, {x, 0, 1}, {1, 0, x}};
  const double* c = rgb[std::min(5, static_cast<int>(h))];
  char hex[8];
  std::snprintf(hex, sizeof(hex), "#%02x%02x%02x", static_cast<int>(40 + 190 * c[0]), static_cast<int>(40 + 190 * c[1]),
                static_cast<int>(40 + 190 * c[2]));
  return hex;
}

}  // namespace

std::string ResidualDirectionFigure(const Calibration& c) {
  // Schoeps et al. (CVPR 2020): each observation coloured by the direction of its residual.
  // Noise gives neighbours unrelated colours; a model error paints regions of one colour.
  SvgFigure figure = ImageFigure(c.camera.width_px, c.camera.height_px,
                                 "Residual directions: random where the model fits, one colour per region where not");
  for (size_t v : UsedViews(c)) {
    for (size_t i = 0; i < c.views[v].points_px.size(); ++i) {
      const Eigen::Vector2d& p = c.views[v].points_px[i];
      const Eigen::Vector2d& r = c.views[v].residuals_px[i];
      if (p.allFinite() && r.allFinite() && r.norm() > 0) figure.Dot(p(0), p(1), 2.5, HueColour(std::atan2(r(1), r(0))));
    }
  }
  figure.Axes("x (px)", "y (px)");
  figure.Legend({{{HueColour(0), "residual to the right (+x)", "dot"}},
                 {{HueColour(M_PI / 2), "down (+y)", "dot"}},
                 {{HueColour(M_PI), "left", "dot"}},
                 {{HueColour(-M_PI / 2), "up", "dot"}}});
  return figure.Finish();
}

namespace {

// Where the lens's base projection puts the ray through `pixel`: the pinhole's, or for a fisheye
// the equidistant r = f theta (kb4 is r = f theta_d; the double sphere is near it), whose
// difference from the pinhole grows without bound towards 90 deg. NaN outside the model.
Eigen::Vector2d BasePixel(const Intrinsics& camera, const Eigen::Vector2d& pixel) {
  const StatusOr<Eigen::Vector3d> ray = BearingFromPixel(camera, pixel);
  if (!ray.ok()) return Eigen::Vector2d::Constant(NAN);
  const Eigen::Vector3d& b = *ray;
  Eigen::Vector2d m(b(0) / b(2), b(1) / b(2));  // the pinhole's
  if (camera.lens != LensModel::kBrownConrady) {
    const double r = b.head<2>().norm();
    m = r > 0 ? Eigen::Vector2d(b.head<2>() / r * std::atan2(r, b(2))) : Eigen::Vector2d::Zero();
  } else if (!(b(2) > 0)) {
    return Eigen::Vector2d::Constant(NAN);
  }
  return Eigen::Vector2d(camera.fx_px * m(0) + camera.cx_px, camera.fy_px * m(1) + camera.cy_px);
}

}  // namespace

std::string DistortionFigure(const Calibration& c) {
  constexpr int kCols = 48, kRows = 36;
  std::vector<Eigen::Vector2d> pixels;
  std::vector<double> moved;
  double top = 0;
  for (int r = 0; r < kRows; ++r) {
    for (int col = 0; col < kCols; ++col) {
      const Eigen::Vector2d p((col + 0.5) * c.camera.width_px / kCols - 0.5, (r + 0.5) * c.camera.height_px / kRows - 0.5);
      const double d = (p - BasePixel(c.camera, p)).norm();
      pixels.push_back(p);
      moved.push_back(d);
      if (std::isfinite(d)) top = std::max(top, d);
    }
  }
  const bool fisheye = c.camera.lens != LensModel::kBrownConrady;
  SvgFigure figure = ImageFigure(c.camera.width_px, c.camera.height_px,
                                 fisheye ? "Lens distortion: displacement from the equidistant r = f theta (px, log scale)"
                                         : "Lens distortion: how far the model moves each pixel from the pinhole projection (px)");
  const double cw = static_cast<double>(c.camera.width_px) / kCols, ch = static_cast<double>(c.camera.height_px) / kRows;
  // A fisheye's difference spans decades: a log scale from 1e-4 of the largest (at least 0.01 px),
  // clipped there; a pinhole lens's a linear one.
  const std::vector<double> ticks = NiceTicks(0, std::max(top, 1e-9), 5);
  const double high = fisheye ? std::max(top, 0.1) : std::max(top, ticks.back());
  const double low = std::max(high * 1e-4, 0.01);
  for (size_t i = 0; i < pixels.size(); ++i) {
    const double t = fisheye ? (std::log10(std::max(moved[i], low)) - std::log10(low)) / (std::log10(high) - std::log10(low))
                             : moved[i] / high;
    figure.Rect(pixels[i](0) - cw / 2, pixels[i](1) - ch / 2, pixels[i](0) + cw / 2, pixels[i](1) + ch / 2,
                ColourMap(std::isfinite(moved[i]) ? t : NAN));
  }
  if (fisheye) {
    for (double decade = 0.01; decade < high; decade *= 10) {  // decades only: 1-2-5 labels stack at the centre
      if (decade > low) figure.Contour(pixels, moved, kCols, kRows, decade, N(decade, 2) + " px");
    }
  } else {
    for (size_t k = 1; k + 1 < ticks.size(); ++k) {
      figure.Contour(pixels, moved, kCols, kRows, ticks[k], TickLabel(ticks[k], ticks[1] - ticks[0]) + " px");
    }
  }
  figure.Axes("x (px)", "y (px)");
  figure.Colourbar(fisheye ? low : 0, high, fisheye, "displacement (px)");
  return figure.Finish();
}

std::string ViewRmsFigure(const Calibration& c, double flag_factor) {
  std::vector<double> rms;
  for (size_t v : UsedViews(c)) rms.push_back(c.views[v].rms_px);
  std::vector<double> sorted = rms;
  std::sort(sorted.begin(), sorted.end());
  const double median = sorted.empty() ? 0 : sorted[sorted.size() / 2];
  const double top = std::max(sorted.empty() ? 1e-9 : sorted.back(), flag_factor * median) * 1.1;
  const double n = static_cast<double>(c.views.size());
  SvgFigure figure(560, std::max(120.0, 16 * n), "RMS reprojection error per view (px); views above " + N(flag_factor) +
                                                     "x the median marked");
  figure.SetRange(0, top, 0, n, true);
  for (size_t v = 0; v < c.views.size(); ++v) {
    const CalibratedView& view = c.views[v];
    const bool flagged = view.used && view.rms_px > flag_factor * median;
    if (view.used) figure.Rect(0, v + 0.15, view.rms_px, v + 0.85, flagged ? "#d62728" : "#4c78a8");
    figure.Text(top * 0.01, v + 0.7, ViewName(view) + (view.used ? "" : " (not used)"), "start", 10);
  }
  figure.Line(median, 0, median, n, "#222", 1.5);
  figure.Line(flag_factor * median, 0, flag_factor * median, n, "#d62728", 1);
  figure.Axes("RMS (px)", "view", false);
  figure.Legend({{{"#4c78a8", "view RMS", "box"}}, {{"#d62728", "view RMS above the threshold", "box"}},
                 {{"#222", "median " + N(median) + " px", "line"}},
                 {{"#d62728", "threshold " + N(flag_factor) + "x median = " + N(flag_factor * median) + " px", "line"}}});
  return figure.Finish();
}

}  // namespace p4pcal::internal
