// SPDX-License-Identifier: Apache-2.0
// The Ceres problem of a calibration: the cost of one view and the solve (calibrate.h).
#include "calibration/problem.h"

#include <algorithm>
#include <cmath>
#include <functional>
#include <memory>
#include <numeric>
#include <set>
#include <string>
#include <thread>
#include <vector>

#include <ceres/ceres.h>
#include <ceres/rotation.h>
#include <Eigen/Dense>

#include "p4pcal/base/camera.h"
#include "p4pcal/base/io.h"

namespace p4pcal::internal {
namespace {

// Whitened residuals of one view: (projection - observation) / s_i, through the full camera
// model (PixelFromCamera: a fisheye lens images points 90 deg and more off the axis) with the
// board point lifted off the plane by the warp. With a fixed aspect ratio fy is
// fx * aspect (the fy slot of the block is then ignored and held constant). A splined lens has a
// fourth block, its knots: their derivatives are the B-spline weights (f w_x w_y at the 16 knots of
// the point's patch, splined_model.h), not Jets, so that a Jet stays 20 wide whatever the grid.
class ViewCost : public ceres::CostFunction {
 public:
  explicit ViewCost(const Problem& problem, size_t v)
      : points_(&problem.points[v]), lens_(problem.lens), fix_aspect_(problem.fix_aspect), aspect_(problem.aspect),
        spline_(problem.spline) {
    set_num_residuals(2 * points_->size());
    *mutable_parameter_block_sizes() = {kIntr, kPose, kWarp};
    if (lens_ == LensModel::kSplined) mutable_parameter_block_sizes()->push_back(problem.NumKnots());
  }

  // `patches` (not null): each point's patch of the knot grid, for the knots' derivatives.
  template <typename T>
  bool Residuals(const T* intrinsics, const T* pose, const T* warp, const double* knots, T* residuals,
                 std::vector<SplinedPatch<double>>* patches = nullptr) const {
    T k[kIntr];
    std::copy(intrinsics, intrinsics + kIntr, k);
    if (fix_aspect_) k[1] = k[0] * aspect_;
    T r[9];
    internal::RotationOfPose(pose, r);
    for (int p = 0; p < points_->size(); ++p) {
      const Eigen::Vector2d& xy = points_->xy_mm[p];
      const Eigen::Vector2d& basis = points_->warp_basis[p];
      const T z = warp[0] * basis(0) + warp[1] * basis(1);
      Eigen::Matrix<T, 3, 1> camera;
      for (int i = 0; i < 3; ++i) camera(i) = r[3 * i] * xy(0) + r[3 * i + 1] * xy(1) + r[3 * i + 2] * z + pose[3 + i];
      Eigen::Matrix<T, 2, 1> pixel;
      if (lens_ == LensModel::kSplined) {
        if (!ProjectSplined<T, T, double>(spline_, k, knots, camera, &pixel)) return false;
        if (patches != nullptr) {
          const Eigen::Vector3d x(ScalarOf(camera(0)), ScalarOf(camera(1)), ScalarOf(camera(2)));
          SplinedPatchOf(spline_, x, &(*patches)[p]);
        }
      } else if (!PixelFromCamera<T, T>(k, camera, lens_, &pixel)) {
        return false;
      }
      residuals[2 * p] = (pixel(0) - points_->pixels_px[p](0)) * points_->inverse_sigma[p];
      residuals[2 * p + 1] = (pixel(1) - points_->pixels_px[p](1)) * points_->inverse_sigma[p];
    }
    return true;
  }

  bool Evaluate(double const* const* parameters, double* residuals, double** jacobians) const override {
    const double* knots = lens_ == LensModel::kSplined ? parameters[3] : nullptr;
    if (lens_ == LensModel::kSplined && (knots == nullptr || spline_.nx == 0)) return false;  // a splined lens without knots
    if (jacobians == nullptr) return Residuals(parameters[0], parameters[1], parameters[2], knots, residuals);
    using Jet = ceres::Jet<double, kIntr + kPose + kWarp>;
    Jet x[kIntr + kPose + kWarp];
    for (int i = 0; i < kIntr; ++i) x[i] = Jet(parameters[0][i], i);
    for (int i = 0; i < kPose; ++i) x[kIntr + i] = Jet(parameters[1][i], kIntr + i);
    for (int i = 0; i < kWarp; ++i) x[kIntr + kPose + i] = Jet(parameters[2][i], kIntr + kPose + i);
    std::vector<Jet> r(num_residuals());
    std::vector<SplinedPatch<double>> patches(knots != nullptr ? points_->size() : 0);
    if (!Residuals(x, x + kIntr, x + kIntr + kPose, knots, r.data(), knots != nullptr ? &patches : nullptr)) return false;
    const int sizes[3] = {kIntr, kPose, kWarp}, offsets[3] = {0, kIntr, kIntr + kPose};
    for (int row = 0; row < num_residuals(); ++row) {
      residuals[row] = r[row].a;
      for (int b = 0; b < 3; ++b) {
        if (jacobians[b] == nullptr) continue;
        for (int c = 0; c < sizes[b]; ++c) jacobians[b][row * sizes[b] + c] = r[row].v(offsets[b] + c);
      }
    }
    if (knots != nullptr && jacobians[3] != nullptr) KnotJacobian(parameters[0], patches, jacobians[3]);
    return true;
  }

 private:
  // d residuals / d knots, row-major: f w_x w_y / s_i at the patch's knots, zero elsewhere.
  void KnotJacobian(const double* intrinsics, const std::vector<SplinedPatch<double>>& patches, double* jacobian) const {
    const int columns = parameter_block_sizes()[3], n = spline_.order + 1;
    std::fill(jacobian, jacobian + static_cast<size_t>(num_residuals()) * columns, 0.0);
    const double f[2] = {intrinsics[0], fix_aspect_ ? intrinsics[0] * aspect_ : intrinsics[1]};
    for (int p = 0; p < points_->size(); ++p) {
      const SplinedPatch<double>& patch = patches[p];
      for (int row = 0; row < n; ++row) {
        for (int col = 0; col < n; ++col) {
          const int knot = SplinedKnotIndex(spline_, patch.x0, patch.y0, col, row);
          const double w = patch.wx[col] * patch.wy[row] * points_->inverse_sigma[p];
          jacobian[static_cast<size_t>(2 * p) * columns + knot] = f[0] * w;
          jacobian[static_cast<size_t>(2 * p + 1) * columns + knot + 1] = f[1] * w;
        }
      }
    }
  }

  const ViewPoints* points_;
  LensModel lens_;
  bool fix_aspect_;
  double aspect_;
  SplinedModel spline_;
};

// The regularisation of a splined lens's knots (SplineRegularization): residuals J c.
class SplineRegularizationCost : public ceres::CostFunction {
 public:
  explicit SplineRegularizationCost(const SplinedModel& model) : j_(SplineRegularization(model)) {
    set_num_residuals(static_cast<int>(j_.rows()));
    mutable_parameter_block_sizes()->push_back(static_cast<int>(j_.cols()));
  }
  bool Evaluate(double const* const* parameters, double* residuals, double** jacobians) const override {
    Eigen::Map<Eigen::VectorXd>(residuals, j_.rows()) = j_ * Eigen::Map<const Eigen::VectorXd>(parameters[0], j_.cols());
    if (jacobians != nullptr && jacobians[0] != nullptr) {
      Eigen::Map<Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>>(jacobians[0], j_.rows(), j_.cols()) = j_;
    }
    return true;
  }

 private:
  Eigen::MatrixXd j_;
};

// Ends the solve at the iteration after the caller's cancel flag is set (base/cancel.h).
class StopWhenCancelled : public ceres::IterationCallback {
 public:
  explicit StopWhenCancelled(const CancelFlag* cancel) : cancel_(cancel) {}
  ceres::CallbackReturnType operator()(const ceres::IterationSummary&) override {
    return Cancelled(cancel_) ? ceres::SOLVER_ABORT : ceres::SOLVER_CONTINUE;
  }

 private:
  const CancelFlag* cancel_;
};

}  // namespace

SolveSummary Solve(Problem* problem, const std::vector<bool>& free, int max_iterations, int threads,
                   const CancelFlag* cancel) {
  ceres::Problem::Options problem_options;
  problem_options.cost_function_ownership = ceres::TAKE_OWNERSHIP;
  ceres::Problem ceres_problem(problem_options);
  auto* ordering = new ceres::ParameterBlockOrdering;
  for (size_t v = 0; v < problem->points.size(); ++v) {
    std::vector<double*> blocks = {problem->intrinsics.data(), problem->poses[v].data(), problem->warp.data()};
    if (problem->lens == LensModel::kSplined) blocks.push_back(problem->knots.data());
    ceres_problem.AddResidualBlock(new ViewCost(*problem, v), nullptr, blocks);
    ordering->AddElementToGroup(problem->poses[v].data(), 0);
  }
  ordering->AddElementToGroup(problem->intrinsics.data(), 1);
  ordering->AddElementToGroup(problem->warp.data(), 1);
  if (problem->lens == LensModel::kSplined) {
    ceres_problem.AddResidualBlock(new SplineRegularizationCost(problem->spline), nullptr, problem->knots.data());
    ordering->AddElementToGroup(problem->knots.data(), 1);
  }
  std::vector<int> constant;
  for (int i = 0; i < kIntr; ++i) {
    if (!free[i]) constant.push_back(i);
  }
  if (static_cast<int>(constant.size()) == kIntr) {
    ceres_problem.SetParameterBlockConstant(problem->intrinsics.data());
  } else if (!constant.empty()) {
    ceres_problem.SetManifold(problem->intrinsics.data(), new ceres::SubsetManifold(kIntr, constant));
  }
  if (!problem->board_warp) ceres_problem.SetParameterBlockConstant(problem->warp.data());
  ceres::Solver::Options options;
  options.linear_solver_type = ceres::DENSE_SCHUR;
  options.linear_solver_ordering.reset(ordering);
  options.max_num_iterations = max_iterations;
  // Far below any pixel noise: a relative cost change of 1e-12 moves no parameter by more than
  // ~1e-6 of its standard deviation.
  options.function_tolerance = 1e-12;
  options.gradient_tolerance = 1e-12;
  options.parameter_tolerance = 1e-12;
  // At most the machine's cores: Ceres bounds it so itself, but warns on stderr through glog.
  options.num_threads = std::max(1, std::min<int>(threads, static_cast<int>(std::thread::hardware_concurrency())));
  options.logging_type = ceres::SILENT;
  StopWhenCancelled stop(cancel);
  options.callbacks.push_back(&stop);
  ceres::Solver::Summary summary;
  ceres::Solve(options, &ceres_problem, &summary);
  return {static_cast<int>(summary.iterations.size()), summary.IsSolutionUsable(), summary.message};
}

bool Linearize(const Problem& problem, size_t v, ViewJacobian* j) {
  const ViewCost cost(problem, v);
  const int rows = cost.num_residuals();
  j->intrinsics.resize(rows, kIntr);
  j->pose.resize(rows, kPose);
  j->warp.resize(rows, kWarp);
  j->knots.resize(rows, problem.NumKnots());
  j->residuals.resize(rows);
  const double* parameters[4] = {problem.intrinsics.data(), problem.poses[v].data(), problem.warp.data(),
                                 problem.knots.data()};
  double* jacobians[4] = {j->intrinsics.data(), j->pose.data(), j->warp.data(), j->knots.data()};
  return cost.Evaluate(parameters, j->residuals.data(), jacobians);
}


// Whitened residual norms of every point, per view.
std::vector<std::vector<double>> ResidualNorms(const Problem& problem) {
  std::vector<std::vector<double>> norms;
  for (size_t v = 0; v < problem.points.size(); ++v) {
    const ViewCost cost(problem, v);
    std::vector<double> r(cost.num_residuals());
    const double* parameters[4] = {problem.intrinsics.data(), problem.poses[v].data(), problem.warp.data(),
                                   problem.knots.data()};
    std::vector<double> n(problem.points[v].size(), std::numeric_limits<double>::infinity());
    if (cost.Evaluate(parameters, r.data(), nullptr)) {
      for (size_t i = 0; i < n.size(); ++i) n[i] = std::hypot(r[2 * i], r[2 * i + 1]);
    }
    norms.push_back(n);
  }
  return norms;
}

double SquaredSum(const std::vector<std::vector<double>>& norms) {
  double ssr = 0;
  for (const auto& view : norms) {
    for (double n : view) ssr += n * n;
  }
  return ssr;
}

}  // namespace p4pcal::internal
