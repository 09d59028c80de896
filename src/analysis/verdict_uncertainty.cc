// SPDX-License-Identifier: Apache-2.0
// The verdict's checks of what the views determine: the parameters, the projection uncertainty
// and the image's coverage (verdict.h).
#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include "p4pcal/analysis/verdict.h"
#include "p4pcal/base/camera.h"
#include "p4pcal/base/io.h"
#include "p4pcal/calibration/calibrate.h"
#include "analysis/verdict_internal.h"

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
  Finding f = MakeFinding("determined_parameters", 100 * worst, 100 * options.max_relative_sigma, "%",
                          "--max-relative-sigma (default 5 %; a warning above 1 %)");
  const std::string of = name[0] == 'f' ? " of its value" : std::string(" of the image ") + (name == "cx" ? "width" : "height");
  f.summary = name.empty() ? "no focal length or principal point is estimated"
                           : name + " " + FormatNumber(worst_value, 6) + " +- " + FormatNumber(worst_sd, 3) + " px (" +
                                 Percent(worst) + of + "); the least determined combination is " +
                                 Joined(c.weakest_parameters) + " (conditioning " +
                                 FormatNumber(c.information_conditioning, 2) + ")";
  if (worst <= options.warn_relative_sigma) return f;
  // The focal length is seen only through perspective foreshortening, the principal point only
  // through views tilted in different directions (the tilt is as estimated: with an undetermined
  // focal length it is itself uncertain).
  const std::string tilt = FormatNumber(MaxTiltDeg(c), 2);
  const std::string cause =
      name[0] == 'f' ? "the focal length is seen only through perspective, and the views are too near parallel to "
                       "the image plane (the largest tilt, as estimated, " + tilt + " deg), where it trades against the distance"
                     : "the principal point is seen only through views tilted in different directions (the largest "
                       "tilt, as estimated, " + tilt + " deg)";
  const bool failed = worst > options.max_relative_sigma;
  f.severity = failed ? Severity::kFailure : Severity::kWarning;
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
               " or use --outlier-sigma 4, and calibrate again; if it still fails, " + f.action;
  }
  return f;
}

Finding CheckProjectionUncertainty(const Calibration& c, const ProjectionUncertainty& map,
                                   const VerdictOptions& options, bool working_range) {
  const bool gated = working_range && options.max_uncertainty_px > 0;
  const std::string where = std::isfinite(map.range_mm) ? "at " + FormatNumber(map.range_mm, 4) + " mm" : "at infinity";
  int finite = 0, below_tenth = 0, below_one = 0;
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
    if (s > warn) above.push_back(ImageRegion(map.pixels_px[i], c.camera.width_px, c.camera.height_px));
    if (s > worst) {
      worst = s;
      worst_px = map.pixels_px[i];
    }
  }
  Finding f = MakeFinding(working_range ? "projection_uncertainty" : "projection_uncertainty_at_infinity", worst,
                          gated ? options.max_uncertainty_px : options.warn_uncertainty_px, "px",
                          gated ? "--max-uncertainty" : "--max-uncertainty (default: no requirement; a warning above 1 px)");
  if (finite == 0) {
    f.summary = "no projection uncertainty " + where + ": the model unprojects no cell";
    return f;
  }
  f.summary = "projection uncertainty <= 0.1 px over " + Percent(double(below_tenth) / finite) + " of the image " + where +
              " (<= 1 px over " + Percent(double(below_one) / finite) + "; worst " + FormatNumber(worst, 3) + " px, in the " +
              ImageRegion(worst_px, c.camera.width_px, c.camera.height_px) + ")";
  if (above.empty()) return f;
  f.severity = gated && worst > options.max_uncertainty_px ? Severity::kFailure : Severity::kWarning;
  f.summary += "; above " + FormatNumber(warn, 3) + " px in " + ListRegions(above);
  f.action = "add views with the board in " + ListRegions(above) +
             (working_range ? ", at about " + FormatNumber(map.range_mm, 3) + " mm" : ", and some views farther away");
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
    const Eigen::Vector2d centre((i % kCols + 0.5) * c.camera.width_px / kCols, (i / kCols + 0.5) * c.camera.height_px / kRows);
    empty.push_back(ImageRegion(centre, c.camera.width_px, c.camera.height_px));
  }
  Finding f = MakeFinding("coverage", static_cast<double>(empty.size()), 0, "cells", "");
  f.summary = std::to_string(kCols * kRows - empty.size()) + " of " + std::to_string(kCols * kRows) +
              " image cells (" + std::to_string(kCols) + " x " + std::to_string(kRows) + ") hold observations";
  if (empty.empty()) return f;
  f.severity = Severity::kWarning;
  f.summary += "; " + std::to_string(empty.size()) + " empty, in " + ListRegions(empty);
  f.action = "add views that put the board's points in " + ListRegions(empty) + ": the model is extrapolated there";
  return f;
}

}  // namespace p4pcal::internal
