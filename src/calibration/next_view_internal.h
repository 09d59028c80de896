// SPDX-License-Identifier: Apache-2.0
// Private to next_view.h: the objectives' terms (next_view_objective.cc) that the planner (next_view.cc)
// scores an outlook with: what each objective needs from the calibration, and the score of an outlook.
#pragma once

#include <vector>

#include "p4pcal/base/camera.h"
#include "p4pcal/base/error.h"
#include "p4pcal/base/pose.h"
#include "p4pcal/base/target.h"
#include "p4pcal/calibration/calibrate.h"
#include "p4pcal/calibration/next_view.h"

namespace p4pcal::internal {

struct ObjectiveTerms {
  // kParameters: each named parameter's reference sigma (its requirement, or its sigma now).
  std::vector<double> reference_sigma;
  bool required = false;  // every reference is a requirement (else the objective is never met)
  // kPose: the working pose of the pose target, and its covariance from the pixel noise alone.
  Intrinsics camera;
  PlanarTarget target;
  Pose working;
  Matrix6d noise = Matrix6d::Zero();
};

StatusOr<ObjectiveTerms> PrepareObjective(const PlanarTarget& target, const Calibration& calibration, double range_mm,
                                          const NextViewOptions& next);
// Sets the outlook's objective, met and (kPose) pose_sigmas from its covariance and grid.
void ScoreOutlook(const NextViewOptions& next, const ObjectiveTerms& terms, ViewOutlook* outlook);

}  // namespace p4pcal::internal
