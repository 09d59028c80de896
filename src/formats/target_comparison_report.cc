// SPDX-License-Identifier: Apache-2.0
#include "p4pcal/formats/target_comparison_report.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

#include "p4pcal/analysis/design.h"
#include "p4pcal/base/io.h"

#include "formats/svg_plot.h"

namespace p4pcal {

namespace {

// Least-squares slope of log(y) against log(x).
double LogSlope(const std::vector<double>& x, const std::vector<double>& y) {
  double sx = 0, sy = 0, sxx = 0, sxy = 0;
  const double n = static_cast<double>(x.size());
  for (size_t i = 0; i < x.size(); ++i) {
    const double lx = std::log(x[i]), ly = std::log(y[i]);
    sx += lx;
    sy += ly;
    sxx += lx * lx;
    sxy += lx * ly;
  }
  return (n * sxy - sx * sy) / (n * sxx - sx * sx);
}

// One group's table rows, and its slopes of log sigma against log n per estimator.
void GroupSection(const TargetComparison& c, const std::string& group, std::ostringstream& md,
                  std::ostringstream& slopes) {
  md << "## " << (group.empty() ? "targets" : internal::EscapeMarkdown(group)) << "\n\n"
     << "| n | target | extent mm | estimator | azimuth pred | azimuth MC | pitch pred | pitch MC | roll pred | roll MC |\n"
     << "|---|---|---|---|---|---|---|---|---|---|\n";
  std::map<int, std::vector<double>> n_of, az_of, pitch_of;
  for (const TargetComparisonEntry& e : c.entries) {
    if (e.group != group) continue;
    for (size_t k = 0; k < e.rows.size(); ++k) {
      const SimulationRow& r = e.rows[k];
      char line[512];
      std::snprintf(line, sizeof(line), "| %d | %s | %.0f x %.0f | %s | %.5f | %.5f | %.5f | %.5f | %.5f | %.5f |\n",
                    e.target.size(), internal::EscapeMarkdown(e.target.Describe()).c_str(), e.extent_mm(0), e.extent_mm(1),
                    EstimatorName(r.estimator), DegFromRad(r.predicted(0)), DegFromRad(r.std_dev(0)),
                    DegFromRad(r.predicted(1)), DegFromRad(r.std_dev(1)), DegFromRad(r.predicted(2)),
                    DegFromRad(r.std_dev(2)));
      md << line;
      n_of[static_cast<int>(k)].push_back(e.target.size());
      az_of[static_cast<int>(k)].push_back(r.predicted(0));
      pitch_of[static_cast<int>(k)].push_back(r.predicted(1));
    }
  }
  md << "\n";
  for (const auto& [k, ns] : n_of) {
    if (ns.size() < 2) continue;
    char line[256];
    std::snprintf(line, sizeof(line), "- %s, %s: sigma ~ n^%.2f (azimuth), n^%.2f (pitch)\n",
                  internal::EscapeMarkdown(group).c_str(),
                  EstimatorName(c.entries.front().rows[k].estimator), LogSlope(ns, az_of[k]), LogSlope(ns, pitch_of[k]));
    slopes << line;
  }
}

}  // namespace

namespace {

// The figure's log10 coordinates: x = log10(n), y = log10(sigma in deg); the range of every
// predicted and Monte Carlo sigma plotted, with a margin.
internal::SvgFigure ComparisonFigure(const TargetComparison& comparison, const std::string& design_name, double* y0,
                                     double* y1) {
  double lo = 1e300, hi = 0, n_lo = 1e300, n_hi = 0;
  for (const TargetComparisonEntry& e : comparison.entries) {
    n_lo = std::min<double>(n_lo, e.target.size());
    n_hi = std::max<double>(n_hi, e.target.size());
    for (const SimulationRow& r : e.rows) {
      for (int q : {0, 1, 2}) {
        lo = std::min({lo, DegFromRad(r.predicted(q)), DegFromRad(r.std_dev(q))});
        hi = std::max({hi, DegFromRad(r.predicted(q)), DegFromRad(r.std_dev(q))});
      }
    }
  }
  internal::SvgFigure figure(560, 380, "1-sigma attitude error against the number of points, " + design_name);
  *y0 = std::log10(std::max(lo, 1e-12)) - 0.15;
  *y1 = std::log10(std::max(hi, 1e-12)) + 0.15;
  figure.SetRange(std::log10(n_lo) - 0.08, std::log10(n_hi) + 0.08, *y0, *y1, false);
  return figure;
}

// The log axes' ticks: x at every n the design has, y at 1-2-5 of each decade (deg), with grid lines.
void LogAxes(const TargetComparison& comparison, const std::string& x_label, internal::SvgFigure* figure,
             double y0, double y1) {
  std::vector<int> ns;
  for (const TargetComparisonEntry& e : comparison.entries) ns.push_back(e.target.size());
  std::sort(ns.begin(), ns.end());
  ns.erase(std::unique(ns.begin(), ns.end()), ns.end());
  internal::SvgFigure::Ticks x_ticks;
  for (int n : ns) x_ticks.emplace_back(std::log10(n), std::to_string(n));
  figure->Axes(x_ticks, internal::LogTicks(y0, y1), x_label, "1-sigma (deg, log scale)");
}

}  // namespace

std::string TargetComparisonSvg(const TargetComparison& comparison, const std::string& design_name) {
  const std::vector<TargetComparisonEntry>& entries = comparison.entries;
  double figure_y0 = 0, figure_y1 = 0;
  internal::SvgFigure figure = ComparisonFigure(comparison, design_name, &figure_y0, &figure_y1);
  static const char* const kColours[] = {"#1f77b4", "#d62728", "#2ca02c", "#9467bd", "#ff7f0e", "#8c564b"};
  static const char* const kNames[3] = {"azimuth", "pitch", "roll"};
  std::vector<std::array<std::string, 3>> legend;
  int series = 0;
  for (const std::string& group : comparison.groups) {
    for (int q : {0, 1, 2}) {
      const std::string colour = kColours[series++ % 6];
      for (size_t est = 0; est < entries.front().rows.size(); ++est) {
        const Estimator e = entries.front().rows[est].estimator;
        if (e != Estimator::kPaper && e != Estimator::kRefined) continue;
        std::vector<Eigen::Vector2d> line;
        for (const TargetComparisonEntry& en : entries) {
          if (en.group != group) continue;
          line.emplace_back(std::log10(en.target.size()), std::log10(DegFromRad(en.rows[est].predicted(q))));
          if (e == Estimator::kRefined) {
            figure.Dot(line.back()(0), std::log10(DegFromRad(en.rows[est].std_dev(q))), 3, colour);
          }
        }
        figure.Polyline(line, colour, e == Estimator::kPaper ? 1.0 : 1.8);
      }
      legend.push_back({colour, std::string(kNames[q]) + ", " + group, "line"});
    }
  }
  LogAxes(comparison, "points n (log scale); thick: refined covariance, thin: paper budget, dots: refined Monte Carlo",
          &figure, figure_y0, figure_y1);
  figure.Legend(legend);
  return figure.Finish();
}

std::string TargetComparisonMarkdown(const TargetComparison& c, const std::string& design_name,
                                     const std::string& generated_by, const std::string& plot_file) {
  const SystemDesign& d = c.design;
  const Attitude& a = d.attitudes.front();
  std::ostringstream md;
  md << "# Beyond four points\n\n"
     << "Generated by " << internal::MarkdownCode(generated_by) << "; do not edit by hand.\n\n"
     << "How the attitude precision of one view grows with the number of coplanar points. Camera, "
        "distance and noise of the design "
     << internal::MarkdownCode(design_name) << ": f = " << FormatNumber(d.camera.fx_px, 6) << " px, T = ("
     << d.translation_mm.transpose().format(Eigen::IOFormat(6, 0, ", ")) << ") mm, attitude ("
     << FormatNumber(DegFromRad(a.azimuth_rad), 6) << ", " << FormatNumber(DegFromRad(a.pitch_rad), 6) << ", "
     << FormatNumber(DegFromRad(a.roll_rad), 6) << ") deg, Gaussian image noise "
     << FormatNumber(d.errors.image_noise_px) << " px, " << c.trials << " Monte Carlo trials per target and estimator. "
     << "Predicted: the first-order budget of seed eq. 13 extended to n points (`paper`, "
        "`closed_form`) and the Jacobian covariance sigma^2 (J^T J)^-1 (`refined`, the Cramer-Rao "
        "bound). MC: the measured standard deviation.\n\n";
  std::ostringstream slopes;
  for (const std::string& g : c.groups) GroupSection(c, g, md, slopes);
  md << "## Scaling\n\nLeast-squares slopes of log sigma (predicted) against log n:\n\n" << slopes.str()
     << "\nA slope of -0.5 is what averaging independent noise over equally useful points gives. "
        "At a fixed extent the gain is slower: interior points have less leverage than the "
        "corners, which carry most of the information. A steeper slope means the added points "
        "also add extent. Azimuth, a rotation in the target plane, is set by the points' spread "
        "across the image; pitch (about X) and roll (about Y) are set by perspective, the "
        "difference in depth across the target, and so by its extent in Y and in X respectively: "
        "a board shorter in one direction loses precision about that axis whatever its point "
        "count. Where Monte Carlo exceeds the prediction (the smallest targets) the errors are "
        "no longer small and the first-order model no longer holds.\n\n";
  if (!plot_file.empty()) md << "![sigma against n](" << plot_file << ")\n";
  return md.str();
}

}  // namespace p4pcal
