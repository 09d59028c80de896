// SPDX-License-Identifier: Apache-2.0
// The Ceres problem of a rig (rig.h): each camera's view costs (solve.cc) behind the composition of
// its pose from the reference with the frame's target pose, and the joint information.
#include "calibration/rig_internal.h"

#include <algorithm>
#include <memory>
#include <string>
#include <thread>
#include <vector>

#include <ceres/ceres.h>
#include <ceres/rotation.h>
#include <Eigen/Dense>

#include "p4pcal/base/camera.h"
#include "p4pcal/base/pose.h"
#include "calibration/point_groups.h"

namespace p4pcal::internal {
namespace {

// a_from_c = a_from_b * b_from_c for (rvec, t) poses: R = R_ab R_bc (by quaternions), t = R_ab t_bc + t_ab.
template <typename T>
void Compose(const T* a_from_b, const T* b_from_c, T* a_from_c) {
  T q_ab[4], q_bc[4], q[4];
  ceres::AngleAxisToQuaternion(a_from_b, q_ab);
  ceres::AngleAxisToQuaternion(b_from_c, q_bc);
  ceres::QuaternionProduct(q_ab, q_bc, q);
  ceres::QuaternionToAngleAxis(q, a_from_c);
  ceres::AngleAxisRotatePoint(a_from_b, b_from_c + 3, a_from_c + 3);
  for (int i = 0; i < 3; ++i) a_from_c[3 + i] += a_from_b[3 + i];
}

// A view of a camera but the reference: blocks intrinsics, camera_from_reference,
// reference_from_target, warp (and a splined lens's knot blocks); the view's own cost (blocks
// intrinsics, pose, warp, knots) at the composed pose, its pose Jacobian carried to the two poses by
// the composition's (Jets of width 12).
class RigViewCost : public ceres::CostFunction {
 public:
  explicit RigViewCost(std::unique_ptr<ceres::CostFunction> view) : view_(std::move(view)) {
    set_num_residuals(view_->num_residuals());
    const std::vector<int32_t>& inner = view_->parameter_block_sizes();
    *mutable_parameter_block_sizes() = {kIntr, kPose, kPose};
    mutable_parameter_block_sizes()->insert(mutable_parameter_block_sizes()->end(), inner.begin() + 2, inner.end());
  }

  bool Evaluate(double const* const* parameters, double* residuals, double** jacobians) const override {
    using Jet = ceres::Jet<double, 2 * kPose>;
    Jet camera[kPose], frame[kPose], composed[kPose];
    for (int i = 0; i < kPose; ++i) {
      camera[i] = Jet(parameters[1][i], i);
      frame[i] = Jet(parameters[2][i], kPose + i);
    }
    Compose(camera, frame, composed);
    double pose[kPose];
    for (int i = 0; i < kPose; ++i) pose[i] = composed[i].a;
    const size_t n_inner = view_->parameter_block_sizes().size();
    std::vector<const double*> inner = {parameters[0], pose};
    for (size_t b = 2; b < n_inner; ++b) inner.push_back(parameters[b + 1]);
    if (jacobians == nullptr) return view_->Evaluate(inner.data(), residuals, nullptr);
    const bool poses = jacobians[1] != nullptr || jacobians[2] != nullptr;
    std::vector<double> d_pose(poses ? num_residuals() * kPose : 0);
    std::vector<double*> inner_jacobians = {jacobians[0], poses ? d_pose.data() : nullptr};
    for (size_t b = 2; b < n_inner; ++b) inner_jacobians.push_back(jacobians[b + 1]);
    if (!view_->Evaluate(inner.data(), residuals, inner_jacobians.data())) return false;
    for (int b = 1; b <= 2; ++b) {
      if (jacobians[b] == nullptr) continue;
      for (int row = 0; row < num_residuals(); ++row) {
        for (int k = 0; k < kPose; ++k) {
          double sum = 0;
          for (int i = 0; i < kPose; ++i) sum += d_pose[row * kPose + i] * composed[i].v((b - 1) * kPose + k);
          jacobians[b][row * kPose + k] = sum;
        }
      }
    }
    return true;
  }

 private:
  std::unique_ptr<ceres::CostFunction> view_;
};

// A camera's prior (rig_internal.h): residuals M (theta - mean), M^T M its weighted information,
// M the Cholesky factor of the information's block over the parameters it has (the rest zero).
class PriorCost : public ceres::CostFunction {
 public:
  PriorCost(const IntrinsicParameters& mean, const Eigen::Matrix<double, kIntr, kIntr>& information) : mean_(mean) {
    for (int i = 0; i < kIntr; ++i) {
      if (information(i, i) > 0) index_.push_back(i);
    }
    const int k = static_cast<int>(index_.size());
    Eigen::MatrixXd block(k, k);
    for (int a = 0; a < k; ++a) {
      for (int b = 0; b < k; ++b) block(a, b) = information(index_[a], index_[b]);
    }
    const Eigen::MatrixXd upper = block.llt().matrixU();
    m_ = Eigen::MatrixXd::Zero(k, kIntr);
    for (int a = 0; a < k; ++a) {
      for (int b = 0; b < k; ++b) m_(a, index_[b]) = upper(a, b);
    }
    set_num_residuals(k);
    *mutable_parameter_block_sizes() = {kIntr};
  }
  bool Evaluate(double const* const* parameters, double* residuals, double** jacobians) const override {
    Eigen::Matrix<double, kIntr, 1> d;
    for (int i = 0; i < kIntr; ++i) d(i) = parameters[0][i] - mean_[i];
    Eigen::Map<Eigen::VectorXd>(residuals, m_.rows()) = m_ * d;
    if (jacobians != nullptr && jacobians[0] != nullptr) {
      Eigen::Map<Eigen::Matrix<double, Eigen::Dynamic, kIntr, Eigen::RowMajor>>(jacobians[0], m_.rows(), kIntr) = m_;
    }
    return true;
  }

 private:
  IntrinsicParameters mean_;
  std::vector<int> index_;
  Eigen::MatrixXd m_;
};

bool HasPrior(const RigProblem& rig, size_t c) {
  return c < rig.prior_information.size() && rig.prior_information[c].diagonal().maxCoeff() > 0;
}

// The cost of camera c's view v and its parameter blocks (the reference's: the frame's pose alone;
// a splined lens's knots last, as one block or with a `group` one block of 2 per knot of its ring),
// as const as the rig they point into: the solve's to change, the information's to read.
template <typename Pointer>
struct RigTerm {
  std::unique_ptr<ceres::CostFunction> cost;
  std::vector<Pointer> blocks;
};
template <typename Rig>
auto TermOf(Rig& rig, size_t c, size_t v, const PointGroup* group = nullptr) {
  using Pointer = decltype(rig.warp.data());
  auto& camera = rig.cameras[c];
  const Pointer frame = rig.reference_from_target[rig.frame_of_view[c][v]].data();
  RigTerm<Pointer> term{ViewCostOf(camera, v, group), {camera.intrinsics.data(), frame, rig.warp.data()}};
  if (c > 0) {
    term.cost = std::make_unique<RigViewCost>(std::move(term.cost));
    term.blocks.insert(term.blocks.begin() + 1, rig.camera_from_reference[c].data());
  }
  if (camera.NumKnots() > 0 && group == nullptr) term.blocks.push_back(camera.knots.data());
  for (int k : group != nullptr ? group->ring : std::vector<int>{}) term.blocks.push_back(&camera.knots[2 * k]);
  return term;
}

// One view's J^T J into the Schur blocks: per Jacobian block, the global column of each of its
// columns (-1: none), and the block and index of the view's frame. Only the columns the view touches
// (a splined lens's view sees a patch of the knots) enter the products.
template <typename Blocks>
void AddView(const Blocks& blocks, const std::vector<std::vector<int>>& global, size_t frame_block, int f,
             RigInformation* out) {
  std::vector<int> columns;
  std::vector<std::pair<size_t, int>> source;
  for (size_t b = 0; b < blocks.size(); ++b) {
    for (size_t k = 0; k < global[b].size(); ++k) {
      if (global[b][k] < 0 || blocks[b].col(k).squaredNorm() == 0) continue;
      columns.push_back(global[b][k]);
      source.emplace_back(b, static_cast<int>(k));
    }
  }
  Eigen::MatrixXd jg(blocks[0].rows(), columns.size());
  for (size_t k = 0; k < columns.size(); ++k) jg.col(k) = blocks[source[k].first].col(source[k].second);
  const Eigen::MatrixXd jf = blocks[frame_block];
  const Eigen::MatrixXd ug = jg.transpose() * jg, wg = jg.transpose() * jf;
  out->u(columns, columns) += ug;
  out->w[f](columns, Eigen::all) += wg;
  out->v[f] += jf.transpose() * jf;
}

}  // namespace

int RigProblem::NumPoints() const {
  int n = 0;
  for (const Problem& p : cameras) n += p.NumPoints();
  return n;
}

std::array<double, kPose> ComposePoses(const std::array<double, kPose>& a_from_b,
                                       const std::array<double, kPose>& b_from_c) {
  std::array<double, kPose> a_from_c{};
  Compose(a_from_b.data(), b_from_c.data(), a_from_c.data());
  return a_from_c;
}

void RigProblem::SyncViewPoses() {
  for (size_t c = 0; c < cameras.size(); ++c) {
    for (size_t v = 0; v < cameras[c].poses.size(); ++v) {
      cameras[c].poses[v] = ComposePoses(camera_from_reference[c], reference_from_target[frame_of_view[c][v]]);
    }
  }
}

namespace {

bool FreeKnots(const RigProblem& rig, size_t c) { return rig.cameras[c].NumKnots() > 0 && !rig.hold_knots; }

// One Ceres solve of the rig; groups[c]: camera c's views' point groups (a splined lens with free
// knots), else empty.
SolveSummary SolveRigOnce(RigProblem* rig, const std::vector<std::vector<std::vector<PointGroup>>>& groups,
                          int max_iterations, int threads, const CancelFlag* cancel) {
  ceres::Problem::Options problem_options;
  problem_options.cost_function_ownership = ceres::TAKE_OWNERSHIP;
  ceres::Problem problem(problem_options);
  auto* ordering = new ceres::ParameterBlockOrdering;
  bool splined = false;
  for (size_t c = 0; c < rig->cameras.size(); ++c) {
    Problem& camera = rig->cameras[c];
    for (size_t v = 0; v < camera.points.size(); ++v) {
      const std::vector<PointGroup>* view_groups = groups[c].empty() ? nullptr : &groups[c][v];
      for (size_t g = 0; g < (view_groups != nullptr ? view_groups->size() : 1); ++g) {
        auto term = TermOf(*rig, c, v, view_groups != nullptr ? &(*view_groups)[g] : nullptr);
        problem.AddResidualBlock(term.cost.release(), nullptr, term.blocks);
      }
    }
    if (HasPrior(*rig, c)) {
      problem.AddResidualBlock(new PriorCost(rig->prior_mean[c], rig->prior_information[c]), nullptr, camera.intrinsics.data());
    }
    HoldIntrinsics(camera.free, camera.intrinsics.data(), &problem);
    ordering->AddElementToGroup(camera.intrinsics.data(), 1);
    if (c > 0) ordering->AddElementToGroup(rig->camera_from_reference[c].data(), 1);
    if (FreeKnots(*rig, c)) {
      AddKnotRegularization(&camera, &problem, ordering);
      splined = true;
    } else if (camera.NumKnots() > 0) {
      problem.SetParameterBlockConstant(camera.knots.data());
      ordering->AddElementToGroup(camera.knots.data(), 1);
    }
  }
  for (auto& frame : rig->reference_from_target) {
    if (problem.HasParameterBlock(frame.data())) ordering->AddElementToGroup(frame.data(), 0);
  }
  ordering->AddElementToGroup(rig->warp.data(), 1);
  if (!rig->board_warp) problem.SetParameterBlockConstant(rig->warp.data());
  return SolveCeres(&problem, ordering, max_iterations, threads, splined, cancel);
}

}  // namespace

SolveSummary SolveRig(RigProblem* rig, const std::vector<std::string>& camera_names, int max_iterations, int threads,
                      const CancelFlag* cancel) {
  SolveSummary total;
  rig->SyncViewPoses();
  for (int pass = 0; pass < 3; ++pass) {
    std::vector<std::vector<std::vector<PointGroup>>> groups(rig->cameras.size());
    for (size_t c = 0; c < rig->cameras.size(); ++c) {
      size_t failed = 0;
      if (FreeKnots(*rig, c) && !GroupByPatch(rig->cameras[c], &groups[c], &failed)) {
        return {total.iterations, false, "camera " + camera_names[c] + ": a point of view " +
                                             std::to_string(rig->cameras[c].view[failed] + 1) + " is behind the splined lens"};
      }
    }
    const SolveSummary s = SolveRigOnce(rig, groups, max_iterations, threads, cancel);
    total.iterations += s.iterations;
    total.usable = s.usable;
    total.message = s.message;
    rig->SyncViewPoses();
    bool in_rings = true;
    for (size_t c = 0; c < rig->cameras.size(); ++c) in_rings = in_rings && (groups[c].empty() || PatchesInRings(rig->cameras[c], groups[c]));
    if (!s.usable || Cancelled(cancel) || in_rings) break;
  }
  return total;
}

namespace {

// The global columns of the rig's parameters: each camera's free intrinsics and its free knots, each
// pose from the reference, the warp; per camera and Jacobian block of its views (TermOf's order)
// the global column of each of the block's columns (-1: none), and its frame's block.
struct RigColumns {
  std::vector<std::vector<std::vector<int>>> block;
  std::vector<size_t> frame_block;
};
RigColumns ColumnsOf(const RigProblem& rig, const std::vector<std::string>& camera_names, RigInformation* out) {
  const size_t n_cameras = rig.cameras.size();
  std::vector<std::vector<int>> intrinsics(n_cameras), knots(n_cameras), pose(n_cameras);
  for (size_t c = 0; c < n_cameras; ++c) {
    const Problem& camera = rig.cameras[c];
    for (int i = 0; i < kIntr; ++i) {
      intrinsics[c].push_back(camera.free[i] ? static_cast<int>(out->names.size()) : -1);
      if (camera.free[i]) out->names.push_back(camera_names[c] + "." + IntrinsicParameterName(i, camera.lens));
    }
    for (int k = 0; k < camera.NumKnots(); ++k) {
      knots[c].push_back(FreeKnots(rig, c) ? static_cast<int>(out->names.size()) : -1);
      if (FreeKnots(rig, c)) out->names.push_back(camera_names[c] + "." + camera.spline.KnotName(k));
    }
    if (FreeKnots(rig, c)) {
      const std::vector<KnotRegularization> r = KnotRegularizationsOf(camera.spline, knots[c][0]);
      out->regularization.insert(out->regularization.end(), r.begin(), r.end());
    }
  }
  for (size_t c = 1; c < n_cameras; ++c) {
    for (const char* n : kRigPoseNames) {
      pose[c].push_back(static_cast<int>(out->names.size()));
      out->names.push_back(camera_names[c] + "." + n);
    }
  }
  std::vector<int> warp(kWarp, -1);
  for (int i = 0; rig.board_warp && i < kWarp; ++i) {
    warp[i] = static_cast<int>(out->names.size());
    out->names.push_back(i == 0 ? "warp_x" : "warp_y");
  }
  RigColumns columns;
  for (size_t c = 0; c < n_cameras; ++c) {
    std::vector<std::vector<int>> blocks = {intrinsics[c], std::vector<int>(kPose, -1), warp};
    if (c > 0) blocks.insert(blocks.begin() + 1, pose[c]);
    if (rig.cameras[c].NumKnots() > 0) blocks.push_back(knots[c]);
    columns.block.push_back(blocks);
    columns.frame_block.push_back(c > 0 ? 2 : 1);
  }
  return columns;
}

}  // namespace

StatusOr<RigInformation> RigInformationOf(const RigProblem& rig, const std::vector<std::string>& camera_names) {
  RigInformation out;
  const RigColumns columns = ColumnsOf(rig, camera_names, &out);
  const size_t n_cameras = rig.cameras.size();
  const int n_global = static_cast<int>(out.names.size());
  const size_t n_frames = rig.reference_from_target.size();
  out.u = Eigen::MatrixXd::Zero(n_global, n_global);
  out.w.assign(n_frames, Eigen::MatrixXd::Zero(n_global, kPose));
  out.v.assign(n_frames, Matrix6d::Zero());
  out.camera_ssr.assign(n_cameras, 0.0);
  out.camera_points.assign(n_cameras, 0);
  for (size_t c = 0; c < n_cameras; ++c) {
    for (size_t v = 0; v < rig.cameras[c].points.size(); ++v) {
      auto term = TermOf(rig, c, v);
      const int rows = term.cost->num_residuals();
      std::vector<Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>> blocks;
      for (int32_t size : term.cost->parameter_block_sizes()) blocks.emplace_back(rows, size);
      std::vector<double*> jacobians;
      for (auto& b : blocks) jacobians.push_back(b.data());
      Eigen::VectorXd r(rows);
      if (!term.cost->Evaluate(term.blocks.data(), r.data(), jacobians.data())) {
        return Status::Error("camera " + camera_names[c] + ": a point of view " +
                             std::to_string(rig.cameras[c].view[v] + 1) + " is behind the camera in the rig's solution");
      }
      out.camera_ssr[c] += r.squaredNorm();
      out.camera_points[c] += rig.cameras[c].points[v].size();
      AddView(blocks, columns.block[c], columns.frame_block[c], rig.frame_of_view[c][v], &out);
    }
  }
  for (double s : out.camera_ssr) out.ssr += s;
  for (const KnotRegularization& r : out.regularization) out.u.block<2, 2>(r.column, r.column) += r.information;
  for (size_t c = 0; c < n_cameras; ++c) {  // a prior's information, on the free intrinsics it has
    const std::vector<int>& column = columns.block[c][0];
    for (int a = 0; HasPrior(rig, c) && a < kIntr; ++a) {
      for (int b = 0; b < kIntr; ++b) {
        if (column[a] >= 0 && column[b] >= 0) out.u(column[a], column[b]) += rig.prior_information[c](a, b);
      }
    }
  }
  return out;
}

StatusOr<Eigen::MatrixXd> RigInformation::Schur() const {
  Eigen::MatrixXd s = u;
  for (size_t f = 0; f < v.size(); ++f) {
    const Eigen::LDLT<Matrix6d> frame(v[f]);
    if (frame.info() != Eigen::Success || frame.vectorD().minCoeff() <= 1e-12 * v[f].diagonal().maxCoeff()) {
      return Status::Undetermined("frame " + std::to_string(f + 1) + ": its target pose is undetermined");
    }
    s.noalias() -= w[f] * frame.solve(w[f].transpose());
  }
  return Eigen::MatrixXd(0.5 * (s + s.transpose()));
}

}  // namespace p4pcal::internal
