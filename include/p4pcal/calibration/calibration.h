// SPDX-License-Identifier: Apache-2.0
// What a calibration is made from and what it gives: the camera models, the views and options
// that go in, and the result that comes out (the intrinsics with their covariance, each view's
// pose, the fit's diagnostics). Calibrate (calibrate.h) makes one, and says the math.
#pragma once

#include <limits>
#include <memory>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include <Eigen/Core>

#include "p4pcal/base/camera.h"
#include "p4pcal/base/error.h"
#include "p4pcal/base/option_fields.h"
#include "p4pcal/base/pose.h"
#include "p4pcal/base/run_control.h"
#include "p4pcal/base/target.h"
#include "p4pcal/calibration/calibration_record.h"
#include "p4pcal/calibration/residual_tests.h"
#include "p4pcal/vision/detection_status.h"

namespace p4pcal {

// Camera models in OpenCV's parameter order and meaning (camera.h):
//   pinhole  fx fy cx cy;  opencv4  + k1 k2 p1 p2;  opencv5  + k3 (OpenCV's default);
//   opencv8  + k4 k5 k6 (CALIB_RATIONAL_MODEL);
//   kb4      fx fy cx cy k1 k2 k3 k4: Kannala-Brandt, cv::fisheye's model (lens_models.h);
//   ds       fx fy cx cy xi alpha: double sphere (lens_models.h).
// The fisheye models start from a focal-length search (FocalSearch in start.cc) instead of
// Zhang's homographies, which assume a pinhole.
//   splined  mrcal's splined stereographic model (splined_model.h): the core fx fy cx cy and
//            2 nx ny knots. Fitted as mrcal fits it: the lean model `spline_start` first (opencv8,
//            or kb4 for a fisheye), its core then held, the knots started by least squares on the
//            lean model's projection and solved with the views' poses (and warp) under mrcal's
//            regularisation (SplineRegularization in src/calibration/problem.h). The grid, when
//            not given (`splined.nx` 0), is the default rule: order 3; the field F the lean
//            camera's horizontal stereographic extent of the image (its boundary's largest |u_x|,
//            or where the lens does not reach the boundary, as a fisheye's image circle, its field's
//            edge towards it; 5 % more, in whole degrees as mrcal names it); one knot interval per
//            200 px of image width (at least 2), the same spacing down the image's vertical extent,
//            plus the order's knots beyond the edges. The grid's fit is not checked against the
//            number of observations per knot: knots no observation reaches are held by the
//            regularisation alone, and the projection uncertainty there says so.
enum class CameraModel { kPinhole, kOpenCv4, kOpenCv5, kOpenCv8, kKb4, kDs, kSplined };
const char* CameraModelName(CameraModel model);
// The names above; "fisheye" is kb4 (OpenCV's); "splined:O:NX:NY:FOV_DEG" is splined with that grid
// (into *splined when not null; "splined" alone leaves it at nx = 0, the default rule).
StatusOr<CameraModel> ParseCameraModel(const std::string& name, SplinedModel* splined = nullptr);
// The text ParseCameraModel reads back: the model's name, with a splined grid "splined:O:NX:NY:FOV".
std::string CameraModelSpec(CameraModel model, const SplinedModel& grid = {});
// Indices (camera.h order) of the model's parameters.
std::vector<int> ModelParameters(CameraModel model);
// The lens the model's coefficients belong to (camera.h).
LensModel LensOf(CameraModel model);

// One view of the target: a pixel per target point, in target order.
struct CalibrationView {
  std::string name;                   // image path or label, for reports
  std::vector<Eigen::Vector2d> pixels_px;
  // Relative sigma of each point (1 = the common sigma; a corners file's level L gives 2^L);
  // 0 or negative: the point is not used. Empty: every point used with 1.
  std::vector<double> relative_sigma;
  // Anything but kOk (the target not found in the image, ...): the view has no points and is only
  // listed in the result, with `message`.
  DetectionStatus status = DetectionStatus::kOk;
  std::string message;
};

struct CalibrateOptions {
  CameraModel model = CameraModel::kOpenCv5;
  SplinedModel splined;                          // model splined: the grid (nx 0: the default rule)
  CameraModel spline_start = CameraModel::kOpenCv8;  // model splined: the lean model fitted first
  // A start instead of the closed form (OpenCV's CALIB_USE_INTRINSIC_GUESS): its intrinsics,
  // distortion included, of the model's lens; the views' poses still come from the closed form at it.
  std::optional<Intrinsics> initial;
  bool fix_aspect_ratio = false;     // fy / fx held at its start: 1, or the initial camera's
                                     // (OpenCV's CALIB_FIX_ASPECT_RATIO with a unit or given matrix)
  bool fix_principal_point = false;  // (cx, cy) held at the image centre
  bool zero_tangent = false;         // p1 = p2 = 0
  std::vector<std::string> fix;      // parameter names held at their start (distortion: 0)
  bool board_warp = false;           // mrcal's board flatness model (two parabolas, mm)
  double outlier_sigma = 0.0;        // K > 0: drop points beyond K sigma, re-solve; 0: off
  int max_outlier_passes = 10;
  double pixel_sigma_px = 0.0;       // > 0: fixed; 0: estimated from the residuals
  int max_iterations = 200;
  // The solve's threads (the numbers do not depend on them); with cancel set the solve stops at its
  // next iteration and Calibrate returns Interrupted; progress: not called.
  RunControl run;
  // A view whose points equal an earlier view's (within 1e-3 px: the same image read twice, or a
  // copy) is left out by default: its noise is the same noise, and counting it again would
  // shrink every standard deviation by sqrt(copies). true: every copy is used.
  bool keep_duplicates = false;
  // The projection-uncertainty grid: cells across the image, and the range of the points
  // (mm from the camera; 0: the median distance of the views' target origins).
  int uncertainty_grid_cols = 32;
  int uncertainty_grid_rows = 24;
  double working_range_mm = 0.0;

  Status Validate() const;  // names the offending field or parameter
};

// CalibrateOptions' fields as the CLI's flags and Python's keywords name them (option_fields.h):
// every field but `initial`, `splined` (given with `model`) and `run` (the caller's).
const std::vector<OptionField<CalibrateOptions>>& CalibrateOptionFields();

struct CalibratedView {
  std::string name;
  bool used = false;      // false: not in the solve (detection and message say why)
  DetectionStatus detection = DetectionStatus::kOk;  // the input's: not kOk, the view had no points
  std::string message;
  int duplicate_of = -1;  // not used as a copy of this view (index in the input), or -1
  Pose camera_from_target;
  int n_points = 0;       // points used in the final solve
  std::vector<int> outliers;  // target point indices (0-based) dropped as outliers
  double rms_px = 0.0;    // over the points used
  Matrix6d covariance = Matrix6d::Zero();  // (azimuth, pitch, roll [rad], tx, ty, tz [mm]), intrinsics included
  std::vector<Eigen::Vector2d> points_px;     // observations, per target point (NaN if not used)
  std::vector<Eigen::Vector2d> residuals_px;  // projection - observation, per target point (NaN if not used)

  // Detected, but left out of the solve (a copy, too few points, no start pose, ...; `message` says which).
  bool LeftOut() const { return !used && detection == DetectionStatus::kOk; }
  // "ok" (used), "not_used" (LeftOut) or the detection's status (no points): the views CSV's column.
  const char* StatusName() const { return used ? "ok" : LeftOut() ? "not_used" : DetectionStatusName(detection); }
};

// Standard deviation (px, along the worst direction) of where a point at `range_mm` from the
// camera projects, over a grid of pixels, in the spirit of mrcal: the point is held fixed in
// the frames of the calibration views (their mean), so that the intrinsics' error and the
// poses' correlated error are both counted. range_mm = infinity: directions only.
struct ProjectionUncertainty {
  double range_mm = 0.0;
  int cols = 0, rows = 0;
  std::vector<Eigen::Vector2d> pixels_px;  // cell centres, row-major
  std::vector<double> sigma_px;            // NaN where the model cannot unproject the pixel

  // The smallest and largest finite sigma_px (infinity and 0 when there is none).
  std::pair<double, double> Range() const;
};

// The solve as it ended: the problem of the views used (their points, outliers left out, and
// poses), its normal equations, the target and the options. Opaque (src/calibration/); Calibrate
// makes it, and what reasons about the calibration to first order (next_view.h) reads it, so
// that a result is all they need.
struct CalibrationState;

struct Calibration {
  CameraModel model = CameraModel::kOpenCv5;
  Intrinsics camera;
  std::vector<int> parameters;     // ModelParameters(model)
  std::vector<bool> free;          // per entry of `parameters`: estimated (false: held)
  IntrinsicsCovariance covariance = IntrinsicsCovariance::Zero();  // camera.h order, sigma^2 scaled
  Eigen::Vector2d board_warp_mm = Eigen::Vector2d::Zero();  // (k_x, k_y) when board_warp
  Eigen::Matrix2d board_warp_covariance = Eigen::Matrix2d::Zero();
  // A splined lens: the knots' covariance (2 nx ny square, camera.spline's order, sigma^2 scaled:
  // the regularisation's information included, so that knots no observation reaches have the
  // large variance the regularisation alone leaves them), the regularisation's share of the cost,
  // and the lean calibration it started from.
  Eigen::MatrixXd knots_covariance;
  double regularization_share = 0.0;
  struct LeanFit {  // the lean calibration a splined one started from, on its points
    CameraModel model = CameraModel::kOpenCv8;
    double rms_px = 0.0, ssr = 0.0;  // ssr whitened, as Calibration::ssr
    int n_parameters = 0, n_points = 0;
  };
  std::optional<LeanFit> spline_start;
  double rms_without_warp_px = 0.0;  // the same solve without the warp (board_warp only)

  double rms_px = 0.0;          // sqrt(SSR / N) in px: OpenCV's avg_reprojection_error
  double ssr = 0.0;             // the whitened residuals' sum of squares (point i divided by s_i)
  double sigma_px = 0.0;        // sigma the covariance is scaled by
  bool sigma_estimated = false;
  int n_points = 0;             // N
  int n_parameters = 0;         // P (a splined lens: its knots as the degrees of freedom the residuals
                                // lose to them, g - tr((S^-1 R)^2) with R the regularisation's
                                // information, rounded: E[SSR] = sigma^2 (2N - P))
  int degrees_of_freedom = 0;   // 2N - P
  int n_outliers = 0;
  // Observability: the smallest over the largest eigenvalue of the information matrix of the
  // free intrinsics (and warp), the poses marginalised, in correlation form; and the parameters
  // of its eigenvector (those with |component| > 0.25): the combination the views determine worst.
  double information_conditioning = 0.0;
  std::vector<std::string> weakest_parameters;
  ResidualTests residual_tests;  // residual_tests.h
  std::vector<CalibratedView> views;  // one per input view, in input order
  std::vector<ProjectionUncertainty> projection_uncertainty;  // at the range, then at infinity
  int iterations = 0;
  std::string start;            // which start was kept: zhang, zhang_centred_principal_point, focal_search, given
  // What the calibration held that was asked free, and why, or empty. The double sphere's
  // Jacobian is rank deficient at xi = 0 for any data (d/dxi = -fx d/dfx - fy d/dfy +
  // (1 - 2 alpha) d/dalpha there): a lens whose best fit is there has xi held at 0.
  std::string note;
  double solve_seconds = 0.0;        // wall time of the start and the solves
  double uncertainty_seconds = 0.0;  // of the covariances and the projection-uncertainty grids
  // Calibrate's solve state at the solution (shared by copies: it is never changed); null for a
  // Calibration made otherwise.
  std::shared_ptr<const CalibrationState> state;

  Eigen::VectorXd StdDev() const;  // per entry of `parameters`
  // `covariance` and a splined lens's knots_covariance as one, over CameraParameterVector's order
  // (camera.h); the core and knots do not covary (the core is held).
  Eigen::MatrixXd ParameterCovariance() const;
  // The calibration record camera files carry (calibration_record.h).
  CameraCalibrationInfo Info() const;
};

}  // namespace p4pcal
