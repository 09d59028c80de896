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

// solve.cc: Levenberg-Marquardt over the free parameters (Ceres, dense Schur).
SolveSummary Solve(Problem* problem, const std::vector<bool>& free, int max_iterations, int threads,
                   const CancelFlag* cancel = nullptr);

// The whitened residuals of view v (a parametric lens: blocks intrinsics, pose, warp), as Solve
// adds them; the rig's solve (rig_solve.cc) composes each camera's pose in front of it.
std::unique_ptr<ceres::CostFunction> ViewCostOf(const Problem& problem, size_t v);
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
