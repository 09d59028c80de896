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
//   The knots are one block (Linearize: its columns are the normal equations') or, with `ring`
// (Solve), one block of 2 per knot the view may touch: Ceres' Schur elimination then costs the
// view's knots squared, not the grid's. A point whose patch leaves the ring fails the evaluation.
class ViewCost : public ceres::CostFunction {
 public:
  ViewCost(const Problem& problem, size_t v, const std::vector<int>* ring = nullptr)
      : points_(&problem.points[v]), lens_(problem.lens), fix_aspect_(problem.fix_aspect), aspect_(problem.aspect),
        spline_(problem.spline) {
    set_num_residuals(2 * points_->size());
    *mutable_parameter_block_sizes() = {kIntr, kPose, kWarp};
    if (lens_ != LensModel::kSplined) return;
    if (ring == nullptr) {
      mutable_parameter_block_sizes()->push_back(problem.NumKnots());
      return;
    }
    ring_ = *ring;
    block_of_knot_.assign(problem.NumKnots() / 2, -1);
    for (size_t i = 0; i < ring_.size(); ++i) {
      block_of_knot_[ring_[i]] = static_cast<int>(i);
      mutable_parameter_block_sizes()->push_back(2);
    }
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
        // NaN: a knot beyond the view's ring.
        if (!ProjectSplined<T, T, double>(spline_, k, knots, camera, &pixel) || !std::isfinite(ScalarOf(pixel(0))) ||
            !std::isfinite(ScalarOf(pixel(1)))) {
          return false;
        }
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
    std::vector<double> gathered;  // ring blocks: the grid's knots, NaN beyond the ring
    if (knots != nullptr && !ring_.empty()) {
      gathered.assign(2 * block_of_knot_.size(), std::numeric_limits<double>::quiet_NaN());
      for (size_t i = 0; i < ring_.size(); ++i) {
        gathered[2 * ring_[i]] = parameters[3 + i][0];
        gathered[2 * ring_[i] + 1] = parameters[3 + i][1];
      }
      knots = gathered.data();
    }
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
    if (knots != nullptr) KnotJacobian(parameters[0], patches, jacobians + 3);
    return true;
  }

 private:
  // d residuals / d knots, row-major: f w_x w_y / s_i at the patch's knots, zero elsewhere; into the
  // one block of every knot, or into each ring block that Ceres asks for (`jacobians` from block 3).
  void KnotJacobian(const double* intrinsics, const std::vector<SplinedPatch<double>>& patches, double** jacobians) const {
    const int n = spline_.order + 1;
    const size_t rows = num_residuals(), blocks = ring_.empty() ? 1 : ring_.size();
    for (size_t b = 0; b < blocks; ++b) {
      if (jacobians[b] != nullptr) std::fill(jacobians[b], jacobians[b] + rows * parameter_block_sizes()[3 + b], 0.0);
    }
    const double f[2] = {intrinsics[0], fix_aspect_ ? intrinsics[0] * aspect_ : intrinsics[1]};
    for (int p = 0; p < points_->size(); ++p) {
      const SplinedPatch<double>& patch = patches[p];
      for (int row = 0; row < n; ++row) {
        for (int col = 0; col < n; ++col) {
          const int knot = SplinedKnotIndex(spline_, patch.x0, patch.y0, col, row);
          // The block and its column of the knot's x correction.
          const int b = ring_.empty() ? 0 : block_of_knot_[knot / 2];
          const size_t columns = parameter_block_sizes()[3 + b], column = ring_.empty() ? knot : 0;
          if (jacobians[b] == nullptr) continue;
          const double w = patch.wx[col] * patch.wy[row] * points_->inverse_sigma[p];
          jacobians[b][2 * p * columns + column] = f[0] * w;
          jacobians[b][(2 * p + 1) * columns + column + 1] = f[1] * w;
        }
      }
    }
  }

  const ViewPoints* points_;
  LensModel lens_;
  bool fix_aspect_;
  double aspect_;
  SplinedModel spline_;
  std::vector<int> ring_;           // the knots of the ring blocks, or empty
  std::vector<int> block_of_knot_;  // per knot: its ring block, or -1
};

// The regularisation of one knot (SplineRegularization): residuals B_k Delta u_k.
class KnotRegularizationCost : public ceres::SizedCostFunction<2, 2> {
 public:
  explicit KnotRegularizationCost(const Eigen::Matrix2d& b) : b_(b) {}
  bool Evaluate(double const* const* parameters, double* residuals, double** jacobians) const override {
    Eigen::Map<Eigen::Vector2d> r(residuals);
    r = b_ * Eigen::Map<const Eigen::Vector2d>(parameters[0]);
    if (jacobians != nullptr && jacobians[0] != nullptr) {
      Eigen::Map<Eigen::Matrix<double, 2, 2, Eigen::RowMajor>> j(jacobians[0]);
      j = b_;
    }
    return true;
  }

 private:
  Eigen::Matrix2d b_;
};

// Per view, the knots its points' patches reach at the current state, and one knot more each way:
// the ring its solve may move the points in.
std::vector<std::vector<int>> KnotRings(const Problem& problem) {
  std::vector<std::vector<int>> rings(problem.points.size());
  const SplinedModel& m = problem.spline;
  const int n = m.order + 1;
  for (size_t v = 0; v < problem.points.size(); ++v) {
    std::vector<bool> in(m.nx * m.ny, false);
    double r[9];
    RotationOfPose(problem.poses[v].data(), r);
    const ViewPoints& p = problem.points[v];
    for (int i = 0; i < p.size(); ++i) {
      const double z = problem.warp[0] * p.warp_basis[i](0) + problem.warp[1] * p.warp_basis[i](1);
      Eigen::Vector3d x;
      for (int a = 0; a < 3; ++a) x(a) = r[3 * a] * p.xy_mm[i](0) + r[3 * a + 1] * p.xy_mm[i](1) + r[3 * a + 2] * z + problem.poses[v][3 + a];
      SplinedPatch<double> patch;
      if (!SplinedPatchOf(m, x, &patch)) continue;
      for (int y = std::max(0, patch.y0 - 2); y <= std::min(m.ny - 1, patch.y0 - 1 + n); ++y) {
        for (int c = std::max(0, patch.x0 - 2); c <= std::min(m.nx - 1, patch.x0 - 1 + n); ++c) in[y * m.nx + c] = true;
      }
    }
    for (int k = 0; k < m.nx * m.ny; ++k) {
      if (in[k]) rings[v].push_back(k);
    }
  }
  return rings;
}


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

// One Ceres solve; a splined lens's views hold the knots of `rings`.
SolveSummary SolveOnce(Problem* problem, const std::vector<bool>& free, const std::vector<std::vector<int>>& rings,
                       int max_iterations, int threads, const CancelFlag* cancel) {
  ceres::Problem::Options problem_options;
  problem_options.cost_function_ownership = ceres::TAKE_OWNERSHIP;
  ceres::Problem ceres_problem(problem_options);
  auto* ordering = new ceres::ParameterBlockOrdering;
  const bool splined = problem->lens == LensModel::kSplined;
  for (size_t v = 0; v < problem->points.size(); ++v) {
    std::vector<double*> blocks = {problem->intrinsics.data(), problem->poses[v].data(), problem->warp.data()};
    for (int k : rings[v]) blocks.push_back(&problem->knots[2 * k]);
    ceres_problem.AddResidualBlock(new ViewCost(*problem, v, splined ? &rings[v] : nullptr), nullptr, blocks);
    ordering->AddElementToGroup(problem->poses[v].data(), 0);
  }
  ordering->AddElementToGroup(problem->intrinsics.data(), 1);
  ordering->AddElementToGroup(problem->warp.data(), 1);
  if (splined) {
    const std::vector<Eigen::Matrix2d> regularization = SplineRegularization(problem->spline);
    for (size_t k = 0; k < regularization.size(); ++k) {
      ceres_problem.AddResidualBlock(new KnotRegularizationCost(regularization[k]), nullptr, &problem->knots[2 * k]);
      ordering->AddElementToGroup(&problem->knots[2 * k], 1);
    }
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

SolveSummary Solve(Problem* problem, const std::vector<bool>& free, int max_iterations, int threads,
                   const CancelFlag* cancel) {
  // A splined lens: solved again (at most twice) when the solution's points reach knots beyond the
  // rings they were solved in.
  SolveSummary total;
  for (int pass = 0; pass < 3; ++pass) {
    const bool splined = problem->lens == LensModel::kSplined;
    const std::vector<std::vector<int>> rings = splined ? KnotRings(*problem) : std::vector<std::vector<int>>(problem->points.size());
    const SolveSummary s = SolveOnce(problem, free, rings, max_iterations, threads, cancel);
    total.iterations += s.iterations;
    total.usable = s.usable;
    total.message = s.message;
    if (!s.usable || !splined || Cancelled(cancel) || KnotRings(*problem) == rings) break;
  }
  return total;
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
