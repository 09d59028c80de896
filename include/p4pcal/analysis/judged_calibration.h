// SPDX-License-Identifier: Apache-2.0
// Calibrate, then judge: the one sequence `p4pcal calibrate` and Python's `calibrate` both run
// (the solve, then the verdict with the cross-validation of the views' halves), and the one rule
// for whether its camera file may be written.
#pragma once

#include <vector>

#include "p4pcal/analysis/verdict.h"
#include "p4pcal/base/error.h"
#include "p4pcal/base/target.h"
#include "p4pcal/calibration/calibrate.h"

namespace p4pcal {

struct JudgedCalibration {
  Calibration calibration;
  Verdict verdict;
};

// The verdict on `calibration` (made from `views` with `options`): JudgeWithCrossValidation, or
// without the halves' finding with verdict_options.skip_cross_validation (cross_validation.h).
StatusOr<Verdict> JudgeCalibrationOf(const PlanarTarget& target, const std::vector<CalibrationView>& views,
                                     const CalibrateOptions& options, const Calibration& calibration,
                                     const VerdictOptions& verdict_options);

// Calibrate (calibrate.h), then JudgeCalibrationOf. The verdict options are checked before the solve.
StatusOr<JudgedCalibration> CalibrateAndJudge(const PlanarTarget& target, int width_px, int height_px,
                                              const std::vector<CalibrationView>& views,
                                              const CalibrateOptions& options = {},
                                              const VerdictOptions& verdict_options = {});

// Whether a camera file may be written for a calibration with this verdict: not when the views do
// not determine the focal length or principal point (the determined_parameters failure), an
// error of kind kUndetermined saying so with the finding's summary and action.
Status CameraFileAllowed(const Verdict& verdict);

}  // namespace p4pcal
