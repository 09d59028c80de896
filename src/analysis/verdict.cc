// SPDX-License-Identifier: Apache-2.0
// The verdict on a calibration: the checks in order and the headline (verdict.h).
#include "p4pcal/analysis/verdict.h"

#include <algorithm>
#include <cmath>
#include <limits>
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

namespace {

// (min, max]-style bounds as the table's closed ranges: the next number past an open end.
constexpr double kInf = std::numeric_limits<double>::infinity();
double Above(double x) { return std::nextafter(x, kInf); }
double Below(double x) { return std::nextafter(x, -kInf); }

std::vector<OptionField<VerdictOptions>> MakeVerdictOptionFields() {
  using O = VerdictOptions;
  return {
      NumberField<O>("max_uncertainty_px", &O::max_uncertainty_px, 0, kInf, "", "a finite uncertainty >= 0 px (0: no requirement)",
                     "required projection uncertainty at the working range, px: above it anywhere a failure "
                     "(requirement not met); 0: no requirement"),
      NumberField<O>("warn_uncertainty_px", &O::warn_uncertainty_px, Above(0), kInf, "", "a finite uncertainty > 0 px",
                     "projection uncertainty at the working range above which the verdict warns, px"),
      NumberField<O>("max_uncertain_share_percent", &O::max_uncertain_share_percent, Above(0), 100, "",
                     "a share above 0 and at most 100 %",
                     "the projection uncertainty at the working range above the warning level over more than this "
                     "share of the image: not usable yet, %")
          .WithPlaceholder("PERCENT"),
      NumberField<O>("max_relative_sigma_percent", &O::max_relative_sigma_percent, Above(0), Below(100), "",
                     "a share above 0 and below 100 % (a sigma as large as its value determines nothing)",
                     "a focal length or principal point with a sigma above this share of its value (or image size) "
                     "is not determined, %")
          .WithPlaceholder("PERCENT"),
      NumberField<O>("warn_relative_sigma_percent", &O::warn_relative_sigma_percent, Above(0), Below(100), "",
                     "a share above 0 and below 100 %",
                     "above this share (or the failure's, if smaller) a focal length or principal point is poorly "
                     "determined: a warning, %")
          .WithPlaceholder("PERCENT"),
      NumberField<O>("significance", &O::significance, Above(0), Below(0.5), "", "a level above 0 and below 0.5",
                     "significance level of the verdict's residual tests")
          .WithPlaceholder("ALPHA"),
      NumberField<O>("min_pattern_px", &O::min_pattern_px, 0, kInf, "", "a finite offset >= 0 px",
                     "a residual pattern whose largest fitted offset is under this is not reported, px"),
      IntField<O>("min_views", &O::min_views, 3, 100000, "3 to 100000 views", "fewer views used: a warning"),
      NumberField<O>("view_rms_factor", &O::view_rms_factor, Above(1), kInf, "", "a finite factor > 1",
                     "a view whose RMS is above this times the median view's: a warning")
          .WithPlaceholder("FACTOR"),
      NumberField<O>("same_pose_px", &O::same_pose_px, 0, kInf, "", "a finite distance >= 0 px",
                     "two views whose points differ by at most this RMS are one pose, px"),
      BoolField<O>("skip_cross_validation", &O::skip_cross_validation,
                   "no cross_validation finding (it calibrates the alternate halves of the views again: twice the time)"),
  };
}

}  // namespace

const std::vector<OptionField<VerdictOptions>>& VerdictOptionFields() {
  static const std::vector<OptionField<VerdictOptions>> fields = MakeVerdictOptionFields();
  return fields;
}

Status VerdictOptions::Validate() const { return CheckFields(VerdictOptionFields(), *this); }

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

std::string VerdictDefault(const char* field) {
  const OptionField<VerdictOptions>* f = FindField(VerdictOptionFields(), field);
  if (f == nullptr) ContractViolation("no verdict option named", field);
  const std::string unit = UnitOfField(field);
  return FieldText(*f, VerdictOptions{}) + (unit.empty() ? "" : " " + unit);
}

std::string VerdictOption(const char* field, const std::string& then) {
  return OptionFlag(VerdictOptionFields(), field) + " (default " + VerdictDefault(field) + then + ")";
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
