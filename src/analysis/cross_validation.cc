// SPDX-License-Identifier: Apache-2.0
// The cross-validation of a calibration by alternate halves of its views (cross_validation.h).
#include "p4pcal/analysis/cross_validation.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>
#include <vector>

#include "p4pcal/analysis/projection_diff.h"
#include "p4pcal/base/io.h"
#include "analysis/verdict_internal.h"

namespace p4pcal {

namespace {

constexpr const char* kCaveat =
    " (halves of one capture share its model error and detector: agreement does not prove the model)";

}  // namespace

Finding CrossValidationFinding(const PlanarTarget& target, int width_px, int height_px,
                               const std::vector<CalibrationView>& views, const CalibrateOptions& options,
                               const Calibration& full, double max_sigmas) {
  Finding f = internal::MakeFinding(VerdictCheck::kCrossValidation, std::numeric_limits<double>::quiet_NaN(), max_sigmas, "sigma",
                                    OptionFlag(VerdictOptionFields(), "skip_cross_validation"));
  std::vector<CalibrationView> halves[2];
  int used = 0;
  for (size_t i = 0; i < views.size(); ++i) {
    const bool in_solve = full.views.size() == views.size() ? full.views[i].used : views[i].status == DetectionStatus::kOk;
    if (in_solve) halves[used++ % 2].push_back(views[i]);
  }
  if (used < 6) {
    f.summary = "not made: " + std::to_string(used) + " views used, fewer than 6 to split into halves of 3";
    return f;
  }
  StatusOr<Calibration> a = Calibrate(target, width_px, height_px, halves[0], options);
  StatusOr<Calibration> b = Calibrate(target, width_px, height_px, halves[1], options);
  const std::string sizes = std::to_string(halves[0].size()) + " and " + std::to_string(halves[1].size()) + " views";
  if (!a.ok() || !b.ok()) {
    f.severity = Severity::kWarning;
    f.summary = "a half of the views (alternate halves of " + sizes + ") does not calibrate alone: " +
                (a.ok() ? b : a).status().message();
    f.action = "add views: each half of a set should determine the camera by itself";
    return f;
  }
  ProjectionDiffOptions diff_options;
  diff_options.max_sigmas = max_sigmas;
  if (!full.projection_uncertainty.empty() && std::isfinite(full.projection_uncertainty[0].range_mm)) {
    diff_options.range_mm = full.projection_uncertainty[0].range_mm;
  }
  const Eigen::MatrixXd ca = a->ParameterCovariance(), cb = b->ParameterCovariance();
  StatusOr<ProjectionDiff> d = DiffProjections(a->camera, &ca, b->camera, &cb, diff_options);
  if (!d.ok()) {
    f.summary = "not made: the halves (" + sizes + ") cannot be compared: " + d.status().message();
    return f;
  }
  double worst = 0;
  for (const ProjectionDiffMap& m : d->maps) worst = std::max(worst, std::isfinite(m.sigmas_p95) ? m.sigmas_p95 : 0.0);
  f.figure = worst;
  f.summary = "alternate halves of the views (" + sizes + "): " + d->summary + kCaveat;
  if (d->consistent) return f;
  f.severity = Severity::kWarning;
  f.action = "the uncertainty is too small for this capture: look for a lens or focus that changed between views, "
             "or a model error that differs between them (residual_pattern); until then, trust the difference of "
             "the halves over the uncertainty map";
  return f;
}

StatusOr<Verdict> JudgeWithCrossValidation(const PlanarTarget& target, const std::vector<CalibrationView>& views,
                                           const CalibrateOptions& options, const Calibration& full,
                                           const VerdictOptions& verdict_options) {
  if (Status s = verdict_options.Validate(); !s.ok()) return s;
  CalibrateOptions kept = options;
  kept.model = full.model;  // --model auto's choice
  const Finding halves = CrossValidationFinding(target, full.camera.width_px, full.camera.height_px, views, kept, full);
  return JudgeCalibration(full, verdict_options, {halves});
}

}  // namespace p4pcal
