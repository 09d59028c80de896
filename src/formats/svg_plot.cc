// SPDX-License-Identifier: Apache-2.0
#include "formats/svg_plot.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include "p4pcal/base/io.h"

namespace p4pcal::internal {

namespace {

std::string N(double v) { return FormatNumber(v, 5); }

}  // namespace

double RoundDown125(double value) {
  if (!(value > 0) || !std::isfinite(value)) return 1.0;
  const double decade = std::pow(10.0, std::floor(std::log10(value)));
  for (double m : {5.0, 2.0, 1.0}) {
    if (m * decade <= value * (1 + 1e-12)) return m * decade;
  }
  return decade;
}

std::vector<double> NiceTicks(double lo, double hi, int target) {
  if (!(hi > lo) || !std::isfinite(lo) || !std::isfinite(hi)) return {lo};
  const double raw = (hi - lo) / std::max(1, target);
  double step = RoundDown125(raw);
  if ((hi - lo) / step > 1.5 * target) step = RoundDown125(raw * 2.5);
  std::vector<double> ticks;
  for (double t = std::ceil(lo / step - 1e-9) * step; t <= hi + 1e-9 * step; t += step) {
    ticks.push_back(std::abs(t) < 1e-12 * step ? 0.0 : t);
  }
  return ticks;
}

std::string TickLabel(double value, double spacing) {
  if (value == 0) return "0";
  const double magnitude = std::max(std::abs(value), std::abs(spacing));
  if (magnitude >= 1e5 || magnitude < 1e-3) return FormatNumber(value, 3);
  const int decimals = std::max(0, static_cast<int>(std::ceil(-std::log10(std::abs(spacing)) - 1e-9)));
  char buffer[64];
  std::snprintf(buffer, sizeof(buffer), "%.*f", decimals, value);
  return buffer;
}

namespace {

// XML's entity for one of & < > " (in text and attributes), or nullptr.
const char* XmlEntity(char c) {
  switch (c) {
    case '&': return "&amp;";
    case '<': return "&lt;";
    case '>': return "&gt;";
    case '"': return "&quot;";
    default: return nullptr;
  }
}

}  // namespace

std::string EscapeMarkdown(const std::string& text) {
  std::string out;
  for (char c : text) {
    if (const char* entity = XmlEntity(c); entity != nullptr && c != '"') {
      out += entity;
    } else if (std::string("|\\`*_[]").find(c) != std::string::npos) {
      out += '\\';
      out += c;
    } else {
      out += static_cast<unsigned char>(c) < 0x20 || c == 0x7f ? ' ' : c;
    }
  }
  return out;
}

std::string MarkdownCode(const std::string& text) {
  std::string plain;
  size_t run = 0, longest = 0;
  for (char c : text) {
    run = c == '`' ? run + 1 : 0;
    longest = std::max(longest, run);
    plain += static_cast<unsigned char>(c) < 0x20 || c == 0x7f ? ' ' : c;
  }
  const std::string fence(longest + 1, '`');
  // A span that starts or ends with a backtick needs a space inside its fence (CommonMark).
  const bool pad = !plain.empty() && (plain.front() == '`' || plain.back() == '`');
  return fence + (pad ? " " : "") + plain + (pad ? " " : "") + fence;
}

std::string EscapeXml(const std::string& text) {
  std::string out;
  for (char c : text) {
    const char* entity = XmlEntity(c);
    out += entity != nullptr ? std::string(entity) : std::string(1, c);
  }
  return out;
}

std::string ColourMap(double t) {
  if (!std::isfinite(t)) return "#cccccc";
  // Viridis at eight stops.
  static const double kStops[8][3] = {{68, 1, 84},    {70, 50, 127},  {54, 92, 141},  {39, 127, 142},
                                      {31, 161, 135}, {74, 194, 109}, {159, 218, 58}, {253, 231, 37}};
  t = std::clamp(t, 0.0, 1.0) * 7;
  const int i = std::min(6, static_cast<int>(t));
  const double f = t - i;
  char buffer[16];
  std::snprintf(buffer, sizeof(buffer), "#%02x%02x%02x", static_cast<int>(kStops[i][0] + f * (kStops[i + 1][0] - kStops[i][0])),
                static_cast<int>(kStops[i][1] + f * (kStops[i + 1][1] - kStops[i][1])),
                static_cast<int>(kStops[i][2] + f * (kStops[i + 1][2] - kStops[i][2])));
  return buffer;
}

SvgFigure::SvgFigure(double width, double height, const std::string& title) : width_(width), height_(height) {
  out_ << "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"" << N(width + kLeft + kRight) << "\" height=\""
       << N(height + kTop + kBottom) << "\" viewBox=\"0 0 " << N(width + kLeft + kRight) << " "
       << N(height + kTop + kBottom) << "\" font-family=\"sans-serif\" font-size=\"11\">\n"
       << "<rect width=\"100%\" height=\"100%\" fill=\"white\"/>\n"
       << "<text x=\"" << N(kLeft) << "\" y=\"20\" font-size=\"13\">" << EscapeXml(title) << "</text>\n";
}

void SvgFigure::SetRange(double x0, double x1, double y0, double y1, bool y_down) {
  x0_ = x0;
  x1_ = x1 > x0 ? x1 : x0 + 1;
  y0_ = y0;
  y1_ = y1 > y0 ? y1 : y0 + 1;
  y_down_ = y_down;
}

double SvgFigure::X(double x) const { return kLeft + (x - x0_) / (x1_ - x0_) * width_; }
double SvgFigure::Y(double y) const {
  const double t = (y - y0_) / (y1_ - y0_);
  return kTop + (y_down_ ? t : 1 - t) * height_;
}

std::vector<std::pair<double, std::string>> LogTicks(double log_lo, double log_hi) {
  std::vector<std::pair<double, std::string>> ticks;
  for (double e = std::floor(log_lo); e <= log_hi; e += 1) {
    for (double m : {1.0, 2.0, 5.0}) {
      const double y = e + std::log10(m);
      if (y >= log_lo && y <= log_hi) ticks.emplace_back(y, FormatNumber(std::pow(10.0, y), 2));
    }
  }
  return ticks;
}

void SvgFigure::Axes(const std::string& x_label, const std::string& y_label, bool y_ticks) {
  const std::vector<double> xt = NiceTicks(x0_, x1_, std::max(3, static_cast<int>(width_ / 90)));
  const std::vector<double> yt = NiceTicks(y0_, y1_, std::max(3, static_cast<int>(height_ / 60)));
  const double xs = xt.size() > 1 ? xt[1] - xt[0] : 1, ys = yt.size() > 1 ? yt[1] - yt[0] : 1;
  Ticks x_ticks, y_ticks_given;
  for (double t : xt) x_ticks.emplace_back(t, TickLabel(t, xs));
  for (double t : y_ticks ? yt : std::vector<double>{}) y_ticks_given.emplace_back(t, TickLabel(t, ys));
  Axes(x_ticks, y_ticks_given, x_label, y_label);
}

void SvgFigure::Axes(const Ticks& x_ticks, const Ticks& y_ticks, const std::string& x_label, const std::string& y_label) {
  out_ << "<rect x=\"" << N(kLeft) << "\" y=\"" << N(kTop) << "\" width=\"" << N(width_) << "\" height=\"" << N(height_)
       << "\" fill=\"none\" stroke=\"#333\"/>\n";
  for (const auto& [t, label] : x_ticks) {
    const double x = X(t), y = kTop + height_;
    out_ << "<line x1=\"" << N(x) << "\" y1=\"" << N(y) << "\" x2=\"" << N(x) << "\" y2=\"" << N(y + 5) << "\" stroke=\"#333\"/>\n"
         << "<text x=\"" << N(x) << "\" y=\"" << N(y + 17) << "\" text-anchor=\"middle\">" << EscapeXml(label) << "</text>\n";
  }
  for (const auto& [t, label] : y_ticks) {
    const double y = Y(t);
    out_ << "<line x1=\"" << N(kLeft - 5) << "\" y1=\"" << N(y) << "\" x2=\"" << N(kLeft) << "\" y2=\"" << N(y) << "\" stroke=\"#333\"/>\n"
         << "<text x=\"" << N(kLeft - 8) << "\" y=\"" << N(y + 4) << "\" text-anchor=\"end\">" << EscapeXml(label) << "</text>\n";
  }
  out_ << "<text x=\"" << N(kLeft + width_ / 2) << "\" y=\"" << N(kTop + height_ + 38) << "\" text-anchor=\"middle\">"
       << EscapeXml(x_label) << "</text>\n"
       << "<text transform=\"translate(14," << N(kTop + height_ / 2) << ") rotate(-90)\" text-anchor=\"middle\">"
       << EscapeXml(y_label) << "</text>\n";
}

void SvgFigure::Colourbar(double lo, double hi, bool log, const std::string& label) {
  const double x = kLeft + width_ + 16, w = 14;
  const int steps = 64;
  const double a = log ? std::log10(lo) : lo, b = log ? std::log10(hi) : hi;
  for (int i = 0; i < steps; ++i) {
    const double y = kTop + height_ * (1 - (i + 1.0) / steps);
    out_ << "<rect x=\"" << N(x) << "\" y=\"" << N(y) << "\" width=\"" << N(w) << "\" height=\"" << N(height_ / steps + 0.5)
         << "\" fill=\"" << ColourMap((i + 0.5) / steps) << "\"/>\n";
  }
  out_ << "<rect x=\"" << N(x) << "\" y=\"" << N(kTop) << "\" width=\"" << N(w) << "\" height=\"" << N(height_)
       << "\" fill=\"none\" stroke=\"#333\"/>\n";
  std::vector<double> ticks;
  if (log) {
    for (double e = std::floor(a); e <= b + 1e-9; e += 1) {
      for (double m : {1.0, 2.0, 5.0}) {
        const double v = m * std::pow(10.0, e);
        if (std::log10(v) >= a - 1e-9 && std::log10(v) <= b + 1e-9) ticks.push_back(v);
      }
    }
  } else {
    ticks = NiceTicks(lo, hi, 5);
  }
  const double spacing = !log && ticks.size() > 1 ? ticks[1] - ticks[0] : 0;
  for (double v : ticks) {
    const double t = b > a ? ((log ? std::log10(v) : v) - a) / (b - a) : 0;
    const double y = kTop + height_ * (1 - t);
    out_ << "<line x1=\"" << N(x + w) << "\" y1=\"" << N(y) << "\" x2=\"" << N(x + w + 4) << "\" y2=\"" << N(y) << "\" stroke=\"#333\"/>\n"
         << "<text x=\"" << N(x + w + 6) << "\" y=\"" << N(y + 4) << "\">"
         << (log ? FormatNumber(v, 2) : TickLabel(v, spacing)) << "</text>\n";
  }
  out_ << "<text transform=\"translate(" << N(x + w + 56) << "," << N(kTop + height_ / 2) << ") rotate(-90)\" "
       << "text-anchor=\"middle\">" << EscapeXml(label) << "</text>\n";
}

void SvgFigure::Legend(const std::vector<std::array<std::string, 3>>& entries) {
  size_t longest = 0;
  for (const auto& entry : entries) longest = std::max(longest, entry[1].size());
  const double box = 34 + 6.4 * longest;  // 11 px sans-serif: about 6.4 px per character
  const double x = kLeft + width_ - box + 2, y = kTop + 8;
  out_ << "<rect x=\"" << N(x - 6) << "\" y=\"" << N(y - 4) << "\" width=\"" << N(box) << "\" height=\"" << N(18 * entries.size() + 6)
       << "\" fill=\"white\" fill-opacity=\"0.85\" stroke=\"#999\"/>\n";
  for (size_t i = 0; i < entries.size(); ++i) {
    const auto& [colour, label, kind] = entries[i];
    const double yy = y + 18 * i + 9;
    if (kind == "line") {
      out_ << "<line x1=\"" << N(x) << "\" y1=\"" << N(yy) << "\" x2=\"" << N(x + 18) << "\" y2=\"" << N(yy) << "\" stroke=\""
           << colour << "\" stroke-width=\"2\"/>\n";
    } else if (kind == "dot") {
      out_ << "<circle cx=\"" << N(x + 9) << "\" cy=\"" << N(yy) << "\" r=\"3\" fill=\"" << colour << "\"/>\n";
    } else {
      out_ << "<rect x=\"" << N(x) << "\" y=\"" << N(yy - 5) << "\" width=\"18\" height=\"10\" fill=\"" << colour << "\"/>\n";
    }
    out_ << "<text x=\"" << N(x + 24) << "\" y=\"" << N(yy + 4) << "\">" << EscapeXml(label) << "</text>\n";
  }
}

void SvgFigure::Line(double x0, double y0, double x1, double y1, const std::string& colour, double width) {
  out_ << "<line x1=\"" << N(X(x0)) << "\" y1=\"" << N(Y(y0)) << "\" x2=\"" << N(X(x1)) << "\" y2=\"" << N(Y(y1))
       << "\" stroke=\"" << colour << "\" stroke-width=\"" << N(width) << "\"/>\n";
}

void SvgFigure::Dot(double x, double y, double radius_svg, const std::string& colour) {
  out_ << "<circle cx=\"" << N(X(x)) << "\" cy=\"" << N(Y(y)) << "\" r=\"" << N(radius_svg) << "\" fill=\"" << colour << "\"/>\n";
}

void SvgFigure::Rect(double x0, double y0, double x1, double y1, const std::string& colour, double opacity) {
  const double ax = std::min(X(x0), X(x1)), ay = std::min(Y(y0), Y(y1));
  out_ << "<rect x=\"" << N(ax) << "\" y=\"" << N(ay) << "\" width=\"" << N(std::abs(X(x1) - X(x0)) + 0.3)
       << "\" height=\"" << N(std::abs(Y(y1) - Y(y0)) + 0.3) << "\" fill=\"" << colour << "\""
       << (opacity < 1 ? " fill-opacity=\"" + N(opacity) + "\"" : std::string()) << "/>\n";
}

void SvgFigure::Text(double x, double y, const std::string& text, const std::string& anchor, int size) {
  out_ << "<text x=\"" << N(X(x)) << "\" y=\"" << N(Y(y)) << "\" text-anchor=\"" << anchor << "\" font-size=\"" << size
       << "\">" << EscapeXml(text) << "</text>\n";
}

void SvgFigure::Polyline(const std::vector<Eigen::Vector2d>& points, const std::string& colour, double width) {
  out_ << "<polyline fill=\"none\" stroke=\"" << colour << "\" stroke-width=\"" << N(width) << "\" points=\"";
  for (const Eigen::Vector2d& p : points) out_ << N(X(p(0))) << "," << N(Y(p(1))) << " ";
  out_ << "\"/>\n";
}

void SvgFigure::Image(const std::string& href, double x0, double y0, double x1, double y1, double opacity) {
  out_ << "<image href=\"" << EscapeXml(href) << "\" x=\"" << N(std::min(X(x0), X(x1))) << "\" y=\""
       << N(std::min(Y(y0), Y(y1))) << "\" width=\"" << N(std::abs(X(x1) - X(x0))) << "\" height=\""
       << N(std::abs(Y(y1) - Y(y0))) << "\" preserveAspectRatio=\"none\" opacity=\"" << N(opacity) << "\"/>\n";
}

void SvgFigure::ScaleArrow(double x, double y, double length_svg, const std::string& label) {
  const double ax = X(x), ay = Y(y);
  out_ << "<line x1=\"" << N(ax) << "\" y1=\"" << N(ay) << "\" x2=\"" << N(ax + length_svg) << "\" y2=\"" << N(ay)
       << "\" stroke=\"black\" stroke-width=\"2\"/>\n"
       << "<polygon points=\"" << N(ax + length_svg) << "," << N(ay) << " " << N(ax + length_svg - 6) << "," << N(ay - 4)
       << " " << N(ax + length_svg - 6) << "," << N(ay + 4) << "\" fill=\"black\"/>\n"
       << "<text x=\"" << N(ax + length_svg + 6) << "\" y=\"" << N(ay + 4) << "\">" << EscapeXml(label) << "</text>\n";
}

void SvgFigure::Contour(const std::vector<Eigen::Vector2d>& pixels, const std::vector<double>& values, int cols,
                        int rows, double level, const std::string& label) {
  auto at = [&](int r, int c) { return values[r * cols + c]; };
  auto px = [&](int r, int c) { return pixels[r * cols + c]; };
  Eigen::Vector2d label_at(0, 0);
  double longest = -1;
  for (int r = 0; r + 1 < rows; ++r) {
    for (int c = 0; c + 1 < cols; ++c) {
      const std::array<std::pair<int, int>, 4> corners = {{{r, c}, {r, c + 1}, {r + 1, c + 1}, {r + 1, c}}};
      std::vector<Eigen::Vector2d> crossings;
      for (int e = 0; e < 4; ++e) {
        const auto [r0, c0] = corners[e];
        const auto [r1, c1] = corners[(e + 1) % 4];
        const double a = at(r0, c0), b = at(r1, c1);
        if (!std::isfinite(a) || !std::isfinite(b) || (a < level) == (b < level)) continue;
        crossings.push_back(px(r0, c0) + (level - a) / (b - a) * (px(r1, c1) - px(r0, c0)));
      }
      for (size_t k = 0; k + 1 < crossings.size(); k += 2) {
        Line(crossings[k](0), crossings[k](1), crossings[k + 1](0), crossings[k + 1](1), "white", 1.2);
        const double length = (crossings[k + 1] - crossings[k]).norm();
        if (length > longest) {
          longest = length;
          label_at = (crossings[k] + crossings[k + 1]) / 2;
        }
      }
    }
  }
  if (longest > 0) {
    out_ << "<text x=\"" << N(X(label_at(0))) << "\" y=\"" << N(Y(label_at(1)) - 3) << "\" text-anchor=\"middle\" "
         << "fill=\"white\" stroke=\"black\" stroke-width=\"0.3\" font-size=\"11\" font-weight=\"bold\">"
         << EscapeXml(label) << "</text>\n";
  }
}

std::string SvgFigure::Finish() { return out_.str() + "</svg>\n"; }

std::string ComposePanels(const std::vector<std::string>& panels, int columns) {
  auto number = [](const std::string& panel, const std::string& key) {
    const size_t at = panel.find(key + "=\"") + key.size() + 2;
    return std::stod(panel.substr(at, panel.find('"', at) - at));
  };
  std::vector<double> widths(columns, 0.0), heights((panels.size() + columns - 1) / columns, 0.0);
  for (size_t i = 0; i < panels.size(); ++i) {
    widths[i % columns] = std::max(widths[i % columns], number(panels[i], "width"));
    heights[i / columns] = std::max(heights[i / columns], number(panels[i], "height"));
  }
  std::string body;
  double total_w = 0, total_h = 0;
  for (double w : widths) total_w += w;
  for (double h : heights) total_h += h;
  for (size_t i = 0; i < panels.size(); ++i) {
    double x = 0, y = 0;
    for (size_t c = 0; c < i % columns; ++c) x += widths[c];
    for (size_t r = 0; r < i / columns; ++r) y += heights[r];
    body += "<g transform=\"translate(" + N(x) + "," + N(y) + ")\">\n" + panels[i] + "</g>\n";
  }
  return "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"" + N(total_w) + "\" height=\"" + N(total_h) +
         "\" viewBox=\"0 0 " + N(total_w) + " " + N(total_h) + "\">\n" + body + "</svg>\n";
}

SvgFigure ImageFigure(int width_px, int height_px, const std::string& title, double across) {
  const double scale = across / std::max(width_px, height_px);
  SvgFigure figure(width_px * scale, height_px * scale, title);
  figure.SetRange(-0.5, width_px - 0.5, -0.5, height_px - 0.5, true);
  return figure;
}

}  // namespace p4pcal::internal
