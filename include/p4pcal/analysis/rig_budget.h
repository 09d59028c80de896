// SPDX-License-Identifier: Apache-2.0
// A rig's precision before it is built (the seed's budget for rigs): the first-order sigma of a
// point the rig triangulates at each of the design's working points, per source: the image noise of
// the measurement (per observation, independent), the intrinsics' calibration and the poses'
// calibration (the same for every later measurement: they do not average out). The rig is the
// design's (RigDesign, design.h) with the design's uncertainties, or a calibrated rig file's, with its
// joint covariance. SimulateRigBudget checks it by Monte Carlo: per trial one calibration error
// drawn from the covariance and one set of noisy pixels, the point triangulated with the erring rig.
#pragma once

#include <cstdint>
#include <vector>

#include <Eigen/Core>

#include "p4pcal/analysis/design.h"
#include "p4pcal/base/error.h"
#include "p4pcal/base/run_control.h"
#include "p4pcal/calibration/rig.h"

namespace p4pcal {

// The rig a design describes: "reference" (the design's camera) and the rig section's cameras with
// the design's intrinsics; its covariance over each camera's fx fy cx cy (sigma f * focal_length_percent
// / 100, principal_point_px) and each pose's rx ry rz (rad) tx ty tz (mm) from the rig section, all
// independent; its pixel sigma the design's image_noise_px. An error when the design has no rig.
StatusOr<RigCalibration> DesignRig(const SystemDesign& design);

struct RigPointBudget {
  Eigen::Vector3d point_mm = Eigen::Vector3d::Zero();  // in the reference camera's frame
  int n_cameras = 0;                                   // that see it
  // The point's covariance per source (mm^2).
  Eigen::Matrix3d image_noise = Eigen::Matrix3d::Zero(), intrinsics = Eigen::Matrix3d::Zero(),
                  extrinsics = Eigen::Matrix3d::Zero();
  Eigen::Matrix3d Total() const { return image_noise + intrinsics + extrinsics; }
  // The sigmas of x, y, z of one of the covariances above.
  static Eigen::Vector3d Sigma(const Eigen::Matrix3d& covariance) { return covariance.diagonal().cwiseMax(0).cwiseSqrt(); }
};

// The budget at each of `points_mm` (reference frame) seen by two or more of the rig's cameras (in
// their images, in front), at `image_noise_px` per observation. The intrinsics' part is the
// covariance's blocks of every camera's intrinsics, the extrinsics' the poses' and their cross
// terms with the intrinsics (and the warp). An error names the point the cameras do not see twice.
StatusOr<std::vector<RigPointBudget>> ComputeRigBudget(const RigCalibration& rig, const std::vector<Eigen::Vector3d>& points_mm,
                                                       double image_noise_px);
// DesignRig's budget at the design's working points.
StatusOr<std::vector<RigPointBudget>> ComputeRigBudget(const SystemDesign& design);

// What a design's point budget is computed from: the design's rig (DesignRig), or a calibrated rig
// (`measured`, its cameras, poses and joint covariance) instead; the working points the design's
// rig section's, else its nominal translation; the design's image noise.
struct RigBudgetInput {
  RigCalibration rig;
  std::vector<Eigen::Vector3d> points_mm;
  double image_noise_px = 0.0;
};
StatusOr<RigBudgetInput> RigBudgetInputOf(const SystemDesign& design, const RigCalibration* measured = nullptr);

struct RigPointSimulation {
  Eigen::Vector3d point_mm = Eigen::Vector3d::Zero();
  Eigen::Vector3d predicted_sigma_mm = Eigen::Vector3d::Zero();  // the budget's total
  Eigen::Vector3d rms_mm = Eigen::Vector3d::Zero();              // of the trials' errors
  int trials = 0;
};

struct RigSimulationOptions {
  int trials = 10000;
  uint64_t seed = 1;
  RunControl run;
  Status Validate() const;  // names the offending field
};

// Monte Carlo of ComputeRigBudget: the same at any thread count (each trial seeded by its index).
StatusOr<std::vector<RigPointSimulation>> SimulateRigBudget(const RigCalibration& rig,
                                                            const std::vector<Eigen::Vector3d>& points_mm,
                                                            double image_noise_px, const RigSimulationOptions& options);

}  // namespace p4pcal
