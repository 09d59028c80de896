// SPDX-License-Identifier: Apache-2.0
// The verdict's checks of what the views determine: the parameters, the projection uncertainty
// and the image's coverage (verdict.h).
#include <algorithm>
#include <cmath>
#include <optional>
#include <string>
#include <vector>

#include "p4pcal/analysis/verdict.h"
#include "p4pcal/base/camera.h"
#include "p4pcal/base/io.h"
#include "p4pcal/calibration/calibrate.h"
#include "analysis/verdict_internal.h"
#include "base/statistics.h"

namespace p4pcal::internal {

namespace {

constexpr double kDeg = 180.0 / M_PI;

std::string Percent(double share) { return FormatNumber(std::round(1000 * share) / 10, 3) + " %"; }

// The largest angle (deg) between a used view's board normal and the optical axis.
double MaxTiltDeg(const Calibration& c) {
  double tilt = 0;
  for (const CalibratedView& v : c.views) {
    if (v.used) tilt = std::max(tilt, std::acos(std::min(1.0, std::abs(v.camera_from_target.rotation(2, 2)))) * kDeg);
  }
  return tilt;
}

std::string Joined(const std::vector<std::string>& names) {
  std::string text;
  for (const std::string& n : names) text += (text.empty() ? "" : ", ") + n;
  return text;
}

}  // namespace

Finding CheckDeterminedParameters(const Calibration& c, const VerdictOptions& options) {
  const IntrinsicParameters p = c.camera.Parameters();
  const Eigen::VectorXd sd = c.StdDev();
  double worst = 0, worst_sd = 0, worst_value = 0;
  std::string name;
  for (size_t i = 0; i < c.parameters.size(); ++i) {
    const int k = c.parameters[i];
    if (k >= 4 || !c.free[i]) continue;  // distortion: judged by the projection uncertainty
    const double scale = k < 2 ? std::abs(p[k]) : (k == 2 ? c.camera.width_px : c.camera.height_px);
    if (sd(i) / scale > worst) {
      worst = sd(i) / scale;
      worst_sd = sd(i);
      worst_value = p[k];
      name = IntrinsicParameterName(k, c.camera.lens);
    }
  }
  Finding f = MakeFinding(VerdictCheck::kDeterminedParameters, 100 * worst, options.max_relative_sigma_percent, "%",
                          VerdictOption("max_relative_sigma_percent",
                                        "; a warning above " + VerdictDefault("warn_relative_sigma_percent")));
  const std::string of = name[0] == 'f' ? " of its value" : std::string(" of the image ") + (name == "cx" ? "width" : "height");
  f.summary = name.empty() ? "no focal length or principal point is estimated"
                           : name + " " + FormatNumber(worst_value, 6) + " +- " + FormatNumber(worst_sd, 3) + " px (" +
                                 Percent(worst) + of + "); the least determined combination is " +
                                 Joined(c.weakest_parameters) + " (conditioning " +
                                 FormatNumber(c.information_conditioning, 2) + ")";
  if (100 * worst <= std::min(options.warn_relative_sigma_percent, options.max_relative_sigma_percent)) return f;
  // The focal length is seen only through perspective foreshortening, the principal point only
  // through views tilted in different directions (the tilt is as estimated: with an undetermined
  // focal length it is itself uncertain).
  const std::string tilt = FormatNumber(MaxTiltDeg(c), 2);
  const std::string cause =
      name[0] == 'f' ? "the focal length is seen only through perspective, and the views are too near parallel to "
                       "the image plane (the largest tilt, as estimated, " + tilt + " deg), where it trades against the distance"
                     : "the principal point is seen only through views tilted in different directions (the largest "
                       "tilt, as estimated, " + tilt + " deg)";
  const bool failed = 100 * worst > options.max_relative_sigma_percent;
  f.severity = failed ? Severity::kFailure : Severity::kWarning;
  f.failure_means = Usability::kNotUsable;
  f.summary = std::string(failed ? "the views do not determine " : "the views determine poorly ") + f.summary + ": " + cause;
  f.action = "tilt the board 20-50 deg about both axes in several views, and fill the image with it in some";
  // An estimated pixel sigma that outlying views inflate scales every standard deviation with it:
  // those views first (one bad corner of 702 failed a set whose other views determine it).
  const OutlyingViews high = FindOutlyingViews(c, options);
  if (c.sigma_estimated && !high.names.empty()) {
    const bool one = high.names.size() == 1;
    f.action = "first the outlying view" + std::string(one ? " " : "s ") + NameList(high.names) + ", above " +
               FormatNumber(options.view_rms_factor, 3) + "x the median view RMS (" + FormatNumber(high.median_px, 3) +
               " px): " + (one ? "it inflates" : "they inflate") + " the estimated pixel sigma (" +
               FormatNumber(c.sigma_px, 3) + " px) that scales every standard deviation; drop " + (one ? "it" : "them") +
               " or use " + CalibrateFlag("outlier_sigma", "4") + ", and calibrate again; if it still fails, " + f.action;
  }
  return f;
}

namespace {

// The terms a leaner model drops from `model` (camera.h indices), and the option that fits it.
struct LeanerModel {
  std::vector<int> dropped;
  std::string option;
};

std::optional<LeanerModel> Leaner(CameraModel model) {
  switch (model) {
    case CameraModel::kOpenCv8: return LeanerModel{{9, 10, 11}, CalibrateFlag("model", "opencv5")};
    case CameraModel::kOpenCv5: return LeanerModel{{8}, CalibrateFlag("model", "opencv4")};
    case CameraModel::kOpenCv4: return LeanerModel{{6, 7}, CalibrateFlag("zero_tangent")};
    case CameraModel::kKb4: return LeanerModel{{9}, CalibrateFlag("fix", "k4")};
    default: return std::nullopt;
  }
}

}  // namespace

namespace {

// A splined grid the views do not determine (calibrate.h, SupportOfGrid): its knots interpolate
// the noise where the views reach. A warning, with the first grid two thirds as fine, and again,
// that they determine.
Finding GridSupport(const Calibration& c, Finding f) {
  if (!c.camera.spline) return f;
  const SplinedGridSupport support = SupportOfGrid(c, c.camera.spline->model);
  if (support.points_per_cell >= kMinPointsPerKnotCell) return f;
  SplinedModel coarser = ScaledGrid(c.camera.spline->model, 2.0 / 3.0);
  for (SplinedModel next = ScaledGrid(coarser, 2.0 / 3.0);
       SupportOfGrid(c, coarser).points_per_cell < kMinPointsPerKnotCell && next.nx < coarser.nx;
       next = ScaledGrid(next, 2.0 / 3.0)) {
    coarser = next;
  }
  f.severity = Severity::kWarning;
  f.summary = "the views do not determine the splined grid's knots: " + FormatNumber(support.points_per_cell, 2) +
              " observations per knot cell where they reach (median over " + std::to_string(support.cells_observed) +
              " cells), " + FormatNumber(kMinPointsPerKnotCell, 2) + " needed; " + f.summary;
  f.action = "a coarser grid, " + SplinedGridOption(c, coarser) +
             ", or more views: the knots fit the noise where the views reach";
  return f;
}

// A splined calibration against its lean start on the same points: the nested F test of the
// spline's extra parameters (P counted as calibrate.h counts them), F = ((SSR_lean - SSR) / dP) /
// (SSR / (2N - P)) against F(dP, 2N - P). Where it is not significant the lean model suffices.
Finding SplinedAgainstItsStart(const Calibration& c, const VerdictOptions& options) {
  Finding f = MakeFinding(VerdictCheck::kDistortionTerms, 1.0, options.significance, "p-value", VerdictOption("significance"));
  const Calibration::LeanFit& lean = *c.spline_start;
  const std::string start = CameraModelName(lean.model);
  const int dp = c.n_parameters - lean.n_parameters;
  if (lean.n_points != c.n_points || dp <= 0 || c.degrees_of_freedom <= 0 || !(c.ssr > 0)) {
    f.summary = "the splined model is not compared with its " + start + " start (" +
                (lean.n_points != c.n_points ? "outliers dropped after it" : "no parameters more") + ")";
    return f;
  }
  const double fstat = std::max(0.0, (lean.ssr - c.ssr) / dp) / (c.ssr / c.degrees_of_freedom);
  f.figure = FDistributionUpperTail(fstat, dp, c.degrees_of_freedom);
  const std::string test = "F " + FormatNumber(fstat, 3) + " on " + std::to_string(dp) + " and " +
                           std::to_string(c.degrees_of_freedom) + ", p " + FormatNumber(f.figure, 2);
  if (f.figure < options.significance) {
    f.summary = "the splined model fits these views better than its " + start + " start (RMS " +
                FormatNumber(c.rms_px, 3) + " against " + FormatNumber(lean.rms_px, 3) + " px; " + test + ")";
    return GridSupport(c, f);
  }
  f.severity = Severity::kWarning;
  f.summary = "the splined model fits these views no better than its " + start + " start (RMS " + FormatNumber(c.rms_px, 3) +
              " against " + FormatNumber(lean.rms_px, 3) + " px; " + test + ")";
  f.action = CalibrateFlag("model", start) + " fits as well with fewer parameters, and its projection uncertainty where the views do "
             "not reach is smaller: keep it";
  return f;
}

}  // namespace

Finding CheckDistortionTerms(const Calibration& c, const VerdictOptions& options) {
  if (c.model == CameraModel::kSplined && c.spline_start) return SplinedAgainstItsStart(c, options);
  const IntrinsicParameters p = c.camera.Parameters();
  const Eigen::VectorXd sd = c.StdDev();
  std::vector<std::string> undetermined;  // terms whose sigma exceeds their value
  std::vector<int> free_dropped;
  const std::optional<LeanerModel> leaner = Leaner(c.model);
  std::string dropped_text;
  for (size_t i = 0; i < c.parameters.size(); ++i) {
    const int k = c.parameters[i];
    if (k < 4 || !c.free[i]) continue;
    const std::string term = std::string(IntrinsicParameterName(k, c.camera.lens)) + " = " + FormatNumber(p[k], 3) +
                             " +- " + FormatNumber(sd(i), 2);
    if (sd(i) > std::abs(p[k])) undetermined.push_back(term);
    if (leaner && std::find(leaner->dropped.begin(), leaner->dropped.end(), k) != leaner->dropped.end()) {
      free_dropped.push_back(k);
      dropped_text += (dropped_text.empty() ? "" : ", ") + term;
    }
  }
  Finding f = MakeFinding(VerdictCheck::kDistortionTerms, 1.0, options.significance, "p-value", VerdictOption("significance"));
  f.summary = undetermined.empty() ? "every distortion term is larger than its sigma"
                                   : "sigma above the value: " + NameList(undetermined);
  if (free_dropped.empty() || c.degrees_of_freedom <= 0) return f;
  // Wald's test that the terms a leaner model drops are 0: F = theta^T Sigma^-1 theta / q against
  // F(q, 2N - P), Sigma sigma^2-scaled by the residuals (the nested F test's first-order form).
  const int q = static_cast<int>(free_dropped.size());
  Eigen::VectorXd theta(q);
  Eigen::MatrixXd sigma(q, q);
  for (int a = 0; a < q; ++a) {
    theta(a) = p[free_dropped[a]];
    for (int b = 0; b < q; ++b) sigma(a, b) = c.covariance(free_dropped[a], free_dropped[b]);
  }
  const Eigen::LDLT<Eigen::MatrixXd> ldlt(sigma);
  if (ldlt.info() != Eigen::Success || !(ldlt.vectorD().minCoeff() > 0)) return f;
  const double fstat = theta.dot(ldlt.solve(theta)) / q;
  f.figure = FDistributionUpperTail(fstat, q, c.degrees_of_freedom);
  const std::string test = "F " + FormatNumber(fstat, 3) + " on " + std::to_string(q) + " and " +
                           std::to_string(c.degrees_of_freedom) + ", p " + FormatNumber(f.figure, 2);
  if (f.figure < options.significance) {
    f.summary += "; the terms " + leaner->option + " drops are needed (" + test + ")";
    return f;
  }
  f.severity = Severity::kWarning;
  f.summary = std::string(CameraModelName(c.model)) + "'s " + dropped_text + (q == 1 ? " is" : " are") +
              " not distinguishable from 0 (" + test + ")" + (undetermined.empty() ? "" : "; " + f.summary);
  f.action = leaner->option + " fits these views as well with fewer parameters, and its projection uncertainty where "
             "the views do not reach is smaller: calibrate with it and compare";
  return f;
}

Finding CheckProjectionUncertainty(const Calibration& c, const ProjectionUncertainty& map,
                                   const VerdictOptions& options, bool working_range) {
  const bool gated = working_range && options.max_uncertainty_px > 0;
  const std::string where = std::isfinite(map.range_mm) ? "at " + FormatNumber(map.range_mm, 4) + " mm" : "at infinity";
  int finite = 0, below_tenth = 0, below_one = 0, above_warn = 0;
  double worst = 0;
  Eigen::Vector2d worst_px(0, 0);
  std::vector<std::string> above;
  const double warn = gated ? std::min(options.warn_uncertainty_px, options.max_uncertainty_px) : options.warn_uncertainty_px;
  for (size_t i = 0; i < map.sigma_px.size(); ++i) {
    const double s = map.sigma_px[i];
    if (!std::isfinite(s)) continue;
    ++finite;
    below_tenth += s <= 0.1;
    below_one += s <= 1.0;
    above_warn += s > options.warn_uncertainty_px;
    if (s > warn) above.push_back(ImageRegion(map.pixels_px[i], c.camera.width_px, c.camera.height_px));
    if (s > worst) {
      worst = s;
      worst_px = map.pixels_px[i];
    }
  }
  Finding f = MakeFinding(working_range ? VerdictCheck::kProjectionUncertainty : VerdictCheck::kProjectionUncertaintyAtInfinity, worst,
                          gated ? options.max_uncertainty_px : options.warn_uncertainty_px, "px",
                          OptionFlag(VerdictOptionFields(), "max_uncertainty_px") +
                              (gated ? "" : " (default: no requirement; a warning above " + VerdictDefault("warn_uncertainty_px") + ")"));
  if (finite == 0) {
    f.summary = "no projection uncertainty " + where + ": the model unprojects no cell";
    return f;
  }
  f.summary = "projection uncertainty <= 0.1 px over " + Percent(double(below_tenth) / finite) + " of the image " + where +
              " (<= 1 px over " + Percent(double(below_one) / finite) + "; worst " + FormatNumber(worst, 3) + " px, in the " +
              ImageRegion(worst_px, c.camera.width_px, c.camera.height_px) + ")";
  if (above.empty()) return f;
  f.severity = gated && worst > options.max_uncertainty_px ? Severity::kFailure : Severity::kWarning;
  f.failure_means = Usability::kRequirementNotMet;
  f.summary += "; above " + FormatNumber(warn, 3) + " px in " + ListRegions(above);
  f.action = "add views with the board in " + ListRegions(above) +
             (working_range ? ", at about " + FormatNumber(map.range_mm, 3) + " mm" : ", and some views farther away");
  // Over most of the image the uncertainty fails any user, asked or not.
  const double share = static_cast<double>(above_warn) / finite;
  if (working_range && 100 * share > options.max_uncertain_share_percent) {
    f.severity = Severity::kFailure;
    f.failure_means = Usability::kNotUsableYet;
    f.summary = "the projection uncertainty " + where + " is above " + FormatNumber(options.warn_uncertainty_px, 3) +
                " px over " + Percent(share) + " of the image (worst " + FormatNumber(worst, 3) + " px, in the " +
                ImageRegion(worst_px, c.camera.width_px, c.camera.height_px) + ")";
    f.action = "add views: more of them, tilted 20-50 deg about both axes, with the board in " + ListRegions(above) +
               " at about " + FormatNumber(map.range_mm, 3) + " mm";
  }
  return f;
}

Finding CheckCoverage(const Calibration& c) {
  constexpr int kCols = kCoverageCols, kRows = kCoverageRows;
  std::vector<bool> seen(kCols * kRows, false);
  for (const CalibratedView& v : c.views) {
    if (!v.used) continue;
    for (const Eigen::Vector2d& x : v.points_px) {
      if (!x.allFinite()) continue;
      seen[ImageCell(x, c.camera.width_px, c.camera.height_px, kCols, kRows)] = true;
    }
  }
  std::vector<std::string> empty;
  for (int i = 0; i < kCols * kRows; ++i) {
    if (seen[i]) continue;
    empty.push_back(ImageRegion(ImageCellCentre(i, c.camera.width_px, c.camera.height_px, kCols, kRows), c.camera.width_px,
                                c.camera.height_px));
  }
  Finding f = MakeFinding(VerdictCheck::kCoverage, static_cast<double>(empty.size()), 0, "cells", "");
  f.summary = std::to_string(kCols * kRows - empty.size()) + " of " + std::to_string(kCols * kRows) +
              " image cells (" + std::to_string(kCols) + " x " + std::to_string(kRows) + ") hold observations";
  if (empty.empty()) return f;
  f.severity = Severity::kWarning;
  f.summary += "; " + std::to_string(empty.size()) + " empty, in " + ListRegions(empty);
  f.action = "add views that put the board's points in " + ListRegions(empty) + ": the model is extrapolated there";
  return f;
}

}  // namespace p4pcal::internal
