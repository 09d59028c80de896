#include "p4pcal/formats/calibration_report.h"

#include "p4pcal/analysis/verdict.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <sstream>

#include "p4pcal/base/attitude.h"
#include "p4pcal/base/camera.h"
#include "p4pcal/base/io.h"
#include "p4pcal/base/target.h"
#include "p4pcal/calibration/calibrate.h"
#include "p4pcal/estimators/refine.h"

namespace p4pcal {
namespace {

std::string N(double v) { return FormatNumber(v, 5); }

std::string Escape(const std::string& text) {
  std::string out;
  for (char c : text) {
    switch (c) {
      case '&': out += "&amp;"; break;
      case '<': out += "&lt;"; break;
      case '>': out += "&gt;"; break;
      case '"': out += "&quot;"; break;
      default: out += c;
    }
  }
  return out;
}

// An SVG canvas showing the image (width x height px) scaled to `scale`, with a margin.
class Svg {
 public:
  Svg(double width, double height, const std::string& title) : width_(width), height_(height) {
    out_ << "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"" << N(width + 2 * kMargin) << "\" height=\""
         << N(height + 2 * kMargin) << "\" font-family=\"sans-serif\" font-size=\"12\">\n"
         << "<rect width=\"100%\" height=\"100%\" fill=\"white\"/>\n"
         << "<text x=\"" << kMargin << "\" y=\"" << kMargin - 12 << "\" font-size=\"14\">" << Escape(title) << "</text>\n"
         << "<g transform=\"translate(" << kMargin << "," << kMargin << ")\">\n";
  }
  void Frame() { out_ << "<rect width=\"" << N(width_) << "\" height=\"" << N(height_) << "\" fill=\"none\" stroke=\"#444\"/>\n"; }
  void Line(double x0, double y0, double x1, double y1, const std::string& colour, double w = 1) {
    out_ << "<line x1=\"" << N(x0) << "\" y1=\"" << N(y0) << "\" x2=\"" << N(x1) << "\" y2=\"" << N(y1)
         << "\" stroke=\"" << colour << "\" stroke-width=\"" << N(w) << "\"/>\n";
  }
  void Dot(double x, double y, double r, const std::string& colour) {
    out_ << "<circle cx=\"" << N(x) << "\" cy=\"" << N(y) << "\" r=\"" << N(r) << "\" fill=\"" << colour << "\"/>\n";
  }
  void Rect(double x, double y, double w, double h, const std::string& colour) {
    out_ << "<rect x=\"" << N(x) << "\" y=\"" << N(y) << "\" width=\"" << N(w) << "\" height=\"" << N(h)
         << "\" fill=\"" << colour << "\"/>\n";
  }
  void Text(double x, double y, const std::string& text, const std::string& anchor = "start") {
    out_ << "<text x=\"" << N(x) << "\" y=\"" << N(y) << "\" text-anchor=\"" << anchor << "\">" << Escape(text) << "</text>\n";
  }
  void Polyline(const std::vector<std::array<double, 2>>& points, const std::string& colour) {
    out_ << "<polyline fill=\"none\" stroke=\"" << colour << "\" stroke-width=\"1.5\" points=\"";
    for (const auto& p : points) out_ << N(p[0]) << "," << N(p[1]) << " ";
    out_ << "\"/>\n";
  }
  std::string Finish() { return out_.str() + "</g>\n</svg>\n"; }

  static constexpr double kMargin = 40;

 private:
  double width_, height_;
  std::ostringstream out_;
};

std::string ViewColour(size_t v) {
  static const char* kColours[] = {"#1f77b4", "#ff7f0e", "#2ca02c", "#d62728", "#9467bd",
                                   "#8c564b", "#e377c2", "#7f7f7f", "#bcbd22", "#17becf"};
  return kColours[v % 10];
}

// A colour from blue (low) to red (high) for t in [0, 1].
std::string Heat(double t) {
  t = std::clamp(t, 0.0, 1.0);
  const int r = static_cast<int>(255 * std::min(1.0, 2 * t));
  const int b = static_cast<int>(255 * std::min(1.0, 2 * (1 - t)));
  const int g = static_cast<int>(255 * (1 - std::abs(2 * t - 1)) * 0.8);
  char buffer[16];
  std::snprintf(buffer, sizeof(buffer), "#%02x%02x%02x", r, g, b);
  return buffer;
}

double ImageScale(const Intrinsics& camera) { return 800.0 / std::max(camera.width_px, camera.height_px); }

std::string Residuals(const Calibration& c, double* gain_out) {
  const double s = ImageScale(c.camera);
  double largest = 0;
  for (const CalibratedView& v : c.views) {
    for (const Eigen::Vector2d& r : v.residuals_px) {
      if (r.allFinite()) largest = std::max(largest, r.norm());
    }
  }
  // Magnified so that the largest residual is 5 % of the image's larger side.
  const double gain = largest > 0 ? 0.05 * std::max(c.camera.width_px, c.camera.height_px) / largest : 1;
  *gain_out = gain;
  Svg svg(c.camera.width_px * s, c.camera.height_px * s,
          "Residuals (projection - observation) x" + N(gain) + ", all views; largest " + N(largest) + " px");
  svg.Frame();
  for (size_t v = 0; v < c.views.size(); ++v) {
    const CalibratedView& view = c.views[v];
    for (size_t i = 0; i < view.residuals_px.size(); ++i) {
      const Eigen::Vector2d& r = view.residuals_px[i];
      const Eigen::Vector2d& p = view.points_px[i];
      if (!r.allFinite() || !p.allFinite()) continue;
      svg.Dot(p(0) * s, p(1) * s, 1.2, "#444");
      svg.Line(p(0) * s, p(1) * s, (p(0) + gain * r(0)) * s, (p(1) + gain * r(1)) * s, ViewColour(v));
    }
  }
  return svg.Finish();
}

std::string Histogram(const Calibration& c) {
  std::vector<double> values;
  for (const CalibratedView& v : c.views) {
    for (const Eigen::Vector2d& r : v.residuals_px) {
      if (r.allFinite()) values.insert(values.end(), {r(0), r(1)});
    }
  }
  const double w = 600, h = 300;
  Svg svg(w, h, "Residuals x and y (px), " + std::to_string(values.size()) + " values, against N(0, " +
                     N(c.sigma_px) + " px)");
  svg.Frame();
  const double range = 4 * std::max(c.sigma_px, 1e-12);
  const int bins = 40;
  std::vector<int> counts(bins, 0);
  for (double x : values) {
    const int b = static_cast<int>(std::floor((x + range) / (2 * range) * bins));
    if (b >= 0 && b < bins) ++counts[b];
  }
  const double bin_width = 2 * range / bins;
  // The Gaussian's expected count per bin at its peak.
  const double peak = values.size() * bin_width / (std::sqrt(2 * M_PI) * c.sigma_px);
  const double top = std::max<double>(peak, *std::max_element(counts.begin(), counts.end())) * 1.1;
  for (int b = 0; b < bins; ++b) {
    const double bh = counts[b] / top * h;
    svg.Rect(b * w / bins + 1, h - bh, w / bins - 2, bh, "#9ecae1");
  }
  std::vector<std::array<double, 2>> curve;
  for (int k = 0; k <= 200; ++k) {
    const double x = -range + 2 * range * k / 200;
    const double expected = peak * std::exp(-0.5 * x * x / (c.sigma_px * c.sigma_px));
    curve.push_back({(x + range) / (2 * range) * w, h - expected / top * h});
  }
  svg.Polyline(curve, "#d62728");
  for (int k = -4; k <= 4; k += 2) svg.Text((k * c.sigma_px + range) / (2 * range) * w, h + 16, N(k * c.sigma_px), "middle");
  return svg.Finish();
}

std::string Coverage(const Calibration& c) {
  const double s = ImageScale(c.camera);
  Svg svg(c.camera.width_px * s, c.camera.height_px * s, "Where the points fell (one colour per view)");
  svg.Frame();
  for (size_t v = 0; v < c.views.size(); ++v) {
    for (const Eigen::Vector2d& p : c.views[v].points_px) {
      if (p.allFinite()) svg.Dot(p(0) * s, p(1) * s, 2, ViewColour(v));
    }
  }
  return svg.Finish();
}

// Marching squares on the grid of cell-centre values: the segments where it crosses `level`.
void Contour(Svg* svg, const ProjectionUncertainty& u, double level, double sx, double sy) {
  auto at = [&](int r, int c) { return u.sigma_px[r * u.cols + c]; };
  auto px = [&](int r, int c) { return u.pixels_px[r * u.cols + c]; };
  for (int r = 0; r + 1 < u.rows; ++r) {
    for (int c = 0; c + 1 < u.cols; ++c) {
      const std::array<std::pair<int, int>, 4> corners = {{{r, c}, {r, c + 1}, {r + 1, c + 1}, {r + 1, c}}};
      std::vector<Eigen::Vector2d> crossings;
      for (int e = 0; e < 4; ++e) {
        const auto [r0, c0] = corners[e];
        const auto [r1, c1] = corners[(e + 1) % 4];
        const double a = at(r0, c0), b = at(r1, c1);
        if (!std::isfinite(a) || !std::isfinite(b) || (a < level) == (b < level)) continue;
        const double t = (level - a) / (b - a);
        crossings.push_back(px(r0, c0) + t * (px(r1, c1) - px(r0, c0)));
      }
      for (size_t k = 0; k + 1 < crossings.size(); k += 2) {
        svg->Line(crossings[k](0) * sx, crossings[k](1) * sy, crossings[k + 1](0) * sx, crossings[k + 1](1) * sy, "black", 1.2);
      }
    }
  }
}

std::string Uncertainty(const Calibration& c) {
  const ProjectionUncertainty& u = c.projection_uncertainty.front();
  const double s = ImageScale(c.camera);
  const auto [lo, hi] = u.Range();
  Svg svg(c.camera.width_px * s, c.camera.height_px * s,
          "Projection uncertainty (px, worst direction) at " + FormatNumber(u.range_mm, 4) + " mm: " +
              FormatNumber(lo, 3) + " .. " + FormatNumber(hi, 3) + " px; contours 1-2-5");
  // Colour on a log scale (the corners outside the data are orders of magnitude above the centre).
  const double log_lo = std::log(std::max(lo, 1e-12)), log_hi = std::log(std::max(hi, 1e-12));
  const double cw = c.camera.width_px * s / u.cols, ch = c.camera.height_px * s / u.rows;
  for (int r = 0; r < u.rows; ++r) {
    for (int col = 0; col < u.cols; ++col) {
      const double v = u.sigma_px[r * u.cols + col];
      const double t = log_hi > log_lo && v > 0 ? (std::log(v) - log_lo) / (log_hi - log_lo) : 0;
      svg.Rect(col * cw, r * ch, cw + 0.5, ch + 0.5, std::isfinite(v) ? Heat(t) : "#ccc");
    }
  }
  for (double decade = 1e-4; decade < 1e4; decade *= 10) {
    for (double m : {1.0, 2.0, 5.0}) {
      if (m * decade > lo && m * decade < hi) Contour(&svg, u, m * decade, s, s);
    }
  }
  const int step = std::max(1, u.cols / 8);
  for (int r = step / 2; r < u.rows; r += step) {
    for (int col = step / 2; col < u.cols; col += step) {
      const double v = u.sigma_px[r * u.cols + col];
      if (std::isfinite(v)) svg.Text((col + 0.5) * cw, (r + 0.5) * ch + 4, FormatNumber(v, 2), "middle");
    }
  }
  svg.Frame();
  return svg.Finish();
}

std::string ViewRms(const Calibration& c) {
  const double w = 600, bar = 18;
  const double h = bar * c.views.size();
  Svg svg(w, h, "RMS reprojection error per view (px)");
  double top = 1e-12;
  for (const CalibratedView& v : c.views) top = std::max(top, v.rms_px);
  for (size_t v = 0; v < c.views.size(); ++v) {
    const CalibratedView& view = c.views[v];
    const std::string name = view.name.substr(view.name.find_last_of('/') + 1);
    if (view.used) svg.Rect(160, v * bar + 2, (w - 220) * view.rms_px / top, bar - 4, ViewColour(v));
    svg.Text(155, v * bar + bar - 5, name, "end");
    svg.Text(165 + (w - 220) * (view.used ? view.rms_px / top : 0), v * bar + bar - 5, view.used ? N(view.rms_px) : "not used");
  }
  return svg.Finish();
}

}  // namespace

namespace {

// The verdict's section of report.md: the headline, then one row per finding.
std::string VerdictMarkdown(const Verdict& verdict) {
  std::string md = "## Verdict: " + verdict.headline + "\n\n| severity | check | finding | action |\n|---|---|---|---|\n";
  auto cell = [](std::string text) {
    for (size_t at = text.find('|'); at != std::string::npos; at = text.find('|', at + 2)) text.replace(at, 1, "\\|");
    return text;
  };
  for (const Finding& f : verdict.findings) {
    md += std::string("| ") + SeverityName(f.severity) + " | " + f.check + " | " + cell(f.summary) + " | " +
          cell(f.action) + " |\n";
  }
  return md + "\n";
}

}  // namespace

std::vector<ReportFile> CalibrationReport(const Calibration& c, const PlanarTarget& target, const Verdict* verdict) {
  double gain = 1;
  std::vector<ReportFile> files = {{kCalibrationReportFiles[0], Residuals(c, &gain)},
                                   {kCalibrationReportFiles[1], Histogram(c)},
                                   {kCalibrationReportFiles[2], Coverage(c)},
                                   {kCalibrationReportFiles[3], Uncertainty(c)},
                                   {kCalibrationReportFiles[4], ViewRms(c)}};
  std::ostringstream md;
  int used = 0;
  for (const CalibratedView& v : c.views) used += v.used ? 1 : 0;
  md << "# Calibration report\n\n"
     << "Model `" << CameraModelName(c.model) << "`, target " << target.Describe() << ", " << used << " of "
     << c.views.size() << " views, " << c.n_points << " points"
     << (c.n_outliers > 0 ? ", " + std::to_string(c.n_outliers) + " outliers dropped" : std::string()) << ".\n\n"
     << (verdict != nullptr ? VerdictMarkdown(*verdict) : std::string())
     << "- RMS reprojection error: " << N(c.rms_px) << " px\n"
     << "- pixel sigma: " << N(c.sigma_px) << " px (" << (c.sigma_estimated ? "estimated, " : "given, ")
     << c.degrees_of_freedom << " degrees of freedom = 2N - P, N = " << c.n_points << ", P = " << c.n_parameters << ")\n";
  if (c.rms_without_warp_px > 0) {
    md << "- board warp: k_x " << N(c.board_warp_mm(0)) << " +- " << N(std::sqrt(c.board_warp_covariance(0, 0)))
       << " mm, k_y " << N(c.board_warp_mm(1)) << " +- " << N(std::sqrt(c.board_warp_covariance(1, 1)))
       << " mm; RMS " << N(c.rms_without_warp_px) << " px without it\n";
  }
  md << "\n| parameter | value | 1-sigma |\n|---|---|---|\n";
  const IntrinsicParameters p = c.camera.Parameters();
  const Eigen::VectorXd sd = c.StdDev();
  for (size_t i = 0; i < c.parameters.size(); ++i) {
    md << "| " << IntrinsicParameterName(c.parameters[i]) << " | " << FormatNumber(p[c.parameters[i]], 8) << " | "
       << (!c.free[i] ? std::string("held") : c.sigma_px < kMinPixelSigmaPx ? std::string("n/a (noise-free)") : N(sd(i))) << " |\n";
  }
  md << "\nProjection uncertainty (worst direction, px):";
  for (const ProjectionUncertainty& u : c.projection_uncertainty) {
    const auto [lo, hi] = u.Range();
    md << " " << (std::isfinite(u.range_mm) ? "at " + N(u.range_mm) + " mm" : std::string("at infinity")) << " "
       << N(lo) << " .. " << N(hi) << ";";
  }
  md << "\n\n![residuals](residuals.svg)\n\n![histogram](residual_histogram.svg)\n\n![coverage](coverage.svg)\n\n"
     << "![projection uncertainty](projection_uncertainty.svg)\n\n![per-view RMS](view_rms.svg)\n";
  files.push_back({kCalibrationReportFiles[5], md.str()});
  return files;
}

std::string CalibrationViewsCsv(const Calibration& c) {
  std::ostringstream out;
  out << kCalibrationCsvHeader << "\n";
  for (const CalibratedView& v : c.views) {
    out << CsvField(v.name) << ',' << v.status << ',' << v.n_points << ',' << v.outliers.size() << ',';
    if (v.used) {
      const Attitude a = v.camera_from_target.attitude();
      const Eigen::Vector3d& t = v.camera_from_target.translation_mm;
      out << FormatNumber(v.rms_px) << ',' << FormatNumber(DegFromRad(a.azimuth_rad)) << ','
          << FormatNumber(DegFromRad(a.pitch_rad)) << ',' << FormatNumber(DegFromRad(a.roll_rad)) << ','
          << FormatNumber(t(0)) << ',' << FormatNumber(t(1)) << ',' << FormatNumber(t(2));
    } else {
      out << ",,,,,,";
    }
    out << ',' << CsvField(v.message) << "\n";
  }
  return out.str();
}

}  // namespace p4pcal
