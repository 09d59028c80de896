// SPDX-License-Identifier: Apache-2.0
#include "p4pcal/analysis/judged_calibration.h"

#include <utility>

#include "p4pcal/analysis/cross_validation.h"

namespace p4pcal {

StatusOr<Verdict> JudgeCalibrationOf(const PlanarTarget& target, const std::vector<CalibrationView>& views,
                                     const CalibrateOptions& options, const Calibration& calibration,
                                     const VerdictOptions& verdict_options) {
  return verdict_options.skip_cross_validation ? JudgeCalibration(calibration, verdict_options)
                                               : JudgeWithCrossValidation(target, views, options, calibration, verdict_options);
}

StatusOr<JudgedCalibration> CalibrateAndJudge(const PlanarTarget& target, int width_px, int height_px,
                                              const std::vector<CalibrationView>& views,
                                              const CalibrateOptions& options, const VerdictOptions& verdict_options) {
  if (Status s = verdict_options.Validate(); !s.ok()) return s;
  StatusOr<Calibration> calibration = Calibrate(target, width_px, height_px, views, options);
  if (!calibration.ok()) return calibration.status();
  StatusOr<Verdict> verdict = JudgeCalibrationOf(target, views, options, *calibration, verdict_options);
  if (!verdict.ok()) return verdict.status();
  return JudgedCalibration{std::move(*calibration), std::move(*verdict)};
}

Status CameraFileAllowed(const Verdict& verdict) {
  const Finding* failed = verdict.Failed(VerdictCheck::kDeterminedParameters);
  if (failed == nullptr) return Status::Ok();
  return Status::Undetermined(failed->summary + " (no camera file written): " + failed->action);
}

}  // namespace p4pcal
