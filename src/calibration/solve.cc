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
// fx * aspect (the fy slot of the block is then ignored and held constant).
class ViewCost : public ceres::CostFunction {
 public:
  ViewCost(const ViewPoints* points, LensModel lens, bool fix_aspect, double aspect)
      : points_(points), lens_(lens), fix_aspect_(fix_aspect), aspect_(aspect) {
    set_num_residuals(2 * points->size());
    *mutable_parameter_block_sizes() = {kIntr, kPose, kWarp};
  }

  template <typename T>
  bool Residuals(const T* intrinsics, const T* pose, const T* warp, T* residuals) const {
    T k[kIntr];
    std::copy(intrinsics, intrinsics + kIntr, k);
    if (fix_aspect_) k[1] = k[0] * aspect_;
    T r[9];
    internal::RotationOfPose(pose, r);
    for (int p = 0; p < points_->size(); ++p) {
      const Eigen::Vector2d& xy = points_->xy_mm[p];
      const Eigen::Vector2d& basis = points_->warp_basis[p];
      const T z = warp[0] * basis(0) + warp[1] * basis(1);
      T camera[3];
      for (int i = 0; i < 3; ++i) camera[i] = r[3 * i] * xy(0) + r[3 * i + 1] * xy(1) + r[3 * i + 2] * z + pose[3 + i];
      Eigen::Matrix<T, 2, 1> pixel;
      if (!PixelFromCamera<T, T>(k, Eigen::Matrix<T, 3, 1>(camera[0], camera[1], camera[2]), lens_, &pixel)) return false;
      residuals[2 * p] = (pixel(0) - points_->pixels_px[p](0)) * points_->inverse_sigma[p];
      residuals[2 * p + 1] = (pixel(1) - points_->pixels_px[p](1)) * points_->inverse_sigma[p];
    }
    return true;
  }

  bool Evaluate(double const* const* parameters, double* residuals, double** jacobians) const override {
    if (jacobians == nullptr) return Residuals(parameters[0], parameters[1], parameters[2], residuals);
    using Jet = ceres::Jet<double, kIntr + kPose + kWarp>;
    Jet x[kIntr + kPose + kWarp];
    for (int i = 0; i < kIntr; ++i) x[i] = Jet(parameters[0][i], i);
    for (int i = 0; i < kPose; ++i) x[kIntr + i] = Jet(parameters[1][i], kIntr + i);
    for (int i = 0; i < kWarp; ++i) x[kIntr + kPose + i] = Jet(parameters[2][i], kIntr + kPose + i);
    std::vector<Jet> r(num_residuals());
    if (!Residuals(x, x + kIntr, x + kIntr + kPose, r.data())) return false;
    const int sizes[3] = {kIntr, kPose, kWarp}, offsets[3] = {0, kIntr, kIntr + kPose};
    for (int row = 0; row < num_residuals(); ++row) {
      residuals[row] = r[row].a;
      for (int b = 0; b < 3; ++b) {
        if (jacobians[b] == nullptr) continue;
        for (int c = 0; c < sizes[b]; ++c) jacobians[b][row * sizes[b] + c] = r[row].v(offsets[b] + c);
      }
    }
    return true;
  }

 private:
  const ViewPoints* points_;
  LensModel lens_;
  bool fix_aspect_;
  double aspect_;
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
    ceres_problem.AddResidualBlock(new ViewCost(&problem->points[v], problem->lens, problem->fix_aspect, problem->aspect),
                                   nullptr, problem->intrinsics.data(), problem->poses[v].data(),
                                   problem->warp.data());
    ordering->AddElementToGroup(problem->poses[v].data(), 0);
  }
  ordering->AddElementToGroup(problem->intrinsics.data(), 1);
  ordering->AddElementToGroup(problem->warp.data(), 1);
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
  const ViewCost cost(&problem.points[v], problem.lens, problem.fix_aspect, problem.aspect);
  const int rows = cost.num_residuals();
  j->intrinsics.resize(rows, kIntr);
  j->pose.resize(rows, kPose);
  j->warp.resize(rows, kWarp);
  j->residuals.resize(rows);
  const double* parameters[3] = {problem.intrinsics.data(), problem.poses[v].data(), problem.warp.data()};
  double* jacobians[3] = {j->intrinsics.data(), j->pose.data(), j->warp.data()};
  return cost.Evaluate(parameters, j->residuals.data(), jacobians);
}


// Whitened residual norms of every point, per view.
std::vector<std::vector<double>> ResidualNorms(const Problem& problem) {
  std::vector<std::vector<double>> norms;
  for (size_t v = 0; v < problem.points.size(); ++v) {
    const ViewCost cost(&problem.points[v], problem.lens, problem.fix_aspect, problem.aspect);
    std::vector<double> r(cost.num_residuals());
    const double* parameters[3] = {problem.intrinsics.data(), problem.poses[v].data(), problem.warp.data()};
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
