// SPDX-License-Identifier: Apache-2.0
#include "p4pcal/formats/calibration_report.h"

#include <array>
#include <cmath>
#include <regex>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

#include "p4pcal/analysis/verdict.h"
#include "p4pcal/base/attitude.h"
#include "p4pcal/base/camera.h"
#include "p4pcal/base/io.h"
#include "p4pcal/base/target.h"
#include "p4pcal/calibration/calibrate.h"
#include "p4pcal/estimators/refine.h"
#include "formats/calibration_figures.h"
#include "formats/svg_plot.h"

namespace p4pcal {
namespace {

std::string N(double v) { return FormatNumber(v, 5); }

struct Figure {
  std::string file, caption, svg;
};

std::vector<Figure> Figures(const Calibration& c, const PlanarTarget& target) {
  using namespace internal;
  const double flag = VerdictOptions{}.view_rms_factor;
  return {{kCalibrationReportFiles[0], "Residuals of every view over the image, coloured by length", ResidualsFigure(c)},
          {kCalibrationReportFiles[1], "Residuals of the views with the largest RMS", WorstViewsFigure(c)},
          {kCalibrationReportFiles[2], "Residual distribution against the Gaussian the covariance assumes", HistogramFigure(c)},
          {kCalibrationReportFiles[3], "Coverage of the image by the observations", CoverageFigure(c)},
          {kCalibrationReportFiles[4], "Projection uncertainty at the working range", UncertaintyFigure(c, c.projection_uncertainty.front())},
          {kCalibrationReportFiles[5], "Projection uncertainty at infinity", UncertaintyFigure(c, c.projection_uncertainty.back())},
          c.camera.spline ? Figure{kCalibrationReportFiles[6], "Splined correction, and where observations constrain its knots",
                                   SplineCorrectionFigure(c)}
                          : Figure{kCalibrationReportFiles[6], "Lens distortion", DistortionFigure(c)},
          {kCalibrationReportFiles[7], "RMS per view", ViewRmsFigure(c, flag)},
          {kCalibrationReportFiles[8], "Residual pattern: the mean residual per image cell, which the residual_pattern check tests",
           ResidualPatternFigure(c)},
          {kCalibrationReportFiles[9], "The board poses in the camera frame", BoardPosesFigure(c, target)},
          {kCalibrationReportFiles[10], "Residual directions: random where the model fits, coherent regions where it does not",
           ResidualDirectionFigure(c)}};
}

// The key numbers, as (label, value) rows.
std::vector<std::pair<std::string, std::string>> KeyNumbers(const Calibration& c, const PlanarTarget& target) {
  int used = 0;
  for (const CalibratedView& v : c.views) used += v.used ? 1 : 0;
  std::vector<std::pair<std::string, std::string>> rows = {
      {"model", CameraModelName(c.model)},
      {"target", target.Describe()},
      {"views used", std::to_string(used) + " of " + std::to_string(c.views.size())},
      {"points", std::to_string(c.n_points) + (c.n_outliers > 0 ? " (" + std::to_string(c.n_outliers) + " outliers dropped)" : "")},
      {"RMS reprojection error", N(c.rms_px) + " px"},
      {"pixel sigma", N(c.sigma_px) + " px (" + (c.sigma_estimated ? "estimated, " : "given, ") +
                          std::to_string(c.degrees_of_freedom) + " degrees of freedom = 2N - P, N = " +
                          std::to_string(c.n_points) + ", P = " + std::to_string(c.n_parameters) + ")"}};
  if (c.rms_without_warp_px > 0) {
    rows.emplace_back("board warp", "k_x " + N(c.board_warp_mm(0)) + " +- " + N(std::sqrt(c.board_warp_covariance(0, 0))) +
                                        " mm, k_y " + N(c.board_warp_mm(1)) + " +- " +
                                        N(std::sqrt(c.board_warp_covariance(1, 1))) + " mm; RMS " +
                                        N(c.rms_without_warp_px) + " px without it");
  }
  for (const ProjectionUncertainty& u : c.projection_uncertainty) {
    const auto [lo, hi] = u.Range();
    rows.emplace_back("projection uncertainty " + (std::isfinite(u.range_mm) ? "at " + N(u.range_mm) + " mm" : std::string("at infinity")),
                      N(lo) + " .. " + N(hi) + " px (worst direction)");
  }
  return rows;
}

// (name, value, 1-sigma) per parameter of the model.
std::vector<std::array<std::string, 3>> ParameterRows(const Calibration& c) {
  std::vector<std::array<std::string, 3>> rows;
  const IntrinsicParameters p = c.camera.Parameters();
  const Eigen::VectorXd sd = c.StdDev();
  for (size_t i = 0; i < c.parameters.size(); ++i) {
    rows.push_back({IntrinsicParameterName(c.parameters[i], c.camera.lens), FormatNumber(p[c.parameters[i]], 8),
                    !c.free[i] ? std::string("held") : c.sigma_px < kMinPixelSigmaPx ? std::string("n/a (noise-free)") : N(sd(i))});
  }
  return rows;
}

std::string Markdown(const Calibration& c, const PlanarTarget& target, const Verdict* verdict,
                     const std::vector<Figure>& figures) {
  std::ostringstream md;
  md << "# Calibration report\n\n";
  if (verdict != nullptr) {
    md << "## Verdict: " << internal::EscapeMarkdown(verdict->headline) << "\n\n| severity | check | finding | action |\n|---|---|---|---|\n";
    for (const Finding& f : verdict->findings) {
      md << "| " << SeverityName(f.severity) << " | " << f.name() << " | " << internal::EscapeMarkdown(f.summary) << " | "
         << internal::EscapeMarkdown(f.action) << " |\n";
    }
    md << "\n";
  }
  md << "## Key numbers\n\n";
  for (const auto& [label, value] : KeyNumbers(c, target)) {
    md << "- " << internal::EscapeMarkdown(label) << ": " << internal::EscapeMarkdown(value) << "\n";
  }
  md << "\n| parameter | value | 1-sigma |\n|---|---|---|\n";
  for (const auto& [name, value, sigma] : ParameterRows(c)) md << "| " << name << " | " << value << " | " << sigma << " |\n";
  md << "\n## Figures\n\nreport.html shows them inline, with the per-view table.\n\n";
  for (const Figure& f : figures) md << "![" << internal::EscapeMarkdown(f.caption) << "](" << f.file << ")\n\n";
  return md.str();
}

// Escaped text with each flag and its value ("--model opencv8", "--outlier-sigma 4") in a code
// span that does not wrap: a line broken inside one reads as two words, or after "--" as none.
std::string HtmlWithFlags(const std::string& text) {
  static const std::regex flag("--[a-z][a-z0-9-]*( [A-Za-z0-9_.:]+)?");
  const std::string escaped = internal::EscapeXml(text);
  return std::regex_replace(escaped, flag, "<code class=\"flag\">$&</code>");
}

std::string Html(const Calibration& c, const PlanarTarget& target, const Verdict* verdict, const std::vector<Figure>& figures) {
  using internal::EscapeXml;
  std::ostringstream h;
  h << "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n<title>p4pcal calibration report</title>\n"
    << "<style>body{font-family:sans-serif;max-width:1100px;margin:2em auto;padding:0 1em;color:#222}"
    << "table{border-collapse:collapse;margin:1em 0}td,th{border:1px solid #ccc;padding:3px 8px;text-align:left;"
    << "vertical-align:top}th{background:#f2f2f2}.ok{color:#2a7d2a}.warning{color:#b36b00}.failure{color:#c62828}"
    << "#verdict .headline{font-size:1.2em;font-weight:bold}figure{margin:1.5em 0}figure svg{max-width:100%;height:auto}"
    << "code.flag{white-space:nowrap}"
    << "</style>\n</head>\n<body>\n<h1>Calibration report</h1>\n";
  if (verdict != nullptr) {
    h << "<section id=\"verdict\">\n<h2>Verdict</h2>\n<p class=\"headline " << SeverityName(verdict->severity()) << "\">"
      << HtmlWithFlags(verdict->headline) << "</p>\n<table>\n<tr><th>severity</th><th>check</th><th>finding</th><th>action</th></tr>\n";
    for (const Finding& f : verdict->findings) {
      h << "<tr><td class=\"" << SeverityName(f.severity) << "\">" << SeverityName(f.severity) << "</td><td>" << f.name()
        << "</td><td>" << HtmlWithFlags(f.summary) << "</td><td>" << HtmlWithFlags(f.action) << "</td></tr>\n";
    }
    h << "</table>\n</section>\n";
  }
  h << "<section id=\"numbers\">\n<h2>Key numbers</h2>\n<table>\n";
  for (const auto& [label, value] : KeyNumbers(c, target)) h << "<tr><th>" << EscapeXml(label) << "</th><td>" << EscapeXml(value) << "</td></tr>\n";
  h << "</table>\n<table>\n<tr><th>parameter</th><th>value</th><th>1-sigma</th></tr>\n";
  for (const auto& [name, value, sigma] : ParameterRows(c)) h << "<tr><td>" << name << "</td><td>" << value << "</td><td>" << sigma << "</td></tr>\n";
  h << "</table>\n</section>\n<section id=\"figures\">\n<h2>Figures</h2>\n";
  for (const Figure& f : figures) {
    h << "<figure id=\"" << f.file.substr(0, f.file.find('.')) << "\">\n" << f.svg << "<figcaption>" << EscapeXml(f.caption)
      << " (" << f.file << ")</figcaption>\n</figure>\n";
  }
  h << "</section>\n<section id=\"views\">\n<h2>Views</h2>\n<table>\n<tr><th>view</th><th>status</th><th>points</th>"
    << "<th>RMS (px)</th><th>outliers</th><th>message</th></tr>\n";
  for (const CalibratedView& v : c.views) {
    h << "<tr><td>" << EscapeXml(v.name) << "</td><td>" << EscapeXml(v.StatusName()) << "</td><td>" << v.n_points << "</td><td>"
      << (v.used ? N(v.rms_px) : std::string()) << "</td><td>" << v.outliers.size() << "</td><td>" << EscapeXml(v.message)
      << "</td></tr>\n";
  }
  h << "</table>\n</section>\n</body>\n</html>\n";
  return h.str();
}

}  // namespace

std::vector<ReportFile> CalibrationReport(const Calibration& c, const PlanarTarget& target, const Verdict* verdict) {
  const std::vector<Figure> figures = Figures(c, target);
  std::vector<ReportFile> files;
  for (const Figure& f : figures) files.push_back({f.file, f.svg});
  files.push_back({kCalibrationReportFiles[11], Markdown(c, target, verdict, figures)});
  files.push_back({kCalibrationReportFiles[12], Html(c, target, verdict, figures)});
  return files;
}

std::vector<TableColumn> CalibrationViewColumns() {
  return DocumentedColumns(kCalibrationCsvHeader,
                           {"the image (or view) name", "ok, the detection's status, or not_used (message says why)",
                            "points used in the final solve", "points dropped as outliers",
                            "RMS reprojection error over the points used, px (None: not used)",
                            "the view's camera_from_target azimuth, deg", "pitch, deg", "roll, deg",
                            "translation x, mm", "translation y, mm", "translation z, mm",
                            "why a view was not used, or empty"});
}

Table CalibrationViewCells(const Calibration& c) {
  Table table{ColumnsOfHeader(kCalibrationCsvHeader), {}};
  for (const CalibratedView& v : c.views) {
    std::vector<Cell> row(table.columns.size());
    row[0] = v.name;
    row[1] = v.StatusName();
    row[2] = static_cast<long long>(v.n_points);
    row[3] = static_cast<long long>(v.outliers.size());
    if (v.used) {
      const Attitude a = v.camera_from_target.attitude();
      const Eigen::Vector3d& t = v.camera_from_target.translation_mm;
      const double values[7] = {v.rms_px, DegFromRad(a.azimuth_rad), DegFromRad(a.pitch_rad), DegFromRad(a.roll_rad),
                                t(0), t(1), t(2)};
      for (int i = 0; i < 7; ++i) row[4 + i] = Number{values[i]};
    }
    row[11] = v.message;
    table.rows.push_back(std::move(row));
  }
  return table;
}

std::string CalibrationViewsCsv(const Calibration& c) { return CsvText(CalibrationViewCells(c)); }

}  // namespace p4pcal
