// SPDX-License-Identifier: Apache-2.0
// Do two halves of the views agree? The views that calibrated, split alternately (the 1st, 3rd, ...
// and the 2nd, 4th, ... in input order), each half calibrated with the same options, and the two
// compared as `p4pcal diff` does (projection_diff.h: at the calibration's working range and at
// infinity, with both halves' covariances). Halves differing beyond their uncertainty say that the
// uncertainty is too small for this capture (a model error that differs between its views, a lens
// that moved, a focus changed). Halves of one capture share its model error and its detector's
// bias, so agreement does not prove the model: the finding says so beside its number.
#pragma once

#include <vector>

#include "p4pcal/analysis/verdict.h"
#include "p4pcal/base/target.h"
#include "p4pcal/calibration/calibrate.h"

namespace p4pcal {

// The verdict's `cross_validation` finding for `full`, the calibration of `views` with `options`:
// figure the 95th percentile of the halves' difference in sigma (worst of the maps), threshold
// `max_sigmas` (3, as diff's); a warning when they differ beyond it or a half does not calibrate
// alone; ok, saying why, with fewer than 6 usable views.
Finding CrossValidationFinding(const PlanarTarget& target, int width_px, int height_px,
                               const std::vector<CalibrationView>& views, const CalibrateOptions& options,
                               const Calibration& full, double max_sigmas = 3.0);

// The verdict on `full` (JudgeCalibration) with the cross_validation finding among its findings
// (the halves calibrated with `options`, its model replaced by the calibration's own); what
// `p4pcal calibrate` and Python's calibrate both judge by.
StatusOr<Verdict> JudgeWithCrossValidation(const PlanarTarget& target, const std::vector<CalibrationView>& views,
                                           const CalibrateOptions& options, const Calibration& full,
                                           const VerdictOptions& verdict_options = {});

}  // namespace p4pcal
