// SPDX-License-Identifier: Apache-2.0
// Private: the figures of p4pcal's reports as SVG, by one set of rules: every plot has axes with
// ticks at round values and units, the image frame drawn where the data is an image, and a
// colourbar or legend wherever colour means something (calibration_report.cc, the diff map).
#pragma once

#include <array>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

#include <Eigen/Core>

namespace p4pcal::internal {

// Round tick values (1, 2 or 5 times a power of ten apart) covering [lo, hi], about `target` of them.
std::vector<double> NiceTicks(double lo, double hi, int target = 6);
// Ticks of a log10 axis spanning [log_lo, log_hi]: at 1, 2 and 5 of each decade, labelled by value.
std::vector<std::pair<double, std::string>> LogTicks(double log_lo, double log_hi);
// A tick value written to the precision its spacing needs ("0.25", "-0.5", "1e-05").
std::string TickLabel(double value, double spacing);
// A round value near `value` (1, 2 or 5 times a power of ten, not above it).
double RoundDown125(double value);
std::string EscapeXml(const std::string& text);
// Text from a user's files (names, groups, findings that quote them) in Markdown, as text: '&',
// '<' and '>' as HTML's entities (a Markdown renderer passes raw HTML through, <img onerror=...>
// with it), '|' escaped (a table cell), '\\', '`', '*', '_', '[', ']' escaped (no emphasis, code or
// link made from a name), control characters and line breaks as spaces.
std::string EscapeMarkdown(const std::string& text);
// Text as a Markdown code span (nothing inside is markup or HTML): in as many backticks as it
// never holds in a row, plus one; control characters and line breaks as spaces.
std::string MarkdownCode(const std::string& text);
// A perceptual colour map (viridis, interpolated) for t in [0, 1]; grey for NaN.
std::string ColourMap(double t);

// A figure: a plot area of `width` x `height` SVG px showing data x in [x0, x1] and y in [y0, y1]
// (y down for image coordinates), with room for a title, axis labels and a colourbar.
class SvgFigure {
 public:
  SvgFigure(double width, double height, const std::string& title);
  void SetRange(double x0, double x1, double y0, double y1, bool y_down);
  double X(double x) const;  // data to SVG px
  double Y(double y) const;

  // The frame, ticks at round values on both axes, their labels, and the axis titles.
  void Axes(const std::string& x_label, const std::string& y_label, bool y_ticks = true);
  // The same with the ticks given: (data value, label) per tick (e.g. a log axis).
  using Ticks = std::vector<std::pair<double, std::string>>;
  void Axes(const Ticks& x_ticks, const Ticks& y_ticks, const std::string& x_label, const std::string& y_label);
  // A bar on the right: the colours of [lo, hi] (log10 scale when `log`), with ticks and label.
  void Colourbar(double lo, double hi, bool log, const std::string& label);
  // Entries (colour, label, "line" | "box" | "dot") in the top-right corner of the plot area.
  void Legend(const std::vector<std::array<std::string, 3>>& entries);

  // Data coordinates.
  void Line(double x0, double y0, double x1, double y1, const std::string& colour, double width = 1);
  void Dot(double x, double y, double radius_svg, const std::string& colour);
  void Rect(double x0, double y0, double x1, double y1, const std::string& colour, double opacity = 1);
  void Text(double x, double y, const std::string& text, const std::string& anchor = "middle", int size = 11);
  void Polyline(const std::vector<Eigen::Vector2d>& points, const std::string& colour, double width = 1.5);
  // An image file (referenced by `href`, not embedded) filling [x0, x1] x [y0, y1].
  void Image(const std::string& href, double x0, double y0, double x1, double y1, double opacity = 1);
  // An arrow from (x, y) by (dx, dy) SVG px, with a label: a scale of the vectors.
  void ScaleArrow(double x, double y, double length_svg, const std::string& label);

  // The grid's iso-lines at `level` by marching squares (values at cell centres `pixels`, row-major
  // cols x rows), labelled with `label` at the longest segment's middle.
  void Contour(const std::vector<Eigen::Vector2d>& pixels, const std::vector<double>& values, int cols, int rows,
               double level, const std::string& label);

  std::string Finish();

  static constexpr double kLeft = 64, kTop = 36, kRight = 110, kBottom = 48;

 private:
  double width_, height_;
  double x0_ = 0, x1_ = 1, y0_ = 0, y1_ = 1;
  bool y_down_ = false;
  std::ostringstream out_;
};

// Figures (each a whole <svg>, as Finish returns) laid out in a grid of `columns`, one SVG.
std::string ComposePanels(const std::vector<std::string>& panels, int columns);

// The image (width x height px) in a figure of about 640 SVG px across, pixel axes set.
SvgFigure ImageFigure(int width_px, int height_px, const std::string& title, double across = 640);

}  // namespace p4pcal::internal
