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
  md << "## " << (group.empty() ? "targets" : group) << "\n\n"
     << "| n | target | extent mm | estimator | azimuth pred | azimuth MC | pitch pred | pitch MC | roll pred | roll MC |\n"
     << "|---|---|---|---|---|---|---|---|---|---|\n";
  std::map<int, std::vector<double>> n_of, az_of, pitch_of;
  for (const TargetComparisonEntry& e : c.entries) {
    if (e.group != group) continue;
    for (size_t k = 0; k < e.rows.size(); ++k) {
      const SimulationRow& r = e.rows[k];
      char line[512];
      std::snprintf(line, sizeof(line), "| %d | %s | %.0f x %.0f | %s | %.5f | %.5f | %.5f | %.5f | %.5f | %.5f |\n",
                    e.target.size(), e.target.Describe().c_str(), e.extent_mm(0), e.extent_mm(1),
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
    std::snprintf(line, sizeof(line), "- %s, %s: sigma ~ n^%.2f (azimuth), n^%.2f (pitch)\n", group.c_str(),
                  EstimatorName(c.entries.front().rows[k].estimator), LogSlope(ns, az_of[k]), LogSlope(ns, pitch_of[k]));
    slopes << line;
  }
}

}  // namespace

namespace {

// Log-log axes of the plot: n from 3 to 150 across, sigma (deg) from lo to hi up.
struct LogAxes {
  double lo = 1, hi = 10;
  double w = 760, h = 480, left = 70, right = 220, top = 36, bottom = 50;
  double X(double n) const { return left + (std::log(n) - std::log(3.0)) / (std::log(150.0) - std::log(3.0)) * (w - left - right); }
  double Y(double s) const { return top + (std::log(hi) - std::log(s)) / (std::log(hi) - std::log(lo)) * (h - top - bottom); }
};

// The range of every predicted and Monte Carlo sigma of azimuth and pitch, deg, with a margin.
LogAxes AxesFor(const std::vector<TargetComparisonEntry>& entries) {
  double lo = 1e9, hi = 0;
  for (const TargetComparisonEntry& e : entries) {
    for (const SimulationRow& r : e.rows) {
      for (int q : {0, 1}) {
        lo = std::min({lo, r.predicted(q), r.std_dev(q)});
        hi = std::max({hi, r.predicted(q), r.std_dev(q)});
      }
    }
  }
  LogAxes axes;
  axes.lo = DegFromRad(lo) / 1.5;
  axes.hi = DegFromRad(hi) * 1.5;
  return axes;
}

// The title, the grid lines at n = 4 .. 150 and at 1-2-5 decades of sigma, and their labels.
void DrawAxes(const LogAxes& a, std::ostringstream& svg) {
  svg << "<svg xmlns='http://www.w3.org/2000/svg' width='" << a.w << "' height='" << a.h
      << "' font-family='sans-serif' font-size='12'>\n<rect width='100%' height='100%' fill='white'/>\n";
  svg << "<text x='" << a.left << "' y='14'>1-sigma attitude error (deg) against number of points</text>\n"
      << "<text x='" << a.left << "' y='27' font-size='10'>lines: refined covariance; dashed: paper "
         "budget; dots: refined Monte Carlo</text>\n";
  for (double n : {4.0, 9.0, 25.0, 54.0, 88.0, 150.0}) {
    svg << "<line x1='" << a.X(n) << "' y1='" << a.top << "' x2='" << a.X(n) << "' y2='" << a.h - a.bottom
        << "' stroke='#ddd'/><text x='" << a.X(n) - 8 << "' y='" << a.h - a.bottom + 16 << "'>" << n << "</text>\n";
  }
  for (double s = std::pow(10.0, std::floor(std::log10(a.lo))); s < a.hi; s *= 10) {
    for (double m : {1.0, 2.0, 5.0}) {
      const double v = s * m;
      if (v < a.lo || v > a.hi) continue;
      svg << "<line x1='" << a.left << "' y1='" << a.Y(v) << "' x2='" << a.w - a.right << "' y2='" << a.Y(v)
          << "' stroke='#ddd'/><text x='4' y='" << a.Y(v) + 4 << "'>" << FormatNumber(v, 3) << "</text>\n";
    }
  }
  svg << "<text x='" << (a.w - a.right) / 2 << "' y='" << a.h - 12 << "'>points n</text>\n";
}

}  // namespace

std::string TargetComparisonSvg(const TargetComparison& comparison) {
  const std::vector<TargetComparisonEntry>& entries = comparison.entries;
  const std::vector<std::string>& groups = comparison.groups;
  const LogAxes axes = AxesFor(entries);
  const char* colors[] = {"#1f77b4", "#d62728", "#2ca02c", "#9467bd"};
  std::ostringstream svg;
  DrawAxes(axes, svg);
  int legend = 0;
  for (size_t g = 0; g < groups.size(); ++g) {
    for (int q : {0, 1}) {
      const char* name = q == 0 ? "azimuth" : "pitch";
      for (size_t est = 0; est < entries.front().rows.size(); ++est) {
        const Estimator e = entries.front().rows[est].estimator;
        if (e != Estimator::kPaper && e != Estimator::kRefined) continue;
        std::ostringstream path;
        for (const TargetComparisonEntry& en : entries) {
          if (en.group != groups[g]) continue;
          path << (path.tellp() == 0 ? "M" : " L") << axes.X(en.target.size()) << " "
               << axes.Y(DegFromRad(en.rows[est].predicted(q)));
        }
        svg << "<path d='" << path.str() << "' fill='none' stroke='" << colors[(2 * g + q) % 4]
            << "' stroke-width='1.5'" << (e == Estimator::kPaper ? " stroke-dasharray='5,4'" : "") << "/>\n";
        if (e == Estimator::kRefined) {
          for (const TargetComparisonEntry& en : entries) {
            if (en.group != groups[g]) continue;
            svg << "<circle cx='" << axes.X(en.target.size()) << "' cy='" << axes.Y(DegFromRad(en.rows[est].std_dev(q)))
                << "' r='3' fill='" << colors[(2 * g + q) % 4] << "'/>\n";
          }
        }
      }
      svg << "<text x='" << axes.w - axes.right + 10 << "' y='" << axes.top + 20 + 18 * legend++ << "' fill='"
          << colors[(2 * g + q) % 4] << "'>" << name << ", " << groups[g] << "</text>\n";
    }
  }
  svg << "</svg>\n";
  return svg.str();
}



std::string TargetComparisonMarkdown(const TargetComparison& c, const std::string& design_name,
                                     const std::string& generated_by, const std::string& plot_file) {
  const SystemDesign& d = c.design;
  const Attitude& a = d.attitudes.front();
  std::ostringstream md;
  md << "# Beyond four points\n\n"
     << "Generated by " << generated_by << "; do not edit by hand.\n\n"
     << "How the attitude precision of one view grows with the number of coplanar points. Camera, "
        "distance and noise of the design "
     << design_name << ": f = " << FormatNumber(d.camera.fx_px, 6) << " px, T = ("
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
