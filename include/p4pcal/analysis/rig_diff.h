// SPDX-License-Identifier: Apache-2.0
// Did a rig move? Two calibrations of one rig (calibration/rig.h) compared camera by camera: each
// camera's pose from the reference, B's minus A's (rotation vector, rad; translation, mm), against
// the two calibrations' combined uncertainty C = C_A + C_B (independent calibrations): a z-score
// per component, the Mahalanobis distance d = sqrt(delta^T C^-1 delta) and its chi^2 p-value on 6
// degrees of freedom (p = exp(-d^2 / 2) (1 + d^2 / 2 + d^4 / 8)). A camera whose rotation a splined
// lens absorbs is judged by its optical centre alone, on 3 (p = erfc(d / sqrt 2) + sqrt(2 / pi) d
// exp(-d^2 / 2)). Each camera's projection difference is projection_diff.h's.
#pragma once

#include <string>
#include <vector>

#include "p4pcal/base/error.h"
#include "p4pcal/base/pose.h"
#include "p4pcal/calibration/rig.h"

namespace p4pcal {

struct CameraPoseChange {
  std::string camera;
  Vector6d change = Vector6d::Zero();  // B - A: rx ry rz (rad), tx ty tz (mm)
  Vector6d z = Vector6d::Zero();       // change / its combined sigma, per component
  double mahalanobis = 0.0;
  double p_value = 1.0;
  // The optical centre's change (B - A, in the reference's frame, mm) and its z-scores against the
  // combined covariance of the centres (RigCalibration::CentreCovariance).
  Eigen::Vector3d centre_change_mm = Eigen::Vector3d::Zero();
  Eigen::Vector3d centre_z = Eigen::Vector3d::Zero();
  // What mahalanobis and p_value (and `moved`) judge: 6, the whole pose; 3, the centre alone, when a
  // splined lens's rotation is not determined apart from its knots in A or B
  // (RigCalibration::RotationAbsorbedByLens; `z` is then not computed, 0).
  int judged_parameters = 6;
  // "camera right moved 0.41 mm (3.9 sigma) along x; Mahalanobis 4.2 on 6 parameters, p 0.0012"
  std::string summary;
};

// Every camera but the reference that both rigs have (by name; the references must be the same
// camera). `significance`: a change whose p-value is below it is `moved`.
struct RigPoseDiff {
  std::vector<CameraPoseChange> cameras;
  bool moved = false;
};
StatusOr<RigPoseDiff> DiffRigPoses(const RigCalibration& a, const RigCalibration& b, double significance = 0.01);

}  // namespace p4pcal
