// SPDX-License-Identifier: Apache-2.0
// Intrinsic calibration from views of a planar target, with the uncertainty of every result.
//
// Start: Zhang's closed form from the per-view homographies (zero skew), the same with the
// principal point at the image centre ((w - 1) / 2, (h - 1) / 2, OpenCV's start), and a search
// for the focal length whose closed-form poses reproject best (no homography: for views in the
// distorted corners, as partial views are); the one whose views reproject best is kept. Each
// view's pose then comes from p4pcal's closed form (closed_form.h) on the normalised points, as
// `pose` starts (OpenCV's IPPE for a view where it has none). Then one Ceres problem over the
// intrinsics, the optional board warp and every view's pose (rvec, t), Levenberg-Marquardt with
// the dense Schur complement (the poses are eliminated: views are independent given the
// intrinsics). The rational model is solved in two stages (k1 k2 p1 p2 first, then all), which
// keeps wide-angle lenses out of the local minima a single stage from zero distortion finds.
//
// Residuals: reprojection errors in px, point i divided by its relative sigma s_i (1, or
// 2^level from a corners file). Uncertainty:
//   sigma^2   given, or estimated  SSR / (2N - P),  N points used, P free parameters in all
//             (free intrinsics + 2 for the warp + 6 per view); docs/conventions.md.
//   Cov(intrinsics, warp) = sigma^2 S^-1, S = U - sum_i W_i V_i^-1 W_i^T  (the poses marginalised)
//   Cov(pose_i) = sigma^2 (V_i^-1 + V_i^-1 W_i^T S^-1 W_i V_i^-1)          (intrinsics included)
// with U, W_i, V_i the blocks of J^T J. A parameter combination that the data cannot determine
// (S singular in correlation form, e.g. every view parallel to the image plane: the focal
// length) is an error naming the parameters, not an inverted matrix.
#pragma once

#include <string>
#include <vector>

#include "p4pcal/base/camera.h"
#include "p4pcal/base/error.h"
#include "p4pcal/base/splined_model.h"
#include "p4pcal/base/target.h"
#include "p4pcal/calibration/calibration.h"

namespace p4pcal {

// Calibrates from `views` of `target` in images of width x height px. Views that cannot be used
// (fewer than 4 points, collinear points, no closed-form pose) are reported in the result and
// left out; fewer than 3 usable views, a degenerate set or a model whose every parameter is held
// is an error.
StatusOr<Calibration> Calibrate(const PlanarTarget& target, int width_px, int height_px,
                                const std::vector<CalibrationView>& views,
                                const CalibrateOptions& options = {});

// The splined grid of calibrate.h's default rule for `camera` (a lean calibration of the lens): fails
// where the camera unprojects none of its image's boundary.
StatusOr<SplinedModel> DefaultSplinedGrid(const Intrinsics& camera);

// How a calibration's observations cover the knot intervals (the cells between knots, in u) of
// `grid`: each observation's ray by `c.camera`, its stereographic u on the grid. A grid the data
// determines has at least kMinPointsPerKnotCell observations in the median cell that holds any:
// 4 points, 8 residuals for a cell's 2 knot corrections, so that the noise is averaged where the
// views reach (at 1 point per cell the knots interpolate it); cells no view reaches are the
// regularisation's, and their uncertainty says so.
struct SplinedGridSupport {
  int cells_observed = 0;        // knot cells holding an observation
  double points_per_cell = 0.0;  // median over those cells of their observations
  // Per knot (nx ny, row by row): the observations whose patch holds it. 0: no observation
  // constrains the knot; only the regularisation holds it (mrcal-show-splined-model-correction's
  // "unconstrained" knots).
  std::vector<int> knot_points;
};
inline constexpr double kMinPointsPerKnotCell = 4.0;
SplinedGridSupport SupportOfGrid(const Calibration& c, const SplinedModel& grid);

// The error of a set of views that cannot determine a parameter (exactly degenerate) is of kind
// StatusKind::kUndetermined and begins with this; a near-degenerate set calibrates and its verdict
// fails (analysis/verdict.h).
inline constexpr const char* kUndeterminedViews = "degenerate set of views";
// What such an error advises.
inline constexpr const char* kTiltAdvice = "tilt the board 20-50 deg about both axes in several views";

}  // namespace p4pcal
