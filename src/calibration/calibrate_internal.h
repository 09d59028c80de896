// SPDX-License-Identifier: Apache-2.0
// The steps of a calibration that read its options or write its result (calibration.h), each on
// the solve's state (problem.h) and each in its own file: the covariances and views
// (normal_equations.cc), the start (start.cc), the projection-uncertainty grid
// (projection_uncertainty.cc), the splined lens (splined_fit.cc), outlier passes (outliers.cc) and
// the views' checks and collection (views.cc). calibrate.cc runs them in order (calibrate.h says
// the math); next_view.cc reuses the grid's and the views'.
#pragma once

#include <functional>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "p4pcal/base/camera.h"
#include "p4pcal/base/error.h"
#include "p4pcal/base/splined_model.h"
#include "p4pcal/base/target.h"
#include "p4pcal/calibration/calibration.h"
#include "calibration/problem.h"

namespace p4pcal {

// calibration.h: what Calibrate leaves in Calibration::state.
struct CalibrationState {
  PlanarTarget target;
  CalibrateOptions options;  // as given, without the caller's run control
  internal::Problem problem;  // at the solution, of the views used
  internal::Normal normal;    // of `problem`
};

}  // namespace p4pcal

namespace p4pcal::internal {

// normal_equations.cc: each view's pose and covariance, and the intrinsics' (and warp's and knots')
// covariance, at sigma^2 = s2.
void FillViews(const Problem& problem, const Normal& normal, double s2, Calibration* result);
void FillCovariance(const Problem& problem, const Normal& normal, double s2, Calibration* result);

// start.cc:
// The start (calibrate.h): Zhang's, a focal-length search or the given intrinsics, whichever
// poses reproject best; views whose points fit no pose at it (mislabelled ids) are dropped and
// the start chosen again without them, then views without a start pose; `listed` says why.
Status ChooseStart(const CalibrateOptions& options, const std::vector<Eigen::Matrix3d>& homographies, int width_px,
                   int height_px, Problem* problem, std::string* start_name, std::vector<CalibratedView>* listed);

// projection_uncertainty.cc:
ProjectionUncertainty ProjectionUncertaintyGrid(const Problem& problem, const Normal& normal,
                                                const Intrinsics& camera, double sigma, double range_mm,
                                                int cols, int rows);
// The grid's terms that stay when views are added (next_view.cc scores its candidates with them):
// per cell the point, dq/dp, a_g by its nonzero columns (a splined lens: the core and the 16 knots of
// the cell's patch) and the sum over the problem's views of a_v V_v^-1 a_v^T, with a_v the pixel's
// derivative by view v's pose without the mean frame's 1/V. The sum over views of W_v V_v^-1 a_v^T
// is linear in the cell's point p: H (1, p_x, p_y, p_z) (x) dq/dp^T, H = sum W_v V_v^-1 PoseBasis_v
// over the views, g x 12 for the whole grid (projection_uncertainty.cc).
struct ProjectionGrid {
  using GlobalByTwelve = Eigen::Matrix<double, Eigen::Dynamic, 12>;
  // A pixel depends on at most the 12 intrinsics and a splined patch's 16 knots (x and y: 32):
  // sized on the stack, so that next-view's thousands of evaluations allocate nothing per cell.
  static constexpr int kMaxColumns = 48;
  using TwoByColumns = Eigen::Matrix<double, 2, Eigen::Dynamic, Eigen::RowMajor, 2, kMaxColumns>;
  struct Cell {
    bool valid = false;  // the pixel has a bearing
    Eigen::Vector3d point = Eigen::Vector3d::Zero();
    Eigen::Matrix<double, 2, 3> dq_dp = Eigen::Matrix<double, 2, 3>::Zero();
    std::vector<int> a_columns;  // of g where a_g is not zero
    TwoByColumns a_g;            // those columns
    Eigen::Matrix2d sum_ava = Eigen::Matrix2d::Zero();
  };
  ProjectionUncertainty layout;  // range, cells and pixels; no sigmas
  bool infinite = false;
  int views = 0;
  GlobalByTwelve h;
  std::vector<Cell> cells;  // one per layout pixel
};
ProjectionGrid PrecomputeProjectionGrid(const Problem& problem, const Normal& normal, const Intrinsics& camera,
                                        double range_mm, int cols, int rows);
// One view beyond the grid's: its pose and its Schur blocks.
struct ExtraView {
  std::array<double, kPose> pose{};
  Eigen::MatrixXd w;  // g x 6
  Eigen::Matrix<double, 6, 6> v_inverse;
};
// The grid's sigmas (px) at the information whose inverse Schur complement is `schur_inverse`,
// with `extra` (null: none) among the frames.
ProjectionUncertainty EvaluateProjectionGrid(const ProjectionGrid& grid, const Eigen::MatrixXd& schur_inverse,
                                             double sigma, const ExtraView* extra);

// splined_fit.cc: the lean fit in *problem made a splined lens of grid `grid` (nx 0: DefaultSplinedGrid
// of the lean camera): the core kept, the knots fitted by least squares to the lean model's projection
// over the image, the warp cleared (SolveFromStart fits it again in its own stage).
Status ConvertToSplined(const SplinedModel& grid, int width_px, int height_px, Problem* problem);
// The lean fit in *problem, for the F test of the splined model against it (verdict.h).
Calibration::LeanFit LeanFitOf(const Problem& problem, CameraModel model);

// outliers.cc:
Status RejectOutliers(const CalibrateOptions& options, int n_global, Problem* problem, Calibration* result,
                      const std::function<Status()>& solve);

// views.cc:
// The frame of mrcal's warp basis: the target's points' bounding-box centre and half extent (mm).
struct BoardFrame {
  Eigen::Vector2d mid, half;
};
BoardFrame BoardFrameOf(const PlanarTarget& target);
// The usable points of one view into *p (with the warp basis of the target scaled to [-1, 1] in
// `frame`); why the view is not usable (too few points, on one line, spanning too few px), or empty.
std::string UsablePoints(const CalibrationView& in, const PlanarTarget& target, const BoardFrame& frame, ViewPoints* p);
std::vector<Eigen::Matrix3d> CollectViews(const PlanarTarget& target, const std::vector<CalibrationView>& views,
                                          bool keep_duplicates, Problem* problem,
                                          std::vector<CalibratedView>* out_views);
Status CheckImageSize(int width_px, int height_px);
Status CheckPointsInImage(const std::vector<CalibrationView>& views, int width_px, int height_px);

}  // namespace p4pcal::internal
