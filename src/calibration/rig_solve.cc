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
// reference_from_target, warp; the view's own cost (blocks intrinsics, pose, warp) at the composed
// pose, its pose Jacobian carried to the two poses by the composition's (Jets of width 12).
class RigViewCost : public ceres::CostFunction {
 public:
  explicit RigViewCost(std::unique_ptr<ceres::CostFunction> view) : view_(std::move(view)) {
    set_num_residuals(view_->num_residuals());
    *mutable_parameter_block_sizes() = {kIntr, kPose, kPose, kWarp};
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
    const double* inner[3] = {parameters[0], pose, parameters[3]};
    if (jacobians == nullptr) return view_->Evaluate(inner, residuals, nullptr);
    const bool poses = jacobians[1] != nullptr || jacobians[2] != nullptr;
    std::vector<double> d_pose(poses ? num_residuals() * kPose : 0);
    double* inner_jacobians[3] = {jacobians[0], poses ? d_pose.data() : nullptr, jacobians[3]};
    if (!view_->Evaluate(inner, residuals, inner_jacobians)) return false;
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

// The cost of camera c's view v and its parameter blocks (the reference's: the frame's pose alone),
// as const as the rig they point into: the solve's to change, the information's to read.
template <typename Pointer>
struct RigTerm {
  std::unique_ptr<ceres::CostFunction> cost;
  std::vector<Pointer> blocks;
};
template <typename Rig>
auto TermOf(Rig& rig, size_t c, size_t v) {
  using Pointer = decltype(rig.warp.data());
  auto& camera = rig.cameras[c];
  const Pointer frame = rig.reference_from_target[rig.frame_of_view[c][v]].data();
  if (c == 0) return RigTerm<Pointer>{ViewCostOf(camera, v), {camera.intrinsics.data(), frame, rig.warp.data()}};
  return RigTerm<Pointer>{std::make_unique<RigViewCost>(ViewCostOf(camera, v)),
                          {camera.intrinsics.data(), rig.camera_from_reference[c].data(), frame, rig.warp.data()}};
}

// One view's J^T J into the Schur blocks: its Jacobian blocks (intrinsics, [pose], frame, warp),
// the global columns of its free intrinsics (-1 held), of its camera's pose (-1 the reference) and
// of the warp (-1 not fitted), and its frame.
template <typename Blocks>
void AddView(const Blocks& blocks, const std::array<int, kIntr>& intrinsic_column, int pose_column, int warp_column,
             int f, RigInformation* out) {
  const int rows = static_cast<int>(blocks[0].rows());
  std::vector<int> columns;
  std::vector<Eigen::VectorXd> global;
  for (int i = 0; i < kIntr; ++i) {
    if (intrinsic_column[i] < 0) continue;
    columns.push_back(intrinsic_column[i]);
    global.push_back(blocks[0].col(i));
  }
  for (int i = 0; pose_column >= 0 && i < kPose; ++i) {
    columns.push_back(pose_column + i);
    global.push_back(blocks[1].col(i));
  }
  for (int i = 0; warp_column >= 0 && i < kWarp; ++i) {
    columns.push_back(warp_column + i);
    global.push_back(blocks.back().col(i));
  }
  Eigen::MatrixXd jg(rows, columns.size());
  for (size_t k = 0; k < columns.size(); ++k) jg.col(k) = global[k];
  const Eigen::MatrixXd jf = blocks[pose_column < 0 ? 1 : 2];
  const Eigen::MatrixXd ug = jg.transpose() * jg, wg = jg.transpose() * jf;
  for (size_t a = 0; a < columns.size(); ++a) {
    for (size_t b = 0; b < columns.size(); ++b) out->u(columns[a], columns[b]) += ug(a, b);
    out->w[f].row(columns[a]) += wg.row(a);
  }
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

SolveSummary SolveRig(RigProblem* rig, int max_iterations, int threads, const CancelFlag* cancel) {
  ceres::Problem::Options problem_options;
  problem_options.cost_function_ownership = ceres::TAKE_OWNERSHIP;
  ceres::Problem problem(problem_options);
  auto* ordering = new ceres::ParameterBlockOrdering;
  for (size_t c = 0; c < rig->cameras.size(); ++c) {
    for (size_t v = 0; v < rig->cameras[c].points.size(); ++v) {
      auto term = TermOf(*rig, c, v);
      problem.AddResidualBlock(term.cost.release(), nullptr, term.blocks);
    }
    if (HasPrior(*rig, c)) {
      problem.AddResidualBlock(new PriorCost(rig->prior_mean[c], rig->prior_information[c]), nullptr,
                               rig->cameras[c].intrinsics.data());
    }
    HoldIntrinsics(rig->cameras[c].free, rig->cameras[c].intrinsics.data(), &problem);
    ordering->AddElementToGroup(rig->cameras[c].intrinsics.data(), 1);
    if (c > 0) ordering->AddElementToGroup(rig->camera_from_reference[c].data(), 1);
  }
  for (auto& frame : rig->reference_from_target) {
    if (problem.HasParameterBlock(frame.data())) ordering->AddElementToGroup(frame.data(), 0);
  }
  ordering->AddElementToGroup(rig->warp.data(), 1);
  if (!rig->board_warp) problem.SetParameterBlockConstant(rig->warp.data());
  ceres::Solver::Options options;
  options.linear_solver_type = ceres::DENSE_SCHUR;
  options.linear_solver_ordering.reset(ordering);
  options.max_num_iterations = max_iterations;
  // As for one camera (solve.cc): converged far below any pixel noise.
  options.function_tolerance = 1e-12;
  options.gradient_tolerance = 1e-12;
  options.parameter_tolerance = 1e-12;
  options.num_threads = std::max(1, std::min<int>(threads, static_cast<int>(std::thread::hardware_concurrency())));
  options.logging_type = ceres::SILENT;
  struct Stop : ceres::IterationCallback {
    const CancelFlag* cancel;
    ceres::CallbackReturnType operator()(const ceres::IterationSummary&) override {
      return Cancelled(cancel) ? ceres::SOLVER_ABORT : ceres::SOLVER_CONTINUE;
    }
  } stop;
  stop.cancel = cancel;
  options.callbacks.push_back(&stop);
  ceres::Solver::Summary summary;
  ceres::Solve(options, &problem, &summary);
  return {static_cast<int>(summary.iterations.size()), summary.IsSolutionUsable(), summary.message};
}

StatusOr<RigInformation> RigInformationOf(const RigProblem& rig, const std::vector<std::string>& camera_names) {
  RigInformation out;
  // The global columns: each camera's free intrinsics, each pose from the reference, the warp;
  // then the frames'. column[c][i]: camera c's intrinsic i, or -1 when held.
  const size_t n_cameras = rig.cameras.size();
  std::vector<std::array<int, kIntr>> intrinsic_column(n_cameras);
  for (size_t c = 0; c < n_cameras; ++c) {
    for (int i = 0; i < kIntr; ++i) {
      intrinsic_column[c][i] = -1;
      if (!rig.cameras[c].free[i]) continue;
      intrinsic_column[c][i] = static_cast<int>(out.names.size());
      out.names.push_back(camera_names[c] + "." + IntrinsicParameterName(i, rig.cameras[c].lens));
    }
  }
  std::vector<int> pose_column(n_cameras, -1);
  for (size_t c = 1; c < n_cameras; ++c) {
    pose_column[c] = static_cast<int>(out.names.size());
    for (const char* n : kRigPoseNames) out.names.push_back(camera_names[c] + "." + n);
  }
  const int warp_column = rig.board_warp ? static_cast<int>(out.names.size()) : -1;
  if (rig.board_warp) out.names.insert(out.names.end(), {"warp_x", "warp_y"});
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
      AddView(blocks, intrinsic_column[c], c > 0 ? pose_column[c] : -1, warp_column, rig.frame_of_view[c][v], &out);
    }
  }
  for (double s : out.camera_ssr) out.ssr += s;
  for (size_t c = 0; c < n_cameras; ++c) {  // a prior's information, on the free intrinsics it has
    for (int a = 0; HasPrior(rig, c) && a < kIntr; ++a) {
      for (int b = 0; b < kIntr; ++b) {
        if (intrinsic_column[c][a] >= 0 && intrinsic_column[c][b] >= 0) {
          out.u(intrinsic_column[c][a], intrinsic_column[c][b]) += rig.prior_information[c](a, b);
        }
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
