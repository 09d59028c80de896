// SPDX-License-Identifier: Apache-2.0
// The verdict's checks of the views and the residuals (verdict.h, residual_tests.h).
#include <algorithm>
#include <cmath>
#include <optional>
#include <string>
#include <vector>

#include "p4pcal/analysis/verdict.h"
#include "p4pcal/base/io.h"
#include "p4pcal/calibration/calibrate.h"
#include "p4pcal/calibration/residual_tests.h"
#include "analysis/verdict_internal.h"

namespace p4pcal::internal {

namespace {

// The RMS distance (px) between the points two views both observe; infinity when they share
// fewer than 4.
double PointDistanceRms(const CalibratedView& a, const CalibratedView& b) {
  double sum = 0;
  int n = 0;
  for (size_t i = 0; i < a.points_px.size() && i < b.points_px.size(); ++i) {
    if (!a.points_px[i].allFinite() || !b.points_px[i].allFinite()) continue;
    sum += (a.points_px[i] - b.points_px[i]).squaredNorm();
    ++n;
  }
  return n < 4 ? std::numeric_limits<double>::infinity() : std::sqrt(sum / n);
}

// The splined model p4pcal would fit to this lens, as options: the default grid of the lean camera
// (calibrate.h), from kb4 for a fisheye; for a splined calibration, a grid half as fine again.
std::string SplinedOption(const Calibration& c) {
  if (c.model == CameraModel::kSplined && c.camera.spline) return SplinedGridOption(c, ScaledGrid(c.camera.spline->model, 1.5));
  if (StatusOr<SplinedModel> rule = DefaultSplinedGrid(c.camera); rule.ok()) return SplinedGridOption(c, *rule);
  return CalibrateFlag("model", "splined");
}

// The model with more freedom than the calibration's, as an option.
std::string NextModel(const Calibration& c, bool board_warp) {
  switch (c.model) {
    case CameraModel::kPinhole:
    case CameraModel::kOpenCv4: return CalibrateFlag("model", "opencv5");
    case CameraModel::kOpenCv5: return CalibrateFlag("model", "opencv8") + (board_warp ? "" : ", or " + CalibrateFlag("board_warp"));
    case CameraModel::kOpenCv8: return board_warp ? SplinedOption(c) : CalibrateFlag("board_warp") + ", or " + SplinedOption(c);
    // The fisheye models: the other one (the double sphere has 2 coefficients, kb4 4).
    case CameraModel::kDs: return CalibrateFlag("model", "kb4") + (board_warp ? "" : ", or " + CalibrateFlag("board_warp"));
    case CameraModel::kKb4: return board_warp ? SplinedOption(c) : CalibrateFlag("board_warp") + ", or " + SplinedOption(c);
    case CameraModel::kSplined: return board_warp ? SplinedOption(c) : CalibrateFlag("board_warp") + ", or " + SplinedOption(c);
  }
  return SplinedOption(c);
}

}  // namespace

SplinedModel ScaledGrid(const SplinedModel& grid, double factor) {
  SplinedModel scaled = grid;
  scaled.nx = std::clamp(static_cast<int>(std::lround(grid.nx * factor)), grid.order + 1, 1000);
  scaled.ny = std::clamp(static_cast<int>(std::lround(grid.ny * factor)), grid.order + 1, 1000);
  return scaled;
}

std::string SplinedGridOption(const Calibration& c, const SplinedModel& grid) {
  std::string option = CalibrateFlag("model", CameraModelSpec(CameraModel::kSplined, grid));
  const bool fisheye = c.model == CameraModel::kKb4 || c.model == CameraModel::kDs ||
                       (c.spline_start && (c.spline_start->model == CameraModel::kKb4 || c.spline_start->model == CameraModel::kDs));
  if (fisheye) option += " " + CalibrateFlag("spline_start", "kb4");
  const SplinedGridSupport support = SupportOfGrid(c, grid);
  if (support.points_per_cell >= kMinPointsPerKnotCell) return option;
  return option + " after more views (the views do not determine its knots: " + FormatNumber(support.points_per_cell, 2) +
         " observations per knot cell where they reach, " + FormatNumber(kMinPointsPerKnotCell, 2) + " needed)";
}

std::string NameList(const std::vector<std::string>& names, size_t limit) {
  std::string text;
  for (size_t i = 0; i < names.size() && i < limit; ++i) text += (i == 0 ? "" : ", ") + names[i];
  if (names.size() > limit) text += " and " + std::to_string(names.size() - limit) + " more";
  return text;
}

OutlyingViews FindOutlyingViews(const Calibration& c, const VerdictOptions& options) {
  std::vector<double> rms;
  for (const CalibratedView& v : c.views) {
    if (v.used) rms.push_back(v.rms_px);
  }
  std::sort(rms.begin(), rms.end());
  OutlyingViews out;
  out.median_px = rms.empty() ? 0.0 : rms[rms.size() / 2];
  std::vector<std::pair<double, std::string>> high;
  for (const CalibratedView& v : c.views) {
    if (!v.used || !(v.rms_px > options.view_rms_factor * out.median_px)) continue;
    high.emplace_back(v.rms_px, v.name + " (" + FormatNumber(v.rms_px, 3) + " px)");
    out.worst_ratio = std::max(out.worst_ratio, v.rms_px / out.median_px);
  }
  std::stable_sort(high.begin(), high.end(), [](const auto& a, const auto& b) { return a.first > b.first; });
  for (const auto& h : high) out.names.push_back(h.second);
  return out;
}

Finding CheckViewRms(const Calibration& c, const VerdictOptions& options) {
  const OutlyingViews high = FindOutlyingViews(c, options);
  Finding f = MakeFinding(VerdictCheck::kViewRms, high.worst_ratio, options.view_rms_factor, "x median", "");
  f.summary = "median view RMS " + FormatNumber(high.median_px, 3) + " px";
  if (high.names.empty()) return f;
  f.severity = Severity::kWarning;
  f.summary += "; " + std::to_string(high.names.size()) + " view" + (high.names.size() == 1 ? "" : "s") + " above " +
               FormatNumber(options.view_rms_factor, 3) + "x it: " + NameList(high.names);
  f.action = "look at their overlays (a misdetection, motion blur or a board that moved or bent): drop them, or "
             "use " + CalibrateFlag("outlier_sigma", "4");
  return f;
}

Finding CheckViewCount(const Calibration& c, const VerdictOptions& options) {
  int used = 0;
  for (const CalibratedView& v : c.views) used += v.used ? 1 : 0;
  Finding f = MakeFinding(VerdictCheck::kViewCount, used, options.min_views, "views", "");
  f.summary = std::to_string(used) + " views used";
  if (used >= options.min_views) return f;
  f.severity = Severity::kWarning;
  f.summary += ", fewer than " + std::to_string(options.min_views);
  f.action = "add views of varied tilt and position: the standard deviations fall about as 1 / sqrt(views) "
             "(twice the views, about 0.7 times the uncertainty), faster where new views fill empty regions";
  return f;
}

Finding CheckDuplicateViews(const Calibration& c) {
  std::vector<std::string> copies;
  for (const CalibratedView& v : c.views) {
    if (v.duplicate_of >= 0) copies.push_back(v.name + " = " + c.views[v.duplicate_of].name);
  }
  for (size_t a = 0; a < c.views.size(); ++a) {  // copies used (kept on request)
    for (size_t b = a + 1; b < c.views.size() && c.views[a].used; ++b) {
      if (c.views[b].used && PointDistanceRms(c.views[a], c.views[b]) <= 1e-3) {
        copies.push_back(c.views[b].name + " = " + c.views[a].name + " (used)");
      }
    }
  }
  Finding f = MakeFinding(VerdictCheck::kDuplicateViews, static_cast<double>(copies.size()), 0, "views", CalibrateFlag("keep_duplicates"));
  f.summary = "no view is a copy of another";
  if (copies.empty()) return f;
  f.severity = Severity::kWarning;
  f.summary = std::to_string(copies.size()) + " view" + (copies.size() == 1 ? " is a copy" : "s are copies") +
              " of another: " + NameList(copies);
  f.action = "a copy adds no information: each is used once unless " + CalibrateFlag("keep_duplicates") +
             ", which counts its noise again";
  return f;
}

Finding CheckSamePoseViews(const Calibration& c, const VerdictOptions& options) {
  std::vector<std::string> pairs;
  for (size_t a = 0; a < c.views.size(); ++a) {
    for (size_t b = a + 1; b < c.views.size() && c.views[a].used; ++b) {
      if (!c.views[b].used) continue;
      const double d = PointDistanceRms(c.views[a], c.views[b]);
      if (d > 1e-3 && d <= options.same_pose_px) {
        pairs.push_back(c.views[a].name + " ~ " + c.views[b].name + " (" + FormatNumber(d, 2) + " px)");
      }
    }
  }
  Finding f = MakeFinding(VerdictCheck::kSamePoseViews, static_cast<double>(pairs.size()), 0, "pairs", "");
  f.summary = "no two views show the board in the same pose (within " + FormatNumber(options.same_pose_px, 3) + " px RMS)";
  if (pairs.empty()) return f;
  f.severity = Severity::kWarning;
  f.summary = std::to_string(pairs.size()) + " pair" + (pairs.size() == 1 ? " of views shows" : "s of views show") +
              " one pose: " + NameList(pairs);
  f.action = "move the board between exposures: the covariance counts their noise as independent, which a static "
             "scene's detection error is not, so the standard deviations are too small";
  return f;
}

Finding CheckResidualDistribution(const Calibration& c, const VerdictOptions& options) {
  const ResidualDistributionTest& t = c.residual_tests.distribution;
  // Two tests of one question: each at half the significance (Bonferroni).
  const double kurtosis_z = t.excess_kurtosis / t.kurtosis_standard_error;
  const double kurtosis_p = std::erfc(std::abs(kurtosis_z) / std::sqrt(2.0));
  const double p = std::min(1.0, 2 * std::min(t.ks_p_value, kurtosis_p));
  Finding f = MakeFinding(VerdictCheck::kResidualDistribution, p, options.significance, "p-value", VerdictOption("significance"));
  f.summary = "residuals against N(0, sigma): Kolmogorov-Smirnov D " + FormatNumber(t.ks_statistic, 3) + " (p " +
              FormatNumber(t.ks_p_value, 2) + "), excess kurtosis " + FormatNumber(t.excess_kurtosis, 3) + " +- " +
              FormatNumber(t.kurtosis_standard_error, 2);
  // Significant, and large enough to matter: tails as heavy as Student's t with 10 degrees of
  // freedom (excess kurtosis 1), or a distribution function 5 % off somewhere.
  const bool material = std::abs(t.excess_kurtosis) >= 1.0 || t.ks_statistic >= 0.05;
  if (!(p < options.significance) || !material) return f;
  f.severity = Severity::kWarning;
  f.summary = "the residuals are not Gaussian: " + f.summary.substr(f.summary.find(": ") + 2);
  f.action = t.excess_kurtosis > 0 ? "heavy tails are misdetections, outliers or a model too simple: look at the "
                                     "worst views, or use " + CalibrateFlag("outlier_sigma", "4") +
                                     " (the covariance assumes Gaussian noise)"
                                   : "a distribution narrower than Gaussian: are the points rounded (integer "
                                     "pixels)? the covariance assumes Gaussian noise";
  return f;
}

namespace {

// A structure test's finding: significant, and a fitted offset of at least `min_pattern_px`.
Finding StructureFinding(VerdictCheck check, const ResidualStructureTest& t, const VerdictOptions& options) {
  const double p = std::isfinite(t.p_value) ? t.p_value : 1.0;
  Finding f = MakeFinding(check, p, options.significance, "p-value",
                          VerdictOption("significance", "; a pattern under " + VerdictDefault("min_pattern_px") + " is not reported"));
  f.summary = std::string("residual offsets ") + (t.binning == "radius" ? "by radius" : "over the image (8 x 6 cells)") +
              ": F " + FormatNumber(t.f_statistic, 3) + " (p " + FormatNumber(t.p_value, 2) + "), RMS " +
              FormatNumber(t.pattern_rms_px, 2) + " px, largest " + FormatNumber(t.worst_offset_px, 2) + " px" +
              (t.worst_bin.empty() ? "" : " in " + t.worst_bin);
  // Where the model nearly spans the bin (a spline), the offset's error is as large as itself: said.
  if (t.worst_offset_sigma_px > 0.5 * t.worst_offset_px) f.summary += " (+- " + FormatNumber(t.worst_offset_sigma_px, 2) + " px)";
  if (p < options.significance && t.worst_offset_px >= options.min_pattern_px) f.severity = Severity::kWarning;
  return f;
}

// The bin where the fitted offset of test `t` is largest among those that exceed kMissFactor times
// the projection uncertainty at the working range there (the RMS of the bin's map pixels)
// and kMissFactor of their own standard errors: there the uncertainty map understates the error.
constexpr double kMissFactor = 3.0;
struct ModelMiss {
  double offset_px = 0, uncertainty_px = 0;
  std::string where;
};

std::optional<ModelMiss> FindModelMiss(const Calibration& c, const ResidualStructureTest& t, const VerdictOptions& options) {
  if (c.projection_uncertainty.empty() || t.bin_offset_px.empty()) return std::nullopt;
  const ProjectionUncertainty& map = c.projection_uncertainty[0];
  const Intrinsics& k = c.camera;
  std::vector<double> uncertainty(t.bin_offset_px.size(), 0.0);
  std::vector<int> count(uncertainty.size(), 0);
  for (size_t i = 0; i < map.sigma_px.size(); ++i) {
    const int b = ResidualBin(t, map.pixels_px[i], k.width_px, k.height_px, k.cx_px, k.cy_px);
    if (b < 0 || !std::isfinite(map.sigma_px[i])) continue;
    uncertainty[b] += map.sigma_px[i] * map.sigma_px[i];
    ++count[b];
  }
  for (size_t b = 0; b < uncertainty.size(); ++b) uncertainty[b] = count[b] > 0 ? std::sqrt(uncertainty[b] / count[b]) : 0.0;
  std::optional<ModelMiss> miss;
  for (size_t b = 0; b < uncertainty.size(); ++b) {
    const double offset = t.bin_offset_px[b];
    if (!(offset >= options.min_pattern_px && offset > kMissFactor * t.bin_offset_sigma_px[b]) || !(uncertainty[b] > 0) ||
        !(offset > kMissFactor * uncertainty[b]) || (miss && miss->offset_px >= offset)) {
      continue;
    }
    miss = ModelMiss{offset, uncertainty[b], ""};
    if (t.binning == "radius") {
      const double w = t.max_radius_px / static_cast<double>(uncertainty.size());
      miss->where = "ring " + FormatNumber(b * w, 3) + ".." + FormatNumber((b + 1) * w, 3) + " px from the principal point";
    } else {
      const Eigen::Vector2d centre =
          ImageCellCentre(static_cast<int>(b), k.width_px, k.height_px, kResidualCellCols, kResidualCellRows);
      miss->where = ImageRegion(centre, k.width_px, k.height_px);
    }
  }
  return miss;
}

// A structure finding whose pattern exceeds the projection uncertainty somewhere becomes a
// failure of the uncertainty claim there.
void FailWhereTheModelMisses(const Calibration& c, const ResidualStructureTest& t, const VerdictOptions& options,
                             Finding* f) {
  if (f->severity == Severity::kOk) return;
  const std::optional<ModelMiss> miss = FindModelMiss(c, t, options);
  if (!miss) return;
  f->severity = Severity::kFailure;
  f->figure = miss->offset_px / miss->uncertainty_px;
  f->threshold = kMissFactor;
  f->unit = "x uncertainty";
  f->summary = "the projection uncertainty " + FormatNumber(miss->uncertainty_px, 2) + " px is not valid in the " +
               miss->where + ": the " + CameraModelName(c.model) + " model misses by " + FormatNumber(miss->offset_px, 2) +
               " px there (" + FormatNumber(f->figure, 2) + "x; F " + FormatNumber(t.f_statistic, 3) + ", p " +
               FormatNumber(t.p_value, 2) + ")";
  f->action += "; until it is gone, the projection there is uncertain by the miss, not by the uncertainty map";
}

}  // namespace

Finding CheckLensModel(const Calibration& c, const VerdictOptions& options) {
  Finding f = StructureFinding(VerdictCheck::kLensModel, c.residual_tests.radius, options);
  if (f.severity == Severity::kOk) return f;
  f.summary = std::string("the ") + CameraModelName(c.model) + " model does not capture the radial distortion: " + f.summary;
  f.action = "try " + NextModel(c, c.rms_without_warp_px > 0);
  FailWhereTheModelMisses(c, c.residual_tests.radius, options, &f);
  return f;
}

Finding CheckResidualPattern(const Calibration& c, const VerdictOptions& options) {
  Finding f = StructureFinding(VerdictCheck::kResidualPattern, c.residual_tests.image_cells, options);
  if (f.severity == Severity::kOk) return f;
  f.summary = "the residuals have a pattern fixed in the image: " + f.summary;
  const bool warp = c.rms_without_warp_px > 0;
  const bool fisheye = LensOf(c.model) != LensModel::kBrownConrady;
  const bool richest = c.model == CameraModel::kOpenCv8 || c.model == CameraModel::kKb4 || c.model == CameraModel::kSplined;
  std::string tries = richest ? SplinedOption(c) : CalibrateFlag("model", fisheye ? "kb4" : "opencv8");
  if (!warp) tries += " and " + CalibrateFlag("board_warp") + " (a board not flat)";
  if (!richest) tries += ", then " + SplinedOption(c);
  f.action = "compare with " + tries + "; a pattern that stays " +
             (c.model == CameraModel::kSplined ? "with a finer grid is a detector bias"
                                               : "with the splined model is a detector bias or a grid too coarse");
  FailWhereTheModelMisses(c, c.residual_tests.image_cells, options, &f);
  return f;
}

Finding CheckPixelSigma(const Calibration& c) {
  Finding f = MakeFinding(VerdictCheck::kPixelSigma, c.sigma_px, kMinPixelSigmaPx, "px", CalibrateFlag("pixel_sigma_px"));
  f.summary = "pixel sigma " + FormatNumber(c.sigma_px, 3) + " px (" + (c.sigma_estimated ? "estimated" : "given") + ")";
  if (!(c.sigma_px < kMinPixelSigmaPx)) return f;
  f.severity = Severity::kWarning;
  f.summary = "the residuals are 0 (noise-free input): no uncertainty can be estimated from them";
  f.action = "give " + CalibrateFlag("pixel_sigma_px", "PX") + " (the detector's noise, e.g. 0.1-0.3 px) for the standard deviations";
  return f;
}

}  // namespace p4pcal::internal
