// SPDX-License-Identifier: Apache-2.0
// Which view to take next (`p4pcal next-view`, docs/next-view.md): the first-order effect of one
// more view on a calibration, and the feasible poses that improve it most. The calibration's
// information about its global parameters (the free intrinsics, and the board warp when fitted)
// is the Schur complement S = sum over views of
// J_g^T J_g - W V^-1 W^T, each view's pose marginalised (calibrate.h). One more view at pose P,
// seeing points I, adds its own term, computed from its Jacobian at the current estimate: it needs
// no pixels, only where the board is and which points the camera sees. (S + S_P)^-1 times the
// calibration's sigma^2 is the covariance the calibration would have with the view, to first
// order: the estimate is taken not to move, and the pixel sigma to stay. The objective is the
// worst or mean of calibrate's projection uncertainty (mrcal's, calibrate.h) over a grid at a
// working range, with the view's pose among the frames the point is held in; or named
// parameters' sigmas, or a pose's at a working pose, over their requirements.
#pragma once

#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "p4pcal/base/camera.h"
#include "p4pcal/base/error.h"
#include "p4pcal/base/option_fields.h"
#include "p4pcal/base/pose.h"
#include "p4pcal/base/run_control.h"
#include "p4pcal/base/target.h"
#include "p4pcal/calibration/calibrate.h"
#include "p4pcal/estimators/pose_requirement.h"

namespace p4pcal {

enum class NextViewObjective {
  kWorstProjection,  // the largest projection sigma over the grid (px)
  kMeanProjection,   // their mean (px)
  kParameters,       // the largest of named parameters' sigmas, each over its required sigma
  kPose,             // the largest of a pose's sigmas at a working pose over its requirement
};
const char* NextViewObjectiveName(NextViewObjective objective);  // worst, mean, parameters, pose
const char* NextViewObjectiveUnit(NextViewObjective objective);  // px, or ratio (1: just met)

struct NextViewOptions {
  NextViewObjective objective = NextViewObjective::kWorstProjection;
  double required_px = 0.0;  // kWorstProjection, kMeanProjection: the objective's requirement; 0: none
  // kParameters: camera.h indices of free parameters, and each one's required 1-sigma in its unit
  // (px, or none for distortion); 0: its current sigma (the objective is then the largest ratio to
  // now, and never met).
  std::vector<int> parameters;
  std::vector<double> required_sigma;
  // kPose: the requirement (pose_requirement.h) at the working pose of `pose_target` (empty: the
  // calibration's target), seen with the calibration's pixel sigma; the intrinsics' covariance
  // enters it as in `pose` (covariance.h, PropagateIntrinsicsCovariance). Without a working pose:
  // the target facing the camera, centred on the optical axis at the working range.
  PoseRequirement pose_requirement;
  std::optional<Pose> working_pose;
  PlanarTarget pose_target;
  // The working range (mm from the camera) of the projection uncertainty; 0: the calibration's
  // own (its first projection_uncertainty grid's range, the views' median distance by default).
  double range_mm = 0.0;
  int grid_cols = 16, grid_rows = 12;  // cells across the image
  // A candidate's point counts when it projects at least this far inside the image (px).
  double margin_px = 0.0;

  Status Validate() const;
};

// The objective of --objective: "worst", "mean", or parameter names each with an optional
// required sigma ("fx,cx" or "fx=0.5,k1=0.002"), checked against the model's free parameters.
Status ParseNextViewObjective(const std::string& text, CameraModel model, NextViewOptions* options);

// The calibration as it would be with one more view, to first order.
struct ViewOutlook {
  Pose camera_from_target;  // the view's: as given, or posed from its pixels (WithView)
  int n_points = 0;  // the view's points used (inside the image, in front of the camera)
  IntrinsicsCovariance covariance = IntrinsicsCovariance::Zero();  // camera.h order
  ProjectionUncertainty projection_uncertainty;                  // at the working range
  Vector6d pose_sigmas = Vector6d::Zero();  // kPose: at the working pose (rad, mm; pose_requirement.h)
  double objective = 0.0;                   // in NextViewObjectiveUnit
  bool met = false;                         // the objective's requirement holds (never without one)

  Eigen::VectorXd StdDev(const std::vector<int>& parameters) const;  // per camera.h index given
};

class NextViewPlanner {
 public:
  // For `calibration`, a result of Calibrate: its solve state (Calibration::state) holds the target,
  // the points of the views it used (outliers left out) and their poses; the result, the
  // intrinsics and sigma. An error for a Calibration without one.
  static StatusOr<NextViewPlanner> Create(const Calibration& calibration, const NextViewOptions& next = {});
  // The same, checked to be the result of Calibrate(target, width, height, views, options).
  static StatusOr<NextViewPlanner> Create(const PlanarTarget& target, const std::vector<CalibrationView>& views,
                                          const CalibrateOptions& options, const Calibration& calibration,
                                          const NextViewOptions& next = {});

  // The objective of the calibration as it is (the same grid and range as the outlooks).
  const ViewOutlook& current() const;
  // One more view at `camera_from_target` seeing `points` (target indices); empty: every point
  // that projects inside the image. An error when fewer than 4 points are seen, or they cannot
  // pose the view (collinear, all behind the camera).
  StatusOr<ViewOutlook> WithPose(const Pose& camera_from_target, const std::vector<int>& points = {}) const;
  // An observed view (e.g. a frame not yet used): its pose from its pixels at the calibrated
  // camera (the closed form, refined), then WithPose of its points. Its pixels serve only to
  // pose it: the first-order information does not depend on where the noise put them.
  StatusOr<ViewOutlook> WithView(const CalibrationView& view) const;

  // The calibrated camera, its target, and the poses of the views it used.
  const Intrinsics& camera() const;
  const PlanarTarget& target() const;
  std::vector<Pose> view_poses() const;
  const NextViewOptions& options() const;

  struct State;  // opaque: the calibration's frames, normal equations and grid (src/calibration/)

 private:
  explicit NextViewPlanner(std::shared_ptr<const State> state) : state_(std::move(state)) {}
  std::shared_ptr<const State> state_;
};

// The poses a person with the board in hand can reach, from which SuggestViews samples.
struct FeasiblePoses {
  // The distance of the target's centre from the camera (mm); 0: from 0.8 x the nearest view's to
  // 1.25 x the farthest view's.
  double min_distance_mm = 0.0, max_distance_mm = 0.0;
  double max_tilt_deg = 50.0;  // of the target's normal from the line of sight to its centre
  // A target that must be seen whole (not coded: target.h) has every point inside the image; a
  // coded one (ChArUco, AprilGrid) at least half of them, or all with `whole_target`.
  bool whole_target = false;
  // Inside means at least this share of the image's smaller side from its edge (where the lens
  // model is least known and detectors lose points).
  double margin_fraction = 0.02;
  int samples = 1000;  // random poses scored
  int refined = 8;     // the best of them (at most all) refined by local search
  int steps = 60;      // local-search evaluations per refined pose
  int seed = 1;        // of the sampled poses, >= 0

  Status Validate() const;  // the ranges of FeasiblePosesFields, then min <= max distance
};

// The field table of FeasiblePoses (base/option_fields.h): next-view's flags and Python's keywords.
const std::vector<OptionField<FeasiblePoses>>& FeasiblePosesFields();

struct SuggestedView {
  Pose camera_from_target;
  double distance_mm = 0.0, tilt_deg = 0.0;          // of the target's centre, and its normal
  Eigen::Vector2d centre_px = Eigen::Vector2d::Zero();  // where the target's centre appears
  ViewOutlook outlook;
};

// The `count` best feasible next poses, best first: `feasible.samples` poses drawn at random (the
// centre's pixel uniform over the image, its distance uniform in the range, the tilt's direction
// and the roll about the normal uniform, the tilt uniform in cos up to the maximum), each scored by
// the planner; the best `refined` improved by coordinate search over those six, each step halved
// when neither direction helps. Suggestions whose outlines lie within 5 % of the image diagonal of
// a better one's are left out. An error when no sampled pose is feasible.
struct ViewSuggestions {
  std::vector<SuggestedView> views;  // best first
  int sampled = 0;   // poses drawn
  int feasible = 0;  // of them feasible, each scored
  int scored = 0;    // outlooks computed, the local search's included
};
// `run`: progress after each sampled pose and each refined one (done, total); with its cancel set,
// Interrupted after the pose at hand; its threads: one (the search is sequential).
StatusOr<ViewSuggestions> SuggestViews(const NextViewPlanner& planner, const FeasiblePoses& feasible, int count,
                                       const RunControl& run = {});

// Where a pose holds the target: the distance of its points' centre from the camera (mm) and the
// tilt of its normal from the line of sight to that centre (deg).
void TargetGeometry(const PlanarTarget& target, const Pose& camera_from_target, double* distance_mm, double* tilt_deg);

// The outline of the target's points' bounding rectangle as `camera` images it at
// `camera_from_target` (px, `per_edge` points per edge, closed); points behind the camera left out.
std::vector<Eigen::Vector2d> TargetOutlinePx(const Intrinsics& camera, const PlanarTarget& target,
                                             const Pose& camera_from_target, int per_edge = 16);

}  // namespace p4pcal
