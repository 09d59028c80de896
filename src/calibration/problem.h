// SPDX-License-Identifier: Apache-2.0
// The state of one intrinsic calibration and the steps that work on it, shared by the files of
// src/calibration/: the solve (solve.cc), the Schur normal equations and covariance
// (normal_equations.cc), Zhang's start (start.cc), outlier passes (outliers.cc), the views'
// checks and collection (views.cc) and the projection-uncertainty grid
// (projection_uncertainty.cc). calibrate.cc runs them in order (calibrate.h says the math).
#pragma once

#include <algorithm>
#include <array>
#include <functional>
#include <limits>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "p4pcal/base/cancel.h"
#include "p4pcal/base/camera.h"
#include "p4pcal/base/error.h"
#include "p4pcal/base/splined_model.h"
#include "p4pcal/base/target.h"
#include "p4pcal/calibration/calibrate.h"
#include "p4pcal/calibration/residual_tests.h"
#include "base/projection.h"

namespace p4pcal::internal {

constexpr int kIntr = kNumIntrinsicParameters;
constexpr int kPose = internal::kNumPoseParameters;
constexpr int kWarp = 2;

// A view's points as the solve uses them: target (X, Y), the warp basis of mrcal's board model
// (1 - x_r^2, 1 - y_r^2 with x_r, y_r the point's position scaled to [-1, 1] across the board),
// the observation and 1 / s_i.
struct ViewPoints {
  std::vector<int> index;  // target point index of each entry
  std::vector<Eigen::Vector2d> xy_mm, warp_basis, pixels_px;
  std::vector<double> inverse_sigma;
  int size() const { return static_cast<int>(index.size()); }
};

// The state of the solve: intrinsics, warp, and the usable views' poses and points. A splined lens
// (lens kSplined) has its core in intrinsics[0..3] and its knots apart (2 nx ny, mrcal's order):
// global columns kIntr + kWarp + k (GlobalColumns).
struct Problem {
  std::array<double, kIntr> intrinsics{};
  std::array<double, kWarp> warp{};
  SplinedModel spline;        // kSplined only
  std::vector<double> knots;  // kSplined only
  std::vector<int> view;  // input view index of each usable view
  std::vector<std::array<double, kPose>> poses;
  std::vector<ViewPoints> points;
  std::vector<bool> free;  // per camera.h parameter: estimated
  LensModel lens = LensModel::kBrownConrady;  // LensOf(the model)
  bool fix_aspect = false;
  double aspect = 1.0;
  bool board_warp = false;

  int FreeIntrinsics() const { return static_cast<int>(std::count(free.begin(), free.end(), true)); }
  int NumKnots() const { return static_cast<int>(knots.size()); }
  // The global parameters the solve estimates: free intrinsics, the warp when fitted, the knots.
  int NumGlobal() const { return FreeIntrinsics() + (board_warp ? kWarp : 0) + NumKnots(); }
  int NumPoints() const {
    int n = 0;
    for (const ViewPoints& p : points) n += p.size();
    return n;
  }
  Intrinsics Camera(int width, int height) const {
    Intrinsics c;
    c.lens = lens;
    IntrinsicParameters p;
    std::copy(intrinsics.begin(), intrinsics.end(), p.begin());
    if (fix_aspect) p[1] = p[0] * aspect;
    c.SetParameters(p);
    c.width_px = width;
    c.height_px = height;
    if (lens == LensModel::kSplined) c.spline = std::make_shared<const SplineSurface>(SplineSurface{spline, knots});
    return c;
  }
};

struct SolveSummary {
  int iterations = 0;
  bool usable = false;
  std::string message;
};

// Per view: J = d(whitened residuals) / d(intrinsics 12, pose 6, warp 2, knots) and the residuals.
struct ViewJacobian {
  Eigen::Matrix<double, Eigen::Dynamic, kIntr, Eigen::RowMajor> intrinsics;
  Eigen::Matrix<double, Eigen::Dynamic, kPose, Eigen::RowMajor> pose;
  Eigen::Matrix<double, Eigen::Dynamic, kWarp, Eigen::RowMajor> warp;
  Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor> knots;  // no columns but a splined lens's
  Eigen::VectorXd residuals;
};

// The normal equations in Schur form: U (g x g), and per view W_i (g x 6) and V_i^-1.
struct Normal {
  std::vector<int> columns;
  Eigen::MatrixXd u, schur, schur_inverse;
  double conditioning = 0.0;         // smallest / largest eigenvalue of S in correlation form
  std::vector<std::string> weakest;  // the parameters of its eigenvector (|component| > 0.25)
  std::vector<Eigen::MatrixXd> w;
  std::vector<Eigen::Matrix<double, 6, 6>> v_inverse;
  double ssr = 0.0;                 // of the observations (whitened)
  double regularization_ssr = 0.0;  // of a splined lens's regularisation (SplineRegularization)
  // The global parameters the residuals lose to the fit: g - tr((S^-1 R)^2), R the regularisation's
  // information (normal_equations.cc; the count of free globals when there is none).
  double effective_globals = 0.0;
};

// mrcal's regularisation of a splined lens (mrcal.c): per knot, its correction Delta u along the
// knot's radial direction times 0.01 and across it times 0.1 (curl costs ten times more), as
// residuals beside the whitened pixel residuals; at the centre knot both times 0.01. Linear and
// per knot: the 2 x 2 block B_k of each knot (residuals B_k (Delta u_x, Delta u_y)), knots in order.
std::vector<Eigen::Matrix2d> SplineRegularization(const SplinedModel& model);

// The inverse of a symmetric positive definite `information`, exactly symmetric: a general inverse
// of a badly conditioned matrix (opencv8's 12 intrinsics) differs from its transpose by 1e-8 of its
// largest entry, which every covariance derived from it would carry into the files.
inline Eigen::MatrixXd SymmetricInverse(const Eigen::MatrixXd& information) {
  const Eigen::MatrixXd inverse = information.inverse();
  return 0.5 * (inverse + inverse.transpose());
}

// solve.cc: Levenberg-Marquardt over the free parameters (Ceres, dense Schur).
SolveSummary Solve(Problem* problem, const std::vector<bool>& free, int max_iterations, int threads,
                   const CancelFlag* cancel = nullptr);

// The Jacobian of view v at the current state; false when a point is behind the camera.
bool Linearize(const Problem& problem, size_t v, ViewJacobian* j);

// Whitened residual norms of every point, per view (infinite where a view cannot be evaluated),
// and the sum of their squares.
std::vector<std::vector<double>> ResidualNorms(const Problem& problem);
double SquaredSum(const std::vector<std::vector<double>>& norms);

// normal_equations.cc:
std::vector<int> GlobalColumns(const Problem& problem);
// A global column's name: the intrinsic's, warp_x, warp_y, or knot(ix,iy).du_x / .du_y (a grid `nx` wide).
std::string ColumnName(int column, LensModel lens, int nx = 0);
// The columns of the global parameters (GlobalColumns) of a view's Jacobian.
Eigen::MatrixXd GlobalJacobian(const ViewJacobian& j, const std::vector<int>& columns);
StatusOr<Normal> BuildNormal(const Problem& problem);
void FillViews(const Problem& problem, const Normal& normal, double s2, Calibration* result);
void FillCovariance(const Problem& problem, const Normal& normal, double s2, Calibration* result);

// start.cc:
// Homography target (X, Y) -> pixel of one view, or empty when the points are degenerate.
Eigen::Matrix3d Homography(const ViewPoints& p);
// How the closed-form start poses at a camera reproject: the RMS over the views with a pose, the
// views without one (neither the closed form nor IPPE puts their points in front of the camera),
// and the score that ranks starts: the RMS over the best three quarters of the views (infinite if
// one of those has no pose), so that one mislabelled view cannot choose the start (an absurd focal
// length that poses it beside one that does not).
struct StartFit {
  double rms_px = std::numeric_limits<double>::infinity();
  std::vector<double> view_rms;   // per problem view, px (infinite: no start pose)
  std::vector<int> without_pose;  // problem view indices
  double score = std::numeric_limits<double>::infinity();
};
StartFit StartPoses(const Intrinsics& camera, Problem* problem);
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

// residual_tests.cc: the tests of residual_tests.h at the solution.
ResidualTests TestResiduals(const Problem& problem, const Normal& normal, const Intrinsics& camera);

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
