// SPDX-License-Identifier: Apache-2.0
// Which lens model do the views support (`calibrate --model auto`)? The candidates, each nested in
// the next (pinhole, opencv4, opencv5, opencv8: each holds the previous one's parameters at 0; then
// splined with the default grid, calibrate.h, on opencv8's core, whose knots represent opencv8's
// lens to a small fraction of the noise over the observed field: nested to that approximation, its P
// the knots as the observations determine them), are calibrated on the same views, and the leanest
// is kept that no richer one fits significantly better. Between nested calibrations A and B (B richer) of the same points, with whitened residual
// sums S = sigma^2 d (sigma the estimated pixel sigma, d = 2N - P the degrees of freedom):
//   F = ((S_A - S_B) / (d_A - d_B)) / (S_B / d_B),   F(d_A - d_B, d_B) distributed when A is right,
// the nested F test (exact to first order). The leanest candidate is kept that no richer one fits
// significantly better (every richer one that calibrated tested against it at `significance` over
// their number, Bonferroni's bound on the chance that any rejects a right model); a candidate that
// cannot be calibrated (undetermined views) is left out, and one whose points differ from a richer
// one's (outliers dropped otherwise) is not comparable, so not kept over it. The tests assume the
// noise white: where every parametric candidate leaves a pattern fixed in the image (the real sets in
// data/), the richer terms absorb part of it and test significant (the chessboard set: opencv8 against
// opencv5 F 4.8, p 0.002; splined against opencv8 F 4.6, p 2e-22, kept, at 564 px of worst
// uncertainty in the corners no view reaches): the comparison printed beside the choice says so, and
// the verdict's residual_pattern and projection_uncertainty say what the kept one leaves.
#pragma once

#include <limits>
#include <optional>
#include <string>
#include <vector>

#include "p4pcal/base/error.h"
#include "p4pcal/base/target.h"
#include "p4pcal/calibration/calibrate.h"

namespace p4pcal {

struct ModelCandidate {
  CameraModel model = CameraModel::kPinhole;
  Status status;                           // the calibration's error, when it failed
  std::optional<Calibration> calibration;  // when it succeeded
  // Per later (richer) candidate: the F test of this one against it, F and p (NaN: not comparable).
  std::vector<double> f_against_richer, p_against_richer;
  double worst_uncertainty_px = std::numeric_limits<double>::quiet_NaN();  // at the working range
  // Against the kept candidate (p4pcal diff at infinity): median difference and the 95th percentile
  // in units of their joint uncertainty (NaN for the kept one, or where either failed).
  double diff_median_px = std::numeric_limits<double>::quiet_NaN();
  double diff_p95_sigmas = std::numeric_limits<double>::quiet_NaN();
};

struct ModelChoice {
  std::vector<ModelCandidate> candidates;  // leanest first
  int chosen = -1;                         // index into candidates
  std::string summary;                     // one line: the kept model and why
};

// pinhole, opencv4, opencv5, opencv8, splined.
std::vector<CameraModel> AutoModelCandidates();

// Calibrates every candidate with `options` (its model replaced) and chooses; an error when no
// candidate calibrates (the leanest one's error) or `significance` is not in (0, 0.5).
StatusOr<ModelChoice> ChooseCameraModel(const PlanarTarget& target, int width_px, int height_px,
                                        const std::vector<CalibrationView>& views, const CalibrateOptions& options,
                                        double significance = 0.01);

}  // namespace p4pcal
