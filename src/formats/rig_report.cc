// SPDX-License-Identifier: Apache-2.0
#include "p4pcal/formats/rig_report.h"

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include <Eigen/Eigenvalues>

#include "p4pcal/base/attitude.h"
#include "p4pcal/base/io.h"
#include "p4pcal/formats/triangulation_report.h"
#include "formats/svg_plot.h"

namespace p4pcal {
namespace {

constexpr const char* kColours[] = {"#1f77b4", "#d62728", "#2ca02c", "#9467bd", "#ff7f0e", "#8c564b"};

// A view of the reference frame: the two axes it draws (0 x, 1 y, 2 z) and their names.
struct Plane {
  int a, b;
  const char* name;
  const char* a_label;
  const char* b_label;
};

// The ellipse {y : y^T S^-1 y <= k^2} of a 2 x 2 covariance S, `magnified`, around `at`.
std::vector<Eigen::Vector2d> Ellipse(const Eigen::Matrix2d& s, double k, double magnified, const Eigen::Vector2d& at) {
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d> eigen(s);
  const Eigen::Matrix2d axes = eigen.eigenvectors() * eigen.eigenvalues().cwiseMax(0).cwiseSqrt().asDiagonal();
  std::vector<Eigen::Vector2d> out;
  for (int i = 0; i <= 48; ++i) {
    const double t = 2 * M_PI * i / 48;
    out.push_back(at + k * magnified * axes * Eigen::Vector2d(std::cos(t), std::sin(t)));
  }
  return out;
}

// The magnification that makes the largest 95 % ellipse about a twentieth of the rig's span (1 when
// they are that large already), rounded down to 1, 2 or 5 times a power of ten.
double Magnification(const RigCalibration& rig, double span) {
  double largest = 0;
  for (size_t c = 1; c < rig.names.size(); ++c) {
    largest = std::max(largest, kPointCoverageFactor95 * std::sqrt(rig.CentreCovariance(static_cast<int>(c)).eigenvalues().real().maxCoeff()));
  }
  if (!(largest > 0)) return 1;
  return std::max(1.0, internal::RoundDown125(span / 20 / largest));
}

std::string RigFigure(const RigCalibration& rig, const Plane& plane) {
  std::vector<Eigen::Vector3d> shown;
  for (size_t c = 0; c < rig.names.size(); ++c) shown.push_back(rig.Centre(static_cast<int>(c)));
  for (const Pose& frame : rig.reference_from_target) shown.push_back(frame.translation_mm);
  Eigen::Vector2d lo = Eigen::Vector2d::Constant(1e300), hi = -lo;
  for (const Eigen::Vector3d& p : shown) {
    const Eigen::Vector2d q(p(plane.a), p(plane.b));
    lo = lo.cwiseMin(q), hi = hi.cwiseMax(q);
  }
  const double span = std::max((hi - lo).maxCoeff(), 1.0), pad = 0.08 * span;
  const double magnified = Magnification(rig, span);
  // Equal scales on both axes: the plot area's aspect near the data's, the range widened to fill it.
  const double extent_a = hi(0) - lo(0) + 2 * pad, extent_b = hi(1) - lo(1) + 2 * pad;
  const double width = 560, height = std::clamp(width * extent_b / extent_a, 200.0, 560.0);
  const double scale = std::min(width / extent_a, height / extent_b);  // SVG px per mm
  const double half_a = width / scale / 2, half_b = height / scale / 2;
  const Eigen::Vector2d mid = 0.5 * (lo + hi);
  internal::SvgFigure figure(width, height,
                             std::string("the rig ") + plane.name + ": centres, 95 % ellipses x" + FormatNumber(magnified, 3) +
                                 ", optical axes, boards (grey)");
  figure.SetRange(mid(0) - half_a, mid(0) + half_a, mid(1) - half_b, mid(1) + half_b, plane.b == 1);
  figure.Axes(plane.a_label, plane.b_label);
  for (const Pose& frame : rig.reference_from_target) figure.Dot(frame.translation_mm(plane.a), frame.translation_mm(plane.b), 2, "#bbbbbb");
  std::vector<std::array<std::string, 3>> legend;
  for (size_t c = 0; c < rig.names.size(); ++c) {
    const int ci = static_cast<int>(c);
    const std::string colour = kColours[c % 6];
    const Eigen::Vector3d centre = rig.Centre(ci);
    const Eigen::Vector3d axis = rig.camera_from_reference[c].rotation.transpose() * Eigen::Vector3d::UnitZ() * span / 10;
    const Eigen::Vector2d at(centre(plane.a), centre(plane.b));
    figure.Line(at(0), at(1), at(0) + axis(plane.a), at(1) + axis(plane.b), colour, 1.5);
    figure.Dot(at(0), at(1), 3, colour);
    const Eigen::Matrix3d cov = rig.CentreCovariance(ci);
    Eigen::Matrix2d s;
    s << cov(plane.a, plane.a), cov(plane.a, plane.b), cov(plane.b, plane.a), cov(plane.b, plane.b);
    if (c > 0) figure.Polyline(Ellipse(s, kPointCoverageFactor95, magnified, at), colour, 1.2);
    legend.push_back({colour, rig.names[c], "dot"});
  }
  figure.Legend(legend);
  return figure.Finish();
}

std::string Markdown(const RigCalibration& rig, const RigVerdict* verdict) {
  std::string md = "# Rig calibration report\n\n";
  if (verdict != nullptr) {
    md += "**Verdict:** " + internal::EscapeMarkdown(verdict->headline) + "\n\n";
    for (const RigFinding& f : verdict->findings) {
      md += "- " + std::string(SeverityName(f.severity)) + " " + f.check + ": " + internal::EscapeMarkdown(f.summary) +
            (f.action.empty() ? "" : " (" + internal::EscapeMarkdown(f.action) + ")") + "\n";
    }
    md += "\n";
  }
  md += std::to_string(rig.names.size()) + " cameras, " + std::to_string(rig.frames.size()) + " frames, " +
        std::to_string(rig.n_points) + " points; RMS " + FormatNumber(rig.rms_px, 4) + " px, pixel sigma " +
        FormatNumber(rig.sigma_px, 4) + " px" + (rig.conditional ? "; " + internal::EscapeMarkdown(rig.note) : "") + ".\n\n";
  md += "| camera | centre in " + internal::EscapeMarkdown(rig.names[0]) +
        "'s frame (mm) | 95 % half-axes of the centre, largest first (mm) | baseline (mm) | rotation from the reference (deg) |\n|---|---|---|---|---|\n";
  for (size_t c = 0; c < rig.names.size(); ++c) {
    const int ci = static_cast<int>(c);
    const Eigen::Vector3d centre = rig.Centre(ci) + Eigen::Vector3d::Zero();  // + 0: no "-0"
    const Eigen::Vector3d half = kPointCoverageFactor95 * Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(rig.CentreCovariance(ci))
                                                              .eigenvalues()
                                                              .cwiseMax(0)
                                                              .cwiseSqrt();
    const double angle = Eigen::AngleAxisd(rig.camera_from_reference[c].rotation).angle() * 180 / M_PI;
    md += "| " + internal::EscapeMarkdown(rig.names[c]) + " | " + FormatNumber(centre(0), 6) + ", " + FormatNumber(centre(1), 6) +
          ", " + FormatNumber(centre(2), 6) + " | " + FormatNumber(half(2), 3) + ", " + FormatNumber(half(1), 3) + ", " +
          FormatNumber(half(0), 3) + " | " + FormatNumber(rig.Baseline(ci), 6) + " +- " + FormatNumber(rig.BaselineStdDev(ci), 3) +
          " | " + FormatNumber(angle, 5) + " |\n";
  }
  md += "\nThe figures: each camera's optical centre with the shadow of its 95 % ellipsoid (k = 2.796 in 3D) magnified as "
        "the title says, its optical axis (a tenth of the span), and the frames' board origins in grey.\n\n"
        "![from above](rig_top.svg)\n\n![from the side](rig_side.svg)\n\n## Each camera\n\n"
        "Each camera's own calibration (the joint solve's start), as `calibrate` reports one camera:\n\n";
  for (const std::string& name : rig.names) md += "- [" + internal::EscapeMarkdown(name) + "](" + name + "/report.md)\n";
  return md;
}

}  // namespace

std::vector<ReportFile> RigReport(const RigCalibration& rig, const PlanarTarget& target, const RigVerdict* verdict) {
  std::vector<ReportFile> out = {{"rig_top.svg", RigFigure(rig, {0, 2, "from above", "x (mm, right)", "z (mm, forward)"})},
                                 {"rig_side.svg", RigFigure(rig, {2, 1, "from the side", "z (mm, forward)", "y (mm, down)"})},
                                 {"report.md", Markdown(rig, verdict)}};
  for (size_t c = 0; c < rig.names.size(); ++c) {
    const Verdict* own = verdict != nullptr && c < verdict->cameras.size() ? &verdict->cameras[c] : nullptr;
    for (ReportFile& f : CalibrationReport(rig.cameras[c], target, own)) out.push_back({rig.names[c] + "/" + f.name, std::move(f.contents)});
  }
  return out;
}

}  // namespace p4pcal
