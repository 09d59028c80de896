// SPDX-License-Identifier: Apache-2.0
// The state of one intrinsic calibration and the operations on it alone, shared by the files of
// src/calibration/: the solve (solve.cc), the Schur normal equations (normal_equations.cc) and the
// start's homographies and poses (start.cc). It knows nothing of the calibration's options and
// result (calibration.h): the steps that read or write those are in calibrate_internal.h.
#pragma once

#include <algorithm>
#include <array>
#include <functional>
#include <limits>
#include <memory>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "p4pcal/base/cancel.h"
#include "p4pcal/base/camera.h"
#include "p4pcal/base/error.h"
#include "p4pcal/base/splined_model.h"
#include "p4pcal/base/target.h"
#include "base/projection.h"

namespace ceres {
class CostFunction;
template <typename T>
class OrderedGroups;
using ParameterBlockOrdering = OrderedGroups<double*>;
class Problem;
}  // namespace ceres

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

// What the data determine, from S in correlation form C (unit diagonal): the smallest eigenvalue's
// ratio to the largest and its eigenvector. Up to 64 columns (every parametric model) by the
// eigendecomposition; a splined lens's 1000 and more by C's Cholesky factor (1216 columns: 0.4 s
// where the eigendecomposition and an LU inverse took 1.2), whose inverse is then C^-1, and power
// iteration on C^-1 and on C for the two ends of the spectrum: a direction with lambda below 1e-13
// of the largest (rounding, in an exactly degenerate set) either fails the factorisation or stands
// far out of the rest, where power iteration converges at once; the eigendecomposition then names
// it. (normal_equations.cc; a rig's globals too, rig.cc.)
struct Observability {
  bool determined = false;
  double conditioning = 0;
  Eigen::VectorXd weakest;
  Eigen::MatrixXd inverse;  // C^-1 when the Cholesky route computed it, else empty
};
Observability Observe(const Eigen::MatrixXd& correlation);

// One knot's regularisation information B_k^T B_k (SplineRegularization) at the global column of
// its x correction (its y correction the next).
struct KnotRegularization {
  int column = 0;
  Eigen::Matrix2d information;
};
// Each knot's regularisation information of `model` (SplineRegularization), the knots' columns
// consecutive from `first_column` (knot k's x correction at first_column + 2 k).
std::vector<KnotRegularization> KnotRegularizationsOf(const SplinedModel& model, int first_column);
// tr((S^-1 R)^2) for the regularisation's information R (2 x 2 blocks on the knots' diagonal). A
// regularised fit's residuals lose P = g - tr((S^-1 R)^2) (+ the poses) degrees of freedom in
// expectation: with the hat matrix H = J Lambda^-1 J^T, E[SSR] = sigma^2 (2N - tr(2H - H^2)) and
// tr(2H - H^2) = p - tr((Lambda^-1 R)^2), whose knot block is S^-1's (Hastie and Tibshirani's
// residual degrees of freedom of a smoother). tr(H) = g - tr(S^-1 R) would undercount them: the
// estimated sigma biased low and the F tests against a lean model rejecting it too often (measured:
// 11 of 300 at p 0.01 with tr(H), on the right model). 0 without a regularisation.
double RegularizedShare(const Eigen::MatrixXd& inverse, const std::vector<KnotRegularization>& regularization);

// solve.cc: Levenberg-Marquardt over the free parameters (Ceres, dense Schur).
SolveSummary Solve(Problem* problem, const std::vector<bool>& free, int max_iterations, int threads,
                   const CancelFlag* cancel = nullptr);

// The whitened residuals of view v (blocks intrinsics, pose, warp; a splined lens's knots then as
// one block, or with a `group` its points alone and one block of 2 per knot of its ring), as Solve
// adds them; the rig's solve (rig_solve.cc) composes each camera's pose in front of it.
struct PointGroup;  // point_groups.h
std::unique_ptr<ceres::CostFunction> ViewCostOf(const Problem& problem, size_t v, const PointGroup* group = nullptr);
// A splined lens's regularisation (SplineRegularization), one residual block per knot of 2 (in
// `ordering`'s group 1).
void AddKnotRegularization(Problem* problem, ceres::Problem* ceres_problem, ceres::ParameterBlockOrdering* ordering);
// Levenberg-Marquardt on `ceres_problem` by dense Schur in `ordering` (taken), as every calibration
// solves: converged far below any pixel noise (a splined lens: to 1e-4 of chi^2, solve.cc), on at
// most the machine's cores, ended by `cancel`.
SolveSummary SolveCeres(ceres::Problem* ceres_problem, ceres::ParameterBlockOrdering* ordering, int max_iterations,
                        int threads, bool splined, const CancelFlag* cancel);
// The intrinsics' block held where `free` (per camera.h parameter) is false.
void HoldIntrinsics(const std::vector<bool>& free, double* intrinsics, ceres::Problem* ceres_problem);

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
}  // namespace p4pcal::internal
