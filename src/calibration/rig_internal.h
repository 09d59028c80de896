// SPDX-License-Identifier: Apache-2.0
// The state of a rig's joint solve (rig.h) and the operations on it, shared by rig.cc (the
// orchestration: each camera's own calibration, the start, the result) and rig_solve.cc (the Ceres
// problem, its Jacobian and the joint covariance).
#pragma once

#include <array>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "p4pcal/base/cancel.h"
#include "p4pcal/base/error.h"
#include "p4pcal/base/target.h"
#include "p4pcal/calibration/rig.h"
#include "calibration/problem.h"

namespace p4pcal::internal {

// Every camera's solve state (its intrinsics, holds, lens, a splined lens's knots and the points of
// its used views, whose poses are the composition below: SyncViewPoses), the frame of each of those
// views, the cameras' poses from the reference and the frames' target poses, all as (rvec, t)
// (problem.h), and the one board warp.
struct RigProblem {
  std::vector<Problem> cameras;
  std::vector<std::vector<int>> frame_of_view;  // per camera, per problem view
  std::vector<std::array<double, kPose>> camera_from_reference;  // [0] the identity, held
  std::vector<std::array<double, kPose>> reference_from_target;  // per frame
  std::array<double, kWarp> warp{};
  bool board_warp = false;
  bool hold_knots = false;  // a splined lens's knots held with its intrinsics (hold_intrinsics)
  // Per camera: a prior's mean (camera.h order) and weighted information (s^2 times the prior's
  // information over the free intrinsics, zero elsewhere; all zero: no prior). rig.h, RigCamera.
  std::vector<IntrinsicParameters> prior_mean;
  std::vector<Eigen::Matrix<double, kIntr, kIntr>> prior_information;

  int NumPoints() const;
  // Each camera's view poses set to camera_from_reference * reference_from_target of its frame.
  void SyncViewPoses();
};

// The pose of camera c's view of frame f: camera_from_reference[c] * reference_from_target[f].
std::array<double, kPose> ComposePoses(const std::array<double, kPose>& a_from_b,
                                       const std::array<double, kPose>& b_from_c);

// rig_start.cc: every camera's pose from the reference and every frame's target pose (rig.h's
// start), views of a half-turn symmetric target relabelled to their frame's labelling; a camera the
// frames do not connect to the reference is named. `shared` as RigCalibration::shared_frames.
Status StartRig(const std::vector<RigCamera>& cameras, const PlanarTarget& target, const Eigen::MatrixXi& shared,
                RigProblem* rig);

// The joint solve; a splined lens's views by groups of points (point_groups.h), solved again (at most
// twice) when the solution moves a point's patch beyond its group's ring, as one camera's.
SolveSummary SolveRig(RigProblem* rig, const std::vector<std::string>& camera_names, int max_iterations, int threads,
                      const CancelFlag* cancel);

// At the current state: the whitened residuals' sum of squares (per camera and their count of
// points too), and the information J^T J of every free parameter in Schur form: U over the global
// parameters (`names`), and per frame W_f (globals x its pose) and V_f (its pose's 6 x 6). A splined
// lens's knots are globals, their regularisation's information in U and listed.
struct RigInformation {
  std::vector<std::string> names;  // of the global parameters (rig.h's parameter_names)
  std::vector<KnotRegularization> regularization;
  Eigen::MatrixXd u;
  std::vector<Eigen::MatrixXd> w;
  std::vector<Eigen::Matrix<double, 6, 6>> v;
  double ssr = 0.0;
  std::vector<double> camera_ssr;
  std::vector<int> camera_points;

  // S = U - sum_f W_f V_f^-1 W_f^T, the globals' information with the frames marginalised
  // (exactly symmetric); Undetermined when a frame's pose is.
  StatusOr<Eigen::MatrixXd> Schur() const;
};
StatusOr<RigInformation> RigInformationOf(const RigProblem& rig, const std::vector<std::string>& camera_names);

}  // namespace p4pcal::internal
