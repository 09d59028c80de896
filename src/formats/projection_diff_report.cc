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

// One map's panel: `values` (per cell) as colour on a linear scale from 0, labelled contours.
std::string Panel(const ProjectionDiffMap& m, const std::vector<double>& values, int width_px, int height_px,
                  const std::string& title, const std::string& unit) {
  internal::SvgFigure figure = internal::ImageFigure(width_px, height_px, title, 560);
  double top = 0;
  for (double v : values) {
    if (std::isfinite(v)) top = std::max(top, v);
  }
  const std::vector<double> ticks = internal::NiceTicks(0, top > 0 ? top : 1, 5);
  const double high = std::max(top > 0 ? top : 1.0, ticks.back());
  const double cw = static_cast<double>(width_px) / m.cols, ch = static_cast<double>(height_px) / m.rows;
  for (size_t i = 0; i < values.size(); ++i) {
    const Eigen::Vector2d& p = m.pixels_px[i];
    figure.Rect(p(0) - cw / 2, p(1) - ch / 2, p(0) + cw / 2, p(1) + ch / 2,
                internal::ColourMap(std::isfinite(values[i]) ? values[i] / high : NAN));
  }
  for (size_t k = 1; k + 1 < ticks.size(); ++k) {
    figure.Contour(m.pixels_px, values, m.cols, m.rows, ticks[k], internal::TickLabel(ticks[k], ticks[1] - ticks[0]) + " " + unit);
  }
  figure.Axes("x (px)", "y (px)");
  figure.Colourbar(0, high, false, unit);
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
    panels.push_back(Panel(m, size, width_px, height_px, b_name + " - " + a_name + " projection, " + where, "px"));
    if (diff.with_uncertainty) {
      panels.push_back(Panel(m, m.sigmas, width_px, height_px, "The same difference in units of its uncertainty, " + where,
                             "sigma"));
    }
  }
  return internal::ComposePanels(panels, 1);
}

}  // namespace p4pcal
