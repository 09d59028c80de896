// SPDX-License-Identifier: Apache-2.0
// The Ceres problem of a calibration: the cost of one view and the solve (calibrate.h).
#include "calibration/problem.h"
#include "calibration/point_groups.h"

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
//   The knots are one block (Linearize: its columns are the normal equations') or, with a
// `group` (Solve), the cost holds the group's points only and one block of 2 per knot of the
// group's ring (point_groups.h): Ceres' Schur elimination then multiplies a few points by their
// ring's 16-36 knots, not a view by every knot it reaches (mostly zeros). A point whose patch leaves
// the ring fails the evaluation.
class ViewCost : public ceres::CostFunction {
 public:
  ViewCost(const Problem& problem, size_t v, const PointGroup* group = nullptr)
      : points_(&problem.points[v]), lens_(problem.lens), fix_aspect_(problem.fix_aspect), aspect_(problem.aspect),
        spline_(problem.spline) {
    if (group != nullptr) {
      index_ = group->points;
    } else {
      index_.resize(points_->size());
      std::iota(index_.begin(), index_.end(), 0);
    }
    set_num_residuals(2 * static_cast<int>(index_.size()));
    *mutable_parameter_block_sizes() = {kIntr, kPose, kWarp};
    if (lens_ != LensModel::kSplined) return;
    if (group == nullptr) {
      mutable_parameter_block_sizes()->push_back(problem.NumKnots());
      return;
    }
    ring_ = group->ring;
    group_ = *group;
    group_.points.clear();
    for (size_t i = 0; i < ring_.size(); ++i) mutable_parameter_block_sizes()->push_back(2);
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
    for (size_t q = 0; q < index_.size(); ++q) {
      const int p = index_[q];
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
          SplinedPatchOf(spline_, x, &(*patches)[q]);
        }
      } else if (!PixelFromCamera<T, T>(k, camera, lens_, &pixel)) {
        return false;
      }
      residuals[2 * q] = (pixel(0) - points_->pixels_px[p](0)) * points_->inverse_sigma[p];
      residuals[2 * q + 1] = (pixel(1) - points_->pixels_px[p](1)) * points_->inverse_sigma[p];
    }
    return true;
  }

  bool Evaluate(double const* const* parameters, double* residuals, double** jacobians) const override {
    if (lens_ != LensModel::kSplined || ring_.empty()) {
      const double* knots = lens_ == LensModel::kSplined ? parameters[3] : nullptr;
      return Evaluate(parameters, knots, residuals, jacobians);
    }
    // Ring blocks: the grid's knots, NaN beyond the ring (a per-thread grid, put back after).
    thread_local std::vector<double> grid;
    if (grid.size() != 2 * static_cast<size_t>(spline_.nx * spline_.ny)) grid.assign(2 * spline_.nx * spline_.ny, kNaN);
    for (size_t i = 0; i < ring_.size(); ++i) std::copy(parameters[3 + i], parameters[3 + i] + 2, &grid[2 * ring_[i]]);
    const bool ok = Evaluate(parameters, grid.data(), residuals, jacobians);
    for (int k : ring_) grid[2 * k] = grid[2 * k + 1] = kNaN;
    return ok;
  }

 private:
  static constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

  bool Evaluate(double const* const* parameters, const double* knots, double* residuals, double** jacobians) const {
    if (lens_ == LensModel::kSplined && (knots == nullptr || spline_.nx == 0)) return false;  // a splined lens without knots
    if (jacobians == nullptr) return Residuals(parameters[0], parameters[1], parameters[2], knots, residuals);
    // Held intrinsics (a splined lens's core): a Jet of the pose and the warp only.
    if (jacobians[0] == nullptr) return WithJets<kPose + kWarp>(parameters, knots, residuals, jacobians);
    return WithJets<kIntr + kPose + kWarp>(parameters, knots, residuals, jacobians);
  }

  // The residuals and the Jacobians by Jets of width N: the intrinsics, pose and warp (N = 20), or
  // the pose and warp with the intrinsics as constants (N = 8).
  template <int N>
  bool WithJets(double const* const* parameters, const double* knots, double* residuals, double** jacobians) const {
    using Jet = ceres::Jet<double, N>;
    const int sizes[3] = {kIntr, kPose, kWarp};
    const int first = N == kIntr + kPose + kWarp ? 0 : 1;  // the first block with derivatives
    int offsets[3] = {0, 0, 0};
    Jet x[kIntr + kPose + kWarp];
    for (int b = 0, at = 0, column = 0; b < 3; at += sizes[b], ++b) {
      offsets[b] = column;
      for (int i = 0; i < sizes[b]; ++i) x[at + i] = b < first ? Jet(parameters[b][i]) : Jet(parameters[b][i], column++);
    }
    std::vector<Jet> r(num_residuals());
    std::vector<SplinedPatch<double>> patches(knots != nullptr ? index_.size() : 0);
    if (!Residuals(x, x + kIntr, x + kIntr + kPose, knots, r.data(), knots != nullptr ? &patches : nullptr)) return false;
    for (int row = 0; row < num_residuals(); ++row) {
      residuals[row] = r[row].a;
      for (int b = first; b < 3; ++b) {
        if (jacobians[b] == nullptr) continue;
        for (int c = 0; c < sizes[b]; ++c) jacobians[b][row * sizes[b] + c] = r[row].v(offsets[b] + c);
      }
    }
    if (knots != nullptr) KnotJacobian(parameters[0], patches, jacobians + 3);
    return true;
  }

  // d residuals / d knots, row-major: f w_x w_y / s_i at the patch's knots, zero elsewhere; into the
  // one block of every knot, or into each ring block that Ceres asks for (`jacobians` from block 3).
  void KnotJacobian(const double* intrinsics, const std::vector<SplinedPatch<double>>& patches, double** jacobians) const {
    const size_t rows = num_residuals(), blocks = ring_.empty() ? 1 : ring_.size();
    for (size_t b = 0; b < blocks; ++b) {
      if (jacobians[b] != nullptr) std::fill(jacobians[b], jacobians[b] + rows * parameter_block_sizes()[3 + b], 0.0);
    }
    const double f[2] = {intrinsics[0], fix_aspect_ ? intrinsics[0] * aspect_ : intrinsics[1]};
    for (size_t q = 0; q < index_.size(); ++q) {
      ForEachPatchKnot(spline_, patches[q], [&](int knot, double weight) {
        // The block and its column of the knot's x correction.
        const int b = ring_.empty() ? 0 : RingBlock(knot / 2);
        const size_t columns = parameter_block_sizes()[3 + b], column = ring_.empty() ? knot : 0;
        if (jacobians[b] == nullptr) return;
        const double w = weight * points_->inverse_sigma[index_[q]];
        jacobians[b][2 * q * columns + column] = f[0] * w;
        jacobians[b][(2 * q + 1) * columns + column + 1] = f[1] * w;
      });
    }
  }

  const ViewPoints* points_;
  std::vector<int> index_;          // the points of the view this cost holds
  LensModel lens_;
  bool fix_aspect_;
  double aspect_;
  SplinedModel spline_;
  // The ring block of a knot of the ring (row by row over the group's rectangle of knots).
  int RingBlock(int knot) const {
    return (knot / spline_.nx - group_.y_first) * (group_.x_last - group_.x_first + 1) + knot % spline_.nx - group_.x_first;
  }

  std::vector<int> ring_;  // the knots of the ring blocks, or empty
  PointGroup group_;       // their rectangle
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

// The residual blocks (a splined lens: one per point group, and its knots' regularisation) and
// their elimination order (the poses first), the held parameters set constant.
void AddResiduals(Problem* problem, const std::vector<bool>& free, const std::vector<std::vector<PointGroup>>& groups,
                  ceres::Problem* ceres_problem_ptr, ceres::ParameterBlockOrdering* ordering) {
  ceres::Problem& ceres_problem = *ceres_problem_ptr;
  const bool splined = problem->lens == LensModel::kSplined;
  for (size_t v = 0; v < problem->points.size(); ++v) {
    const std::vector<double*> blocks = {problem->intrinsics.data(), problem->poses[v].data(), problem->warp.data()};
    if (!splined) ceres_problem.AddResidualBlock(new ViewCost(*problem, v), nullptr, blocks);
    for (const PointGroup& g : splined ? groups[v] : std::vector<PointGroup>{}) {
      std::vector<double*> with_ring = blocks;
      for (int k : g.ring) with_ring.push_back(&problem->knots[2 * k]);
      ceres_problem.AddResidualBlock(new ViewCost(*problem, v, &g), nullptr, with_ring);
    }
    ordering->AddElementToGroup(problem->poses[v].data(), 0);
  }
  ordering->AddElementToGroup(problem->intrinsics.data(), 1);
  ordering->AddElementToGroup(problem->warp.data(), 1);
  if (splined) AddKnotRegularization(problem, &ceres_problem, ordering);
  HoldIntrinsics(free, problem->intrinsics.data(), &ceres_problem);
  if (!problem->board_warp) ceres_problem.SetParameterBlockConstant(problem->warp.data());
}

// One Ceres solve; a splined lens's views are their groups of points (GroupByPatch).
SolveSummary SolveOnce(Problem* problem, const std::vector<bool>& free, const std::vector<std::vector<PointGroup>>& groups,
                       int max_iterations, int threads, const CancelFlag* cancel) {
  ceres::Problem::Options problem_options;
  problem_options.cost_function_ownership = ceres::TAKE_OWNERSHIP;
  ceres::Problem ceres_problem(problem_options);
  auto* ordering = new ceres::ParameterBlockOrdering;
  AddResiduals(problem, free, groups, &ceres_problem, ordering);
  return SolveCeres(&ceres_problem, ordering, max_iterations, threads, problem->lens == LensModel::kSplined, cancel);
}

}  // namespace

void AddKnotRegularization(Problem* problem, ceres::Problem* ceres_problem, ceres::ParameterBlockOrdering* ordering) {
  const std::vector<Eigen::Matrix2d> regularization = SplineRegularization(problem->spline);
  for (size_t k = 0; k < regularization.size(); ++k) {
    ceres_problem->AddResidualBlock(new KnotRegularizationCost(regularization[k]), nullptr, &problem->knots[2 * k]);
    ordering->AddElementToGroup(&problem->knots[2 * k], 1);
  }
}

SolveSummary SolveCeres(ceres::Problem* ceres_problem, ceres::ParameterBlockOrdering* ordering, int max_iterations,
                        int threads, bool splined, const CancelFlag* cancel) {
  ceres::Solver::Options options;
  options.linear_solver_type = ceres::DENSE_SCHUR;
  options.linear_solver_ordering.reset(ordering);
  options.max_num_iterations = max_iterations;
  // A parametric lens: converged far below any pixel noise (a relative cost change of 1e-12 moves
  // no parameter by more than ~1e-6 of its standard deviation), at no cost that matters. A splined
  // lens crawls along the valley where a rotation of every pose trades against the knots' mean
  // correction (held only by the regularisation) at ~0.1 s an iteration on 1000 knots: it stops
  // when a step changes chi^2 by less than 1e-4. The cost is chi^2 / 2 in units of the residuals'
  // own sigma (sigma_hat^2 = 2 cost / N), so that is a relative change of 1e-4 / N: a step that short
  // leaves the solution within about 0.01 standard deviations of the minimum along any direction
  // (delta chi^2 = d' C^-1 d), and a geometric tail of such steps, at one tenth of the distance left
  // per step, within 0.03.
  options.function_tolerance = splined ? 1e-4 / std::max(1, ceres_problem->NumResiduals()) : 1e-12;
  options.gradient_tolerance = 1e-12;
  options.parameter_tolerance = 1e-12;
  // At most the machine's cores: Ceres bounds it so itself, but warns on stderr through glog.
  options.num_threads = std::max(1, std::min<int>(threads, static_cast<int>(std::thread::hardware_concurrency())));
  options.logging_type = ceres::SILENT;
  StopWhenCancelled stop(cancel);
  options.callbacks.push_back(&stop);
  ceres::Solver::Summary summary;
  ceres::Solve(options, ceres_problem, &summary);
  return {static_cast<int>(summary.iterations.size()), summary.IsSolutionUsable(), summary.message};
}

SolveSummary Solve(Problem* problem, const std::vector<bool>& free, int max_iterations, int threads,
                   const CancelFlag* cancel) {
  if (problem->lens != LensModel::kSplined) return SolveOnce(problem, free, {}, max_iterations, threads, cancel);
  // A splined lens: solved again (at most twice) when the solution moves a point's patch beyond
  // the ring it was solved in.
  SolveSummary total;
  for (int pass = 0; pass < 3; ++pass) {
    std::vector<std::vector<PointGroup>> groups;
    size_t failed = 0;
    if (!GroupByPatch(*problem, &groups, &failed)) {
      return {total.iterations, false, "a point of view " + std::to_string(problem->view[failed] + 1) + " is behind the splined lens"};
    }
    const SolveSummary s = SolveOnce(problem, free, groups, max_iterations, threads, cancel);
    total.iterations += s.iterations;
    total.usable = s.usable;
    total.message = s.message;
    if (!s.usable || Cancelled(cancel) || PatchesInRings(*problem, groups)) break;
  }
  return total;
}

void HoldIntrinsics(const std::vector<bool>& free, double* intrinsics, ceres::Problem* ceres_problem) {
  std::vector<int> constant;
  for (int i = 0; i < kIntr; ++i) {
    if (!free[i]) constant.push_back(i);
  }
  if (static_cast<int>(constant.size()) == kIntr) {
    ceres_problem->SetParameterBlockConstant(intrinsics);
  } else if (!constant.empty()) {
    ceres_problem->SetManifold(intrinsics, new ceres::SubsetManifold(kIntr, constant));
  }
}

std::unique_ptr<ceres::CostFunction> ViewCostOf(const Problem& problem, size_t v, const PointGroup* group) {
  return std::make_unique<ViewCost>(problem, v, group);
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
