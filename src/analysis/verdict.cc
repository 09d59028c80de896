// SPDX-License-Identifier: Apache-2.0
// The verdict on a calibration: the checks in order and the headline (verdict.h).
#include "p4pcal/analysis/verdict.h"

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include "p4pcal/base/io.h"
#include "p4pcal/base/names.h"
#include "p4pcal/calibration/calibrate.h"
#include "analysis/verdict_internal.h"

namespace p4pcal {

namespace {

constexpr NamedValue<Severity> kSeverityNames[] = {
    {Severity::kOk, "ok"}, {Severity::kWarning, "warning"}, {Severity::kFailure, "failure"}};

constexpr NamedValue<VerdictCheck> kVerdictCheckNames[] = {
    {VerdictCheck::kDeterminedParameters, "determined_parameters"},
    {VerdictCheck::kProjectionUncertainty, "projection_uncertainty"},
    {VerdictCheck::kProjectionUncertaintyAtInfinity, "projection_uncertainty_at_infinity"},
    {VerdictCheck::kCoverage, "coverage"},
    {VerdictCheck::kViewRms, "view_rms"},
    {VerdictCheck::kViewCount, "view_count"},
    {VerdictCheck::kDuplicateViews, "duplicate_views"},
    {VerdictCheck::kSamePoseViews, "same_pose_views"},
    {VerdictCheck::kResidualDistribution, "residual_distribution"},
    {VerdictCheck::kLensModel, "lens_model"},
    {VerdictCheck::kResidualPattern, "residual_pattern"},
    {VerdictCheck::kDistortionTerms, "distortion_terms"},
    {VerdictCheck::kPixelSigma, "pixel_sigma"},
    {VerdictCheck::kCrossValidation, "cross_validation"},
};

constexpr NamedValue<Usability> kUsabilityNames[] = {{Usability::kUsable, "usable"},
                                                     {Usability::kRequirementNotMet, "does not meet the requirement"},
                                                     {Usability::kNotUsableYet, "not usable yet"},
                                                     {Usability::kNotUsable, "not usable"}};

// One sentence: the judgement ("usable", "usable, with warnings", or what the worst failure means),
// then the first of the worst findings and its action; with nothing to report, the projection
// uncertainty.
std::string Headline(const Verdict& verdict) {
  const Usability usability = verdict.usability();
  const Finding* worst = nullptr;
  for (const Finding& f : verdict.findings) {
    if (f.severity == Severity::kOk) continue;
    const bool worse = worst == nullptr || f.severity > worst->severity ||
                       (f.severity == Severity::kFailure && f.failure_means > worst->failure_means);
    if (worse) worst = &f;
  }
  if (worst == nullptr) {
    for (const Finding& f : verdict.findings) {
      if (f.check == VerdictCheck::kProjectionUncertainty) return "usable: " + f.summary;
    }
    return "usable";
  }
  const std::string judgement = usability != Usability::kUsable ? UsabilityName(usability) : "usable, with warnings";
  return judgement + ": " + worst->summary + ": " + worst->action;
}

}  // namespace

const char* SeverityName(Severity severity) { return NameOf(kSeverityNames, severity); }
const char* UsabilityName(Usability usability) { return NameOf(kUsabilityNames, usability); }
const char* VerdictCheckName(VerdictCheck check) { return NameOf(kVerdictCheckNames, check); }
StatusOr<VerdictCheck> ParseVerdictCheck(const std::string& name) { return ParseName(kVerdictCheckNames, name, "verdict check"); }

Status VerdictOptions::Validate() const {
  if (!(max_uncertainty_px >= 0) || !std::isfinite(max_uncertainty_px)) {
    return Status::Error("max_uncertainty_px: must be >= 0 px (0: no requirement)");
  }
  if (!(warn_uncertainty_px > 0) || !std::isfinite(warn_uncertainty_px)) return Status::Error("warning uncertainty must be > 0 px");
  if (!(max_uncertain_share > 0 && max_uncertain_share <= 1)) {
    return Status::Error("max_uncertain_share: must be in (0, 1] (the share of the image above 1 px that is not usable)");
  }
  if (!(warn_relative_sigma > 0 && warn_relative_sigma <= max_relative_sigma && max_relative_sigma < 1)) {
    return Status::Error("relative sigma thresholds must satisfy 0 < warning <= failure < 1");
  }
  if (!(significance > 0 && significance < 0.5)) return Status::Error("significance: must be in (0, 0.5)");
  if (min_views < 3 || min_views > 100000) return Status::Error("minimum views must be in 3..100000");
  if (!(view_rms_factor > 1) || !std::isfinite(view_rms_factor)) return Status::Error("view RMS factor must be > 1");
  if (!(same_pose_px >= 0) || !std::isfinite(same_pose_px)) return Status::Error("same-pose distance must be >= 0 px");
  if (!(min_pattern_px >= 0) || !std::isfinite(min_pattern_px)) return Status::Error("minimum pattern must be >= 0 px");
  return Status::Ok();
}

Severity Verdict::severity() const {
  Severity worst = Severity::kOk;
  for (const Finding& f : findings) worst = std::max(worst, f.severity);
  return worst;
}

Usability Verdict::usability() const {
  Usability worst = Usability::kUsable;
  for (const Finding& f : findings) {
    if (f.severity == Severity::kFailure) worst = std::max(worst, f.failure_means);
  }
  return worst;
}

const Finding* Verdict::Failed(VerdictCheck check) const {
  for (const Finding& f : findings) {
    if (f.check == check && f.severity == Severity::kFailure) return &f;
  }
  return nullptr;
}

StatusOr<Verdict> JudgeCalibration(const Calibration& c, const VerdictOptions& options, const std::vector<Finding>& more) {
  if (Status s = options.Validate(); !s.ok()) return s;
  using namespace internal;
  Verdict verdict;
  const bool no_noise = c.sigma_px < kMinPixelSigmaPx;
  verdict.findings.push_back(CheckPixelSigma(c));
  if (!no_noise) {  // every uncertainty is 0: nothing to judge
    verdict.findings.push_back(CheckDeterminedParameters(c, options));
    for (size_t i = 0; i < c.projection_uncertainty.size(); ++i) {
      verdict.findings.push_back(CheckProjectionUncertainty(c, c.projection_uncertainty[i], options, i == 0));
    }
  }
  verdict.findings.push_back(CheckCoverage(c));
  verdict.findings.push_back(CheckViewRms(c, options));
  verdict.findings.push_back(CheckViewCount(c, options));
  verdict.findings.push_back(CheckDuplicateViews(c));
  verdict.findings.push_back(CheckSamePoseViews(c, options));
  if (!no_noise) {
    verdict.findings.push_back(CheckResidualDistribution(c, options));
    verdict.findings.push_back(CheckLensModel(c, options));
    verdict.findings.push_back(CheckResidualPattern(c, options));
    verdict.findings.push_back(CheckDistortionTerms(c, options));
  }
  verdict.findings.insert(verdict.findings.end(), more.begin(), more.end());
  verdict.headline = Headline(verdict);
  return verdict;
}

namespace internal {

std::string CalibrateFlag(const char* field, const std::string& value) {
  return OptionFlag(CalibrateOptionFields(), field, value);
}

Finding MakeFinding(VerdictCheck check, double figure, double threshold, const std::string& unit,
                    const std::string& option) {
  Finding f;
  f.check = check;
  f.figure = figure;
  f.threshold = threshold;
  f.unit = unit;
  f.option = option;
  return f;
}

std::string ImageRegion(const Eigen::Vector2d& px, int width_px, int height_px) {
  const int col = std::clamp(static_cast<int>(3 * px(0) / width_px), 0, 2);
  const int row = std::clamp(static_cast<int>(3 * px(1) / height_px), 0, 2);
  static const char* const kNames[3][3] = {{"top-left corner", "top edge", "top-right corner"},
                                           {"left edge", "centre", "right edge"},
                                           {"bottom-left corner", "bottom edge", "bottom-right corner"}};
  return kNames[row][col];
}

std::string ListRegions(const std::vector<std::string>& regions) {
  std::vector<std::string> corners, others;
  for (const std::string& r : regions) {
    std::vector<std::string>& list = r.find("corner") != std::string::npos ? corners : others;
    if (std::find(list.begin(), list.end(), r) == list.end()) list.push_back(r);
  }
  std::vector<std::string> parts;
  // Seven or eight regions but not the centre: the rim (a fisheye's periphery beyond the boards'
  // reach), with the one region missing named.
  const bool centre = std::find(others.begin(), others.end(), "centre") != others.end();
  if (corners.size() + others.size() >= 7 && !centre) {
    std::string missing;
    for (const char* r : {"top-left corner", "top edge", "top-right corner", "left edge", "right edge",
                          "bottom-left corner", "bottom edge", "bottom-right corner"}) {
      if (std::find(regions.begin(), regions.end(), r) == regions.end()) missing = std::string(" but the ") + r;
    }
    return "the image's rim (every edge and corner" + missing + ")";
  }
  if (corners.size() + others.size() >= 7) return "most of the image";
  if (corners.size() == 4) {
    parts.push_back("the four image corners");
  } else {
    for (const std::string& r : corners) parts.push_back("the " + r);
  }
  for (const std::string& r : others) parts.push_back(r == "centre" ? "the centre" : "the " + r);
  std::string text;
  for (size_t i = 0; i < parts.size(); ++i) {
    text += (i == 0 ? "" : i + 1 == parts.size() ? " and " : ", ") + parts[i];
  }
  return text;
}

}  // namespace internal
}  // namespace p4pcal
