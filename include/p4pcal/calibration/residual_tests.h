// SPDX-License-Identifier: Apache-2.0
// Are a calibration's residuals what its noise model says? Two tests, computed by Calibrate at
// the solution (calibrate.h) and judged by the verdict (analysis/verdict.h).
//
// Distribution: the whitened residual components z (x and y of every point, divided by their
// relative sigma and by their own RMS, so that the test is of the shape, not the scale) against
// N(0, 1): Kolmogorov-Smirnov's D with its asymptotic p-value over n = 2N components, and the
// excess kurtosis with its standard error sqrt(24 / n).
//
// Structure: the residuals binned (over an 8 x 6 grid of image cells, an (x, y) offset per cell;
// or by radius from the principal point, a radial offset per ring of 8) and tested for the
// offsets, as nested least squares: the calibration's model against the same model plus one
// offset per bin. With J the problem's whitened Jacobian (intrinsics, warp and every view's pose)
// and Z the bins' regressors, the extra fit reduces the residual sum of squares by
//   dSSR = (Z^T r)^T M^+ (Z^T r),  M = Z^T (I - J (J^T J)^-1 J^T) Z   (M by the Schur complement)
// and F = (dSSR / q) / ((SSR - dSSR) / (2N - P - q)), q = rank M, is F(q, 2N - P - q) distributed
// when the model is right and the noise Gaussian: exact to first order, whatever sigma is.
// A small p-value is structure the model leaves: a lens model too simple, or a board not flat.
#pragma once

#include <limits>
#include <string>
#include <vector>

#include <Eigen/Core>

namespace p4pcal {

struct ResidualDistributionTest {
  int n = 0;                                                    // residual components
  double ks_statistic = std::numeric_limits<double>::quiet_NaN();  // sup |F_n - Phi|
  double ks_p_value = std::numeric_limits<double>::quiet_NaN();
  double excess_kurtosis = std::numeric_limits<double>::quiet_NaN();  // 0 for a Gaussian
  double kurtosis_standard_error = std::numeric_limits<double>::quiet_NaN();
};

// The image cells of the residual-pattern test (its figure draws the same).
inline constexpr int kResidualCellCols = 8, kResidualCellRows = 6;

struct ResidualStructureTest {
  std::string binning;        // "image_cells" (8 x 6) or "radius" (8 rings)
  int dof_pattern = 0;        // q
  int dof_residual = 0;       // 2N - P - q
  double f_statistic = std::numeric_limits<double>::quiet_NaN();
  double p_value = std::numeric_limits<double>::quiet_NaN();
  double pattern_rms_px = 0;  // RMS over the bins of their miss (px): the effect's size
  double worst_offset_px = 0; // the largest miss (px), in
  double worst_offset_sigma_px = 0;  // its standard error
  std::string worst_bin;      // e.g. "cell (col 8, row 1) of 8 x 6", "radius 480..540 px"
  // Per bin (cells row-major; rings from the centre out): the miss, the largest over the bin's
  // points of the fitted offsets' part the model cannot take up ((I - H) Z delta: the calibrated
  // model's error at the point, to first order; bounded by the residuals, where the offsets delta
  // themselves are not when the model nearly spans a bin), and its standard error per component,
  // from sigma^2 Z^T (I - H) M^+ (I - H) Z with sigma^2 = (SSR - dSSR) / (2N - P - q); NaN where
  // the bin holds no point or the test could not be made. The verdict compares them with the
  // projection uncertainty there.
  std::vector<double> bin_offset_px, bin_offset_sigma_px;
  double max_radius_px = 0;   // rings: the outer radius from the principal point (px)
};

// The bin of `px` in test `t` (its binning, and for rings the principal point of `cx_px`, `cy_px`):
// the cell or ring index into bin_offset_px; -1 outside every ring.
int ResidualBin(const ResidualStructureTest& t, const Eigen::Vector2d& px, int width_px, int height_px, double cx_px,
                double cy_px);

struct ResidualTests {
  ResidualDistributionTest distribution;
  ResidualStructureTest image_cells, radius;
};

}  // namespace p4pcal
