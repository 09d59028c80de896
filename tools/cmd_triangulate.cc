// SPDX-License-Identifier: Apache-2.0
// p4pcal triangulate: 3D points, lengths and depth precision from a calibrated rig, with their
// uncertainty split into the calibration's part and the observations' part.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "cli.h"
#include "commands.h"
#include "p4pcal/analysis/triangulate.h"
#include "p4pcal/base/io.h"
#include "p4pcal/formats/rig_file.h"
#include "p4pcal/formats/triangulation_report.h"

namespace p4pcal::cli {
namespace {

constexpr const char* kCommand = "triangulate";

struct TriangulateFlags {
  std::string rig, pixels, csv, output, lengths, depths, depth_plot;
  double observation_sigma_px = 0.0;
  bool quiet = false;
};

Status ParseDepths(const std::string& text, std::vector<double>* depths) {
  for (const std::string& item : CommaItems(text)) {
    char* end = nullptr;
    const double v = std::strtod(item.c_str(), &end);
    if (item.empty() || *end != '\0' || !(v > 0) || !std::isfinite(v)) {
      return Status::Error("--depths-mm: expected positive ranges in mm separated by commas, got '" + item + "'");
    }
    depths->push_back(v);
  }
  return Status::Ok();
}

// --depth-plot: PrecisionOnAxis at 48 ranges spaced evenly in log from a third below the least asked
// range to a quarter above the greatest, the asked ones as dots.
StatusOr<std::string> DepthPlot(const RigCalibration& rig, const std::vector<double>& depths, const TriangulateOptions& options,
                                const std::vector<AxisPrecision>& asked) {
  const double lo = std::log(*std::min_element(depths.begin(), depths.end()) / 1.5);
  const double hi = std::log(*std::max_element(depths.begin(), depths.end()) * 1.25);
  std::vector<AxisPrecision> curve;
  const int n = 48;
  for (int i = 0; i < n; ++i) {
    StatusOr<AxisPrecision> a = PrecisionOnAxis(rig, std::exp(lo + (hi - lo) * i / (n - 1)), options);
    if (!a.ok()) return a.status();
    curve.push_back(*a);
  }
  return DepthPrecisionSvg(curve, asked);
}

void PrintResults(const Triangulation* t, const std::vector<MeasuredLength>& lengths, const std::vector<AxisPrecision>& axis) {
  if (t != nullptr) {
    std::printf("%-12s %12s %12s %12s %10s %10s %10s %10s %10s\n", "point", "x_mm", "y_mm", "z_mm", "sigma_x", "sigma_y",
                "sigma_z", "z_calib", "z_obs");
    for (const TriangulatedPoint& p : t->points) {
      const Eigen::Vector3d s = p.Covariance().diagonal().cwiseSqrt();
      std::printf("%-12s %12.4f %12.4f %12.4f %10.4g %10.4g %10.4g %10.4g %10.4g\n", Printable(p.name).c_str(), p.position_mm(0),
                  p.position_mm(1), p.position_mm(2), s(0), s(1), s(2), std::sqrt(p.calibration_covariance(2, 2)),
                  std::sqrt(p.observation_covariance(2, 2)));
    }
    std::printf("sigmas in mm, the calibration's part and the observations' (at %.4g px); a point's 95 %% region is "
                "k = %.3f sigma in 3D\n", t->observation_sigma_px, kPointCoverageFactor95);
  }
  for (const MeasuredLength& l : lengths) {
    std::printf("length %s-%s: %.4f mm, sigma %.4g mm (calibration %.4g, observation %.4g), U = %.4g mm (k = 2)\n",
                Printable(l.a).c_str(), Printable(l.b).c_str(), l.length_mm, l.Sigma(), l.calibration_sigma_mm,
                l.observation_sigma_mm, kLengthCoverageFactor * l.Sigma());
  }
  for (const AxisPrecision& a : axis) {
    std::printf("on the reference axis at %.0f mm (%d cameras): sigma_z %.4g mm = calibration %.4g (+) observation %.4g; "
                "the calibration's part dominates after averaging %.3g observations\n",
                a.range_mm, a.n_cameras, std::hypot(a.calibration_sigma_mm(2), a.observation_sigma_mm(2)),
                a.calibration_sigma_mm(2), a.observation_sigma_mm(2), a.observations_until_calibration_dominates);
    if (a.nearly_parallel) {
      std::fprintf(stderr, "p4pcal %s: warning: at %.0f mm the rays are nearly parallel (sigma_z above 10 %% of the range): "
                   "the first-order sigmas no longer hold\n", kCommand, a.range_mm);
    }
  }
}

void AddFlags(FlagParser* flags, TriangulateFlags* f) {
  flags->AddString("rig", &f->rig, "the rig file (calibrate --camera ... --output) (required)");
  flags->AddString("pixels", &f->pixels, "CSV with rows point,camera,x_px,y_px (two or more cameras per point)");
  flags->AddString("csv", &f->csv, "write one row per point here (mm: position, sigmas and their two parts)");
  flags->AddString("output", &f->output, "write every covariance here (YAML: per point, the points' cross covariance, lengths)");
  flags->AddString("lengths", &f->lengths, "A-B,C-D: distances between points of --pixels with their sigma (mm)", "A-B,...");
  flags->AddString("depth-plot", &f->depth_plot,
                   "with --depths-mm: an SVG of sigma_z (mm) against the range (mm) from a third below the least to a "
                   "quarter above the greatest, split as the CSV is, the asked ranges as dots",
                   "FILE.svg");
  flags->AddString("depths-mm", &f->depths, "ranges on the reference camera's axis (mm) whose sigma to give, e.g. 500,1000,2000",
                  "MM,...");
  flags->AddDouble("observation-sigma", &f->observation_sigma_px,
                  "the pixels' sigma (px per coordinate); 0: the rig's calibration sigma");
  flags->AddBool("quiet", &f->quiet, "nothing on stdout");
}

// --pixels' points and --lengths' distances between them.
Status MeasurePixels(const TriangulateFlags& f, const RigCalibration& rig, const TriangulateOptions& options, std::optional<Triangulation>* t,
                     std::vector<MeasuredLength>* lengths) {
  StatusOr<std::vector<RigObservation>> observations = LoadRigObservationsCsv(f.pixels);
  if (!observations.ok()) return observations.status();
  StatusOr<Triangulation> done = Triangulate(rig, *observations, options);
  if (!done.ok()) return done.status().WithContext(f.pixels);
  *t = std::move(*done);
  for (const std::string& item : CommaItems(f.lengths)) {
    const size_t dash = item.find('-');
    StatusOr<MeasuredLength> l = dash == std::string::npos ? StatusOr<MeasuredLength>(Status::Error("expected A-B"))
                                                           : LengthBetween(**t, item.substr(0, dash), item.substr(dash + 1));
    if (!l.ok()) return Status::Error("--lengths " + item + ": " + l.status().message());
    lengths->push_back(*l);
  }
  return Status::Ok();
}

}  // namespace

int RunTriangulate(const std::vector<std::string>& args) {
  TriangulateFlags f;
  FlagParser flags(kCommand,
                   "3D points from their pixels in two or more cameras of a calibrated rig (calibrate --camera's\n"
                   "rig file), in the reference camera's frame (mm), each with its covariance split into the\n"
                   "calibration's part (the rig's joint covariance: the same for every later measurement, it does\n"
                   "not average out and it correlates the points) and the observations' part (--observation-sigma,\n"
                   "independent per observation). docs/rig.md.\n"
                   "Exit status: 0 done; 1 bad input (the file, line, point or camera named); 2 bad flags.");
  AddFlags(&flags, &f);
  if (Status s = flags.Parse(args); !s.ok()) return Fail(kCommand, s.message(), kExitUsage);
  if (flags.help_requested()) return flags.PrintHelp();
  if (f.rig.empty()) return Fail(kCommand, "--rig is required (see p4pcal triangulate --help)", kExitUsage);
  if (f.pixels.empty() && f.depths.empty()) return Fail(kCommand, "give --pixels, --depths-mm or both", kExitUsage);
  if (!f.lengths.empty() && f.pixels.empty()) return Fail(kCommand, "--lengths: goes with --pixels", kExitUsage);
  if (!f.csv.empty() && f.pixels.empty()) return Fail(kCommand, "--csv: goes with --pixels", kExitUsage);
  if (!f.depth_plot.empty() && f.depths.empty()) return Fail(kCommand, "--depth-plot: goes with --depths-mm", kExitUsage);
  TriangulateOptions options;
  options.observation_sigma_px = f.observation_sigma_px;
  if (Status s = options.Validate(); !s.ok()) return Fail(kCommand, "--observation-sigma: expected 0 or a positive number of px", kExitUsage);
  std::vector<double> depths;
  if (Status s = ParseDepths(f.depths, &depths); !s.ok()) return Fail(kCommand, s.message(), kExitUsage);
  std::vector<NamedFile> outputs;
  if (!f.csv.empty()) outputs.push_back({"--csv", f.csv});
  if (!f.output.empty()) outputs.push_back({"--output", f.output});
  if (!f.depth_plot.empty()) outputs.push_back({"--depth-plot", f.depth_plot});
  if (Status s = CheckOutputFiles({{"--rig", f.rig}, {"--pixels", f.pixels}}, outputs); !s.ok()) return Fail(kCommand, s.message(), kExitFailure);
  StatusOr<RigCalibration> rig = LoadRigFile(f.rig);
  if (!rig.ok()) return Fail(kCommand, rig.status().message(), kExitFailure);
  if (rig->conditional) std::fprintf(stderr, "p4pcal %s: warning: %s: %s\n", kCommand, f.rig.c_str(), rig->note.c_str());
  std::optional<Triangulation> t;
  std::vector<MeasuredLength> lengths;
  if (!f.pixels.empty()) {
    if (Status st = MeasurePixels(f, *rig, options, &t, &lengths); !st.ok()) return Fail(kCommand, st.message(), kExitFailure);
  }
  std::vector<AxisPrecision> axis;
  for (double range : depths) {
    StatusOr<AxisPrecision> a = PrecisionOnAxis(*rig, range, options);
    if (!a.ok()) return Fail(kCommand, "--depths-mm: " + a.status().message(), kExitFailure);
    axis.push_back(*a);
  }
  std::vector<std::pair<std::string, std::string>> files;
  if (!f.depth_plot.empty()) {
    StatusOr<std::string> svg = DepthPlot(*rig, depths, options, axis);
    if (!svg.ok()) return Fail(kCommand, "--depth-plot: " + svg.status().message(), kExitFailure);
    files.emplace_back(f.depth_plot, *svg);
  }
  if (!f.csv.empty()) files.emplace_back(f.csv, TriangulationCsv(*t));
  if (!f.output.empty()) files.emplace_back(f.output, TriangulationYaml(t ? *t : Triangulation{}, lengths, axis));
  if (Status s = WriteFilesAtomically(files); !s.ok()) return Fail(kCommand, s.message(), kExitFailure);
  if (!f.quiet) PrintResults(t ? &*t : nullptr, lengths, axis);
  return kExitOk;
}

}  // namespace p4pcal::cli
