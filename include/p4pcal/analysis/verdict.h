// SPDX-License-Identifier: Apache-2.0
// Is a calibration good enough, and if not, what to do: a list of findings, each the check, the
// measured figure, the threshold (and the option that sets it), a severity and one sentence of
// action. The checks, in order (docs/verdict.md says each one's reasoning):
//   determined_parameters      the focal lengths' and principal point's relative standard
//                              deviation, and the conditioning of the information matrix
//   projection_uncertainty     at the working range, and at infinity: the share of the image at
//                              <= 0.1 px, <= 1 px and above, and where the worst region is; above
//                              1 px over more than half the image at the working range: a failure
//   coverage                   image cells (8 x 6) with no observation
//   view_rms                   views whose RMS is above twice the median
//   view_count                 fewer views than recommended
//   duplicate_views            copies of a view left out, or identical views used
//   same_pose_views            views whose every point is within a pixel of another view's
//   residual_distribution      the residuals against N(0, sigma) (residual_tests.h)
//   lens_model                 a radial pattern: the model too simple (residual_tests.h)
//   residual_pattern           a pattern over the image cells (residual_tests.h); either a
//                              failure where the pattern exceeds 3 times the projection uncertainty
//                              there (the uncertainty understated by the model's error)
//   distortion_terms           terms whose sigma exceeds their value, and Wald's F test of the terms
//                              a leaner model drops: not distinguishable from 0, a warning naming it
//   pixel_sigma                an estimated sigma of 0: no uncertainty exists
//   cross_validation           alternate halves of the views against each other (cross_validation.h;
//                              computed by the caller from the views, passed as `more`)
#pragma once

#include <limits>
#include <string>
#include <vector>

#include "p4pcal/base/error.h"
#include "p4pcal/base/option_fields.h"

namespace p4pcal {

struct Calibration;

enum class Severity { kOk, kWarning, kFailure };
const char* SeverityName(Severity severity);  // ok, warning, failure

// What a failure means for the calibration as a whole, mildest first: the projection uncertainty
// above --max-uncertainty (kRequirementNotMet); a calibration whose uncertainty fails the user
// (above 1 px over most of the image, or understated where the model misses by more: kNotUsableYet,
// with an action); the focal length or principal point not determined (kNotUsable).
enum class Usability { kUsable, kRequirementNotMet, kNotUsableYet, kNotUsable };
// "usable", "does not meet the requirement", "not usable yet", "not usable"
const char* UsabilityName(Usability usability);

// The checks above; VerdictCheckName gives each one's name (as above, and
// projection_uncertainty_at_infinity for the second map).
enum class VerdictCheck {
  kDeterminedParameters,
  kProjectionUncertainty,
  kProjectionUncertaintyAtInfinity,
  kCoverage,
  kViewRms,
  kViewCount,
  kDuplicateViews,
  kSamePoseViews,
  kResidualDistribution,
  kLensModel,
  kResidualPattern,
  kDistortionTerms,
  kPixelSigma,
  kCrossValidation,
};
const char* VerdictCheckName(VerdictCheck check);
StatusOr<VerdictCheck> ParseVerdictCheck(const std::string& name);

struct Finding {
  VerdictCheck check = VerdictCheck::kDeterminedParameters;
  Severity severity = Severity::kOk;
  const char* name() const { return VerdictCheckName(check); }  // the check's name
  double figure = std::numeric_limits<double>::quiet_NaN();     // the measured figure, in `unit`
  double threshold = std::numeric_limits<double>::quiet_NaN();  // the figure's limit, in `unit`
  std::string unit;                    // px, %, views, cells, p-value, ...
  std::string option;                  // the option that sets the threshold, and its default
  std::string summary;                 // what was found, with the numbers
  std::string action;                  // what to do (empty when ok)
  Usability failure_means = Usability::kNotUsableYet;  // when severity is kFailure
};

// The coverage check's cells over the image (the calibration report's coverage figure draws the same).
inline constexpr int kCoverageCols = 8, kCoverageRows = 6;

struct VerdictOptions {
  // The projection uncertainty at the working range: above `max_uncertainty_px` anywhere in the
  // image a failure (0: no requirement), above `warn_uncertainty_px` a warning.
  double max_uncertainty_px = 0.0;
  double warn_uncertainty_px = 1.0;
  // Above warn_uncertainty_px over more than this share of the image (%) at the working range: not
  // usable yet (a failure), whatever max_uncertainty_px says.
  double max_uncertain_share_percent = 50.0;
  // A focal length (or principal point, relative to the image size) whose standard deviation is
  // above this share of its value (%) is not determined by the views: a failure; above the warning
  // share (or the failure's, if smaller), a warning.
  double max_relative_sigma_percent = 5.0;
  double warn_relative_sigma_percent = 1.0;
  double significance = 0.01;   // of the residual tests
  // A residual pattern whose largest fitted offset is under this (px) is not reported, however
  // significant: it is below the 0.1 px the projection uncertainty is reported against.
  double min_pattern_px = 0.1;
  int min_views = 10;           // fewer: a warning
  double view_rms_factor = 2.0; // a view's RMS above this times the median: a warning
  double same_pose_px = 1.0;    // two views whose points differ by at most this RMS: one pose
  // CalibrateAndJudge (judged_calibration.h): no cross_validation finding, which calibrates the
  // alternate halves of the views again (twice the time).
  bool skip_cross_validation = false;

  Status Validate() const;  // names the offending field (VerdictOptionFields' ranges)
};

// The field table of VerdictOptions (base/option_fields.h): the CLI's flags of calibrate's verdict
// and Python's keywords are made from it.
const std::vector<OptionField<VerdictOptions>>& VerdictOptionFields();

struct Verdict {
  std::vector<Finding> findings;  // every check, in the order above
  std::string headline;           // one line: the overall judgement first, then the main finding

  Severity severity() const;      // the worst of the findings
  Usability usability() const;    // the worst failure's meaning; kUsable without a failure
  // The finding of `check` that is a failure, or nullptr.
  const Finding* Failed(VerdictCheck check) const;
};

// Judges `calibration` (its uncertainty maps, residual tests and views) by `options`; `more`, the
// findings of checks that need the views themselves (cross_validation.h), after the others.
StatusOr<Verdict> JudgeCalibration(const Calibration& calibration, const VerdictOptions& options = {},
                                   const std::vector<Finding>& more = {});

}  // namespace p4pcal
