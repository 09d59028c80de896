// SPDX-License-Identifier: Apache-2.0
// A system design: the camera, the target, the nominal poses and the error sources of a
// calibration rig (read from the YAML file of docs/config.md by formats/design_file.h).
#pragma once

#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "p4pcal/analysis/budget.h"
#include "p4pcal/analysis/visibility.h"
#include "p4pcal/base/attitude.h"
#include "p4pcal/base/camera.h"
#include "p4pcal/base/error.h"
#include "p4pcal/base/pose.h"
#include "p4pcal/base/target.h"
#include "p4pcal/estimators/estimator_names.h"

namespace p4pcal {

// A target to compare against the design's own, with the name of the series it belongs to.
struct TargetVariant {
  std::string group;
  PlanarTarget target;
};

// The most target points one design may hold, its target and alternative targets together (ten
// of the largest supported targets): aliases let a few lines name thousands of large targets.
inline constexpr long long kMaxDesignTargetPoints = 10 * kMaxTargetPoints;

// A design's rig (the file's `rig:` section, docs/config.md): the design's camera is the reference,
// each other camera has its intrinsics and a pose from it; the working points where the rig
// measures, in the reference camera's frame; the calibration's 1-sigma of every pose component (the
// intrinsics' from the design's errors: focal_length_percent, principal_point_px, as 1-sigma).
struct RigDesign {
  std::vector<std::string> names;            // the other cameras
  std::vector<Pose> camera_from_reference;   // the other cameras'
  std::vector<Eigen::Vector3d> points_mm;    // the working points
  double rotation_sigma_deg = 0.0;           // each rotation vector component's
  double translation_sigma_mm = 0.0;         // each translation component's
};

struct SystemDesign {
  Intrinsics camera;
  PlanarTarget target;
  Eigen::Vector3d translation_mm = Eigen::Vector3d::Zero();
  std::vector<Attitude> attitudes;
  Visibility visibility;  // which target points each nominal pose sees; default all
  ErrorSources errors;
  std::vector<Estimator> estimators;
  std::vector<TargetVariant> alternative_targets;  // optional; for `p4pcal compare-targets`
  std::optional<RigDesign> rig;                    // optional; for the rig's point budget (rig_budget.h)
};

// The target points the design's camera sees at nominal attitude `index` (its visibility).
StatusOr<VisibleTarget> DesignVisibleTarget(const SystemDesign& design, size_t index);

// The budget (budget.h) of each of the design's estimators at each nominal attitude, of the points
// seen there, estimators outer. An error names the attitude ("attitude 3 of 4 (refined): ...").
StatusOr<std::vector<Budget>> ComputeDesignBudgets(const SystemDesign& design);

// The design's principal-point and focal-length errors from a calibration of its camera
// (SetIntrinsicErrorsFromCovariance). An error when the calibrated camera's image size is not the
// design's: its standard deviations in px belong to another camera.
Status ApplyCalibratedCamera(const Intrinsics& calibrated, const IntrinsicsCovariance& covariance, SystemDesign* design);

}  // namespace p4pcal
