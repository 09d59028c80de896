// SPDX-License-Identifier: Apache-2.0
#include "p4pcal/formats/projection_diff_report.h"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <string>
#include <vector>

#include "p4pcal/analysis/projection_diff.h"
#include "p4pcal/base/io.h"
#include "formats/svg_plot.h"

namespace p4pcal {

namespace {

std::string Cell(double v) { return std::isfinite(v) ? FormatNumber(v) : std::string(); }

// A map's values on a grid of at most kMaxFigureCols x kMaxFigureRows cells, each the mean of
// the finite values of the map's cells it covers (NaN where none): a 1000 x 1000 grid's figure is
// drawn at this size (it was a 292 MB SVG); the CSV keeps every cell.
constexpr int kMaxFigureCols = 128, kMaxFigureRows = 96;
struct FigureGrid {
  std::vector<Eigen::Vector2d> pixels;
  std::vector<double> values;
  int cols = 0, rows = 0;
};
FigureGrid Rebin(const ProjectionDiffMap& m, const std::vector<double>& values) {
  const int fx = (m.cols + kMaxFigureCols - 1) / kMaxFigureCols, fy = (m.rows + kMaxFigureRows - 1) / kMaxFigureRows;
  FigureGrid g;
  g.cols = (m.cols + fx - 1) / fx;
  g.rows = (m.rows + fy - 1) / fy;
  for (int r = 0; r < g.rows; ++r) {
    for (int c = 0; c < g.cols; ++c) {
      Eigen::Vector2d centre = Eigen::Vector2d::Zero();
      double sum = 0;
      int cells = 0, finite = 0;
      for (int y = r * fy; y < std::min(m.rows, (r + 1) * fy); ++y) {
        for (int x = c * fx; x < std::min(m.cols, (c + 1) * fx); ++x) {
          centre += m.pixels_px[y * m.cols + x];
          ++cells;
          const double v = values[y * m.cols + x];
          if (std::isfinite(v)) sum += v, ++finite;
        }
      }
      g.pixels.push_back(centre / cells);
      g.values.push_back(finite > 0 ? sum / finite : NAN);
    }
  }
  return g;
}

// One map's panel: `values` (per cell) as colour, labelled contours, and a key for the cells
// where either model has no projection. `log`: a log10 scale from kLogFloor (a difference in px,
// which one corner cell of hundreds of px would otherwise turn the rest of the map one colour),
// contours at 0.1, 0.2, 0.5, 1, 2, 5, ... px; else linear from 0 with round contours.
constexpr double kLogFloor = 0.01;
std::string Panel(const ProjectionDiffMap& m, const std::vector<double>& values, int width_px, int height_px,
                  const std::string& title, const std::string& unit, bool log) {
  internal::SvgFigure figure = internal::ImageFigure(width_px, height_px, title, 560);
  const FigureGrid g = Rebin(m, values);
  double top = 0;
  bool missing = false;
  for (double v : g.values) {
    if (std::isfinite(v)) top = std::max(top, v);
    missing = missing || !std::isfinite(v);
  }
  std::vector<double> levels = internal::NiceTicks(0, top > 0 ? top : 1, 5);
  double low = 0, high = std::max(top > 0 ? top : 1.0, levels.back());
  if (log) {
    low = kLogFloor;
    high = std::max(top, 10 * kLogFloor);
    levels.clear();
    for (double decade = 0.1; decade < high; decade *= 10) {
      for (double k : {1.0, 2.0, 5.0}) {
        if (k * decade < high) levels.push_back(k * decade);
      }
    }
  } else if (levels.size() >= 2) {  // the inner ticks
    levels = std::vector<double>(levels.begin() + 1, levels.end() - 1);
  }
  auto shade = [&](double v) -> double {
    if (!std::isfinite(v)) return NAN;
    if (!log) return v / high;
    return (std::log10(std::clamp(v, low, high)) - std::log10(low)) / (std::log10(high) - std::log10(low));
  };
  const double cw = static_cast<double>(width_px) / g.cols, ch = static_cast<double>(height_px) / g.rows;
  for (size_t i = 0; i < g.values.size(); ++i) {
    const Eigen::Vector2d& p = g.pixels[i];
    figure.Rect(p(0) - cw / 2, p(1) - ch / 2, p(0) + cw / 2, p(1) + ch / 2, internal::ColourMap(shade(g.values[i])));
  }
  for (double level : levels) {
    const double spacing = levels.size() > 1 ? levels[1] - levels[0] : level;
    figure.Contour(g.pixels, g.values, g.cols, g.rows, level, internal::TickLabel(level, log ? level : spacing) + " " + unit);
  }
  figure.Axes("x (px)", "y (px)");
  figure.Colourbar(low, high, log, unit);
  if (missing) figure.Legend({{internal::ColourMap(NAN), "no projection (outside a model's range)", "box"}});
  return figure.Finish();
}

}  // namespace

std::string ProjectionDiffCsv(const ProjectionDiff& diff) {
  std::ostringstream out;
  out << kProjectionDiffCsvHeader << "\n";
  for (const ProjectionDiffMap& m : diff.maps) {
    for (size_t i = 0; i < m.pixels_px.size(); ++i) {
      const Eigen::Vector2d& d = m.difference_px[i];
      out << (std::isfinite(m.range_mm) ? FormatNumber(m.range_mm) : "inf") << ',' << i % m.cols << ',' << i / m.cols
          << ',' << FormatNumber(m.pixels_px[i](0)) << ',' << FormatNumber(m.pixels_px[i](1)) << ',' << Cell(d(0)) << ','
          << Cell(d(1)) << ',' << Cell(d.norm()) << ',' << Cell(m.sigma_px[i]) << ',' << Cell(m.sigmas[i]) << "\n";
    }
  }
  return out.str();
}

std::string ProjectionDiffSvg(const ProjectionDiff& diff, int width_px, int height_px, const std::string& a_name,
                              const std::string& b_name) {
  std::vector<std::string> panels;
  for (const ProjectionDiffMap& m : diff.maps) {
    const std::string where = std::isfinite(m.range_mm) ? "at " + FormatNumber(m.range_mm, 4) + " mm (rotation and "
                                                                                              "translation fitted)"
                                                        : "at infinity (rotation fitted)";
    std::vector<double> size;
    for (const Eigen::Vector2d& d : m.difference_px) size.push_back(d.norm());
    panels.push_back(Panel(m, size, width_px, height_px, b_name + " - " + a_name + " projection, " + where, "px", true));
    if (diff.with_uncertainty) {
      panels.push_back(Panel(m, m.sigmas, width_px, height_px, "The same difference in units of its uncertainty, " + where,
                             "sigma", false));
    }
  }
  return internal::ComposePanels(panels, 1);
}

}  // namespace p4pcal
