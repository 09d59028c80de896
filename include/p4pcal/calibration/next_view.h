// Which view to take next: the first-order effect of one more view on a calibration (issue 21's
// `next-view`, its core). The calibration's information about its global parameters (the free
// intrinsics, and the board warp when fitted) is the Schur complement S = sum over views of
// J_g^T J_g - W V^-1 W^T, each view's pose marginalised (calibrate.h). One more view at pose P,
// seeing points I, adds its own term, computed from its Jacobian at the current estimate: it needs
// no pixels, only where the board is and which points the camera sees. (S + S_P)^-1 times the
// calibration's sigma^2 is the covariance the calibration would have with the view, to first
// order: the estimate is taken not to move, and the pixel sigma to stay. The objective is the
// worst or mean of calibrate's projection uncertainty (mrcal's, calibrate.h) over a grid at a
// working range, with the view's pose among the frames the point is held in.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "p4pcal/base/camera.h"
#include "p4pcal/base/error.h"
#include "p4pcal/base/pose.h"
#include "p4pcal/base/target.h"
#include "p4pcal/calibration/calibrate.h"

namespace p4pcal {

enum class NextViewObjective {
  kWorstProjection,  // the largest projection sigma over the grid (px)
  kMeanProjection,   // their mean (px)
};
const char* NextViewObjectiveName(NextViewObjective objective);  // worst, mean
StatusOr<NextViewObjective> ParseNextViewObjective(const std::string& name);

struct NextViewOptions {
  NextViewObjective objective = NextViewObjective::kWorstProjection;
  // The working range (mm from the camera) of the projection uncertainty; 0: the calibration's
  // own (its first projection_uncertainty grid's range, the views' median distance by default).
  double range_mm = 0.0;
  int grid_cols = 16, grid_rows = 12;  // cells across the image
  // A candidate's point counts when it projects at least this far inside the image (px).
  double margin_px = 0.0;

  Status Validate() const;
};

// The calibration as it would be with one more view, to first order.
struct ViewOutlook {
  int n_points = 0;  // the view's points used (inside the image, in front of the camera)
  IntrinsicsCovariance covariance = IntrinsicsCovariance::Zero();  // camera.h order
  ProjectionUncertainty projection_uncertainty;                  // at the working range
  double objective_px = 0.0;

  Eigen::VectorXd StdDev(const std::vector<int>& parameters) const;  // per camera.h index given
};

class NextViewPlanner {
 public:
  // For `calibration`, the result of Calibrate(target, width, height, views, options): its views'
  // points (those it used, outliers left out), poses, intrinsics and sigma.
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

  struct State;  // opaque: the calibration's problem and normal equations (src/calibration/)

 private:
  explicit NextViewPlanner(std::shared_ptr<const State> state) : state_(std::move(state)) {}
  std::shared_ptr<const State> state_;
};

}  // namespace p4pcal
