// SPDX-License-Identifier: Apache-2.0
// The first-order effect of one more view on a calibration (next_view.h).
#include "p4pcal/calibration/next_view.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>
#include <utility>
#include <vector>

#include <Eigen/Dense>

#include "p4pcal/base/io.h"
#include "p4pcal/estimators/estimator.h"
#include "calibration/next_view_internal.h"
#include "calibration/calibrate_internal.h"

namespace p4pcal {

using namespace internal;  // the steps of calibration/calibrate_internal.h

struct NextViewPlanner::State {
  PlanarTarget target;
  Intrinsics camera;
  std::vector<int> parameters;  // the model's (Calibration::parameters)
  double sigma_px = 0.0;
  double range_mm = 0.0;
  NextViewOptions next;
  // The calibration's configuration and poses, without its points: the frames a projected point
  // is held in (ProjectionUncertaintyGrid), and the template of a candidate's one-view problem.
  Problem frames;
  Normal normal;
  ProjectionGrid grid;  // of `frames` at the range
  std::vector<Pose> view_poses;
  ObjectiveTerms terms;  // what the objective needs of the calibration
  ViewOutlook current;
};

namespace {

// The outlook of a calibration whose information is `schur` (its poses the state's, and `extra`).
ViewOutlook Outlook(const NextViewPlanner::State& state, const Eigen::MatrixXd& schur, const ExtraView* extra) {
  ViewOutlook outlook;
  Normal normal;
  normal.columns = state.normal.columns;
  normal.schur_inverse = SymmetricInverse(schur);
  Calibration covariance;
  covariance.parameters = state.parameters;
  FillCovariance(state.frames, normal, state.sigma_px * state.sigma_px, &covariance);
  outlook.covariance = covariance.covariance;
  outlook.projection_uncertainty = EvaluateProjectionGrid(state.grid, normal.schur_inverse, state.sigma_px, extra);
  ScoreOutlook(state.next, state.terms, &outlook);
  return outlook;
}

}  // namespace

StatusOr<NextViewPlanner> NextViewPlanner::Create(const Calibration& calibration, const NextViewOptions& next) {
  if (Status s = next.Validate(); !s.ok()) return s;
  if (!calibration.state) {
    return Status::Error("the calibration holds no solve state (one that Calibrate made does): calibrate the views");
  }
  const CalibrationState& solved = *calibration.state;
  return NoThrow("next view", [&]() -> StatusOr<NextViewPlanner> {
    auto state = std::make_shared<State>();
    state->target = solved.target;
    state->camera = calibration.camera;
    state->parameters = calibration.parameters;
    state->sigma_px = calibration.sigma_px;
    state->next = next;
    state->range_mm = next.range_mm > 0 ? next.range_mm
                      : calibration.projection_uncertainty.empty() ? 0.0
                                                                   : calibration.projection_uncertainty[0].range_mm;
    if (!(state->range_mm > 0)) return Status::Error("no working range: give range_mm");
    state->frames = solved.problem;
    state->frames.points.clear();  // the poses are the frames; the points are in the normal
    state->normal = solved.normal;
    state->grid = PrecomputeProjectionGrid(state->frames, state->normal, state->camera, state->range_mm,
                                           next.grid_cols, next.grid_rows);
    for (const CalibratedView& v : calibration.views) {
      if (v.used) state->view_poses.push_back(v.camera_from_target);
    }
    StatusOr<ObjectiveTerms> terms = PrepareObjective(solved.target, calibration, state->range_mm, next);
    if (!terms.ok()) return terms.status();
    state->terms = std::move(*terms);
    state->current = Outlook(*state, state->normal.schur, nullptr);
    return NextViewPlanner(std::move(state));
  });
}

StatusOr<NextViewPlanner> NextViewPlanner::Create(const PlanarTarget& target, const std::vector<CalibrationView>& views,
                                                  const CalibrateOptions& options, const Calibration& calibration,
                                                  const NextViewOptions& next) {
  if (calibration.state && (calibration.views.size() != views.size() ||
                            calibration.state->target.points_mm != target.points_mm ||
                            calibration.state->options.model != options.model)) {
    return Status::Error("the calibration is not of these views, target and model (" +
                         std::to_string(calibration.views.size()) + " views calibrated, " + std::to_string(views.size()) +
                         " given)");
  }
  return Create(calibration, next);
}

const ViewOutlook& NextViewPlanner::current() const { return state_->current; }
const Intrinsics& NextViewPlanner::camera() const { return state_->camera; }
const PlanarTarget& NextViewPlanner::target() const { return state_->target; }
std::vector<Pose> NextViewPlanner::view_poses() const { return state_->view_poses; }
const NextViewOptions& NextViewPlanner::options() const { return state_->next; }

StatusOr<ViewOutlook> NextViewPlanner::WithPose(const Pose& camera_from_target, const std::vector<int>& points) const {
  if (Status s = camera_from_target.Validate(); !s.ok()) return s;
  const State& state = *state_;
  const PlanarTarget& target = state.target;
  for (int i : points) {
    if (i < 0 || i >= target.size()) return Status::Error("point " + std::to_string(i) + " is not a target point");
  }
  // The candidate as a view whose points are where the calibrated camera projects them, those
  // inside the image (its one-view problem has the calibration's warp basis: CollectViews).
  CalibrationView candidate;
  candidate.name = "candidate";
  candidate.pixels_px.assign(target.size(), Eigen::Vector2d::Constant(std::numeric_limits<double>::quiet_NaN()));
  const CameraProjection projection(state.camera);
  const double m = state.next.margin_px;
  for (int i = 0; i < target.size(); ++i) {
    if (!points.empty() && std::find(points.begin(), points.end(), i) == points.end()) continue;
    Eigen::Vector2d q;
    const Eigen::Vector3d x = camera_from_target.Apply(Eigen::Vector3d(target.points_mm[i](0), target.points_mm[i](1), 0));
    if (!projection.Project(x, &q)) continue;
    if (q(0) < m - 0.5 || q(1) < m - 0.5 || q(0) > state.camera.width_px - 0.5 - m ||
        q(1) > state.camera.height_px - 0.5 - m) {
      continue;
    }
    candidate.pixels_px[i] = q;
  }
  Problem one = state.frames;  // its configuration; the candidate its one view (no homography: its pose is given)
  one.poses = {PoseParameters(camera_from_target)};
  one.points.assign(1, ViewPoints());
  if (std::string why = UsablePoints(candidate, target, BoardFrameOf(target), &one.points[0]); !why.empty()) {
    return Status::Error("the view " + why);
  }
  ViewJacobian j;
  if (!Linearize(one, 0, &j)) return Status::Error("a point of the view is behind the camera");
  const Eigen::MatrixXd jg = GlobalJacobian(j, state.normal.columns);
  ExtraView extra;
  extra.pose = one.poses[0];
  extra.v_inverse = (j.pose.transpose() * j.pose).inverse();
  if (!extra.v_inverse.allFinite()) return Status::Error("the view's pose is not determined by its points");
  extra.w = jg.transpose() * j.pose;
  const Eigen::MatrixXd schur = state.normal.schur + jg.transpose() * jg - extra.w * extra.v_inverse * extra.w.transpose();
  ViewOutlook outlook = Outlook(state, schur, &extra);
  outlook.n_points = one.points[0].size();
  outlook.camera_from_target = camera_from_target;
  return outlook;
}

StatusOr<ViewOutlook> NextViewPlanner::WithView(const CalibrationView& view) const {
  const PlanarTarget& target = state_->target;
  if (view.status != DetectionStatus::kOk) return Status::Error(view.name + ": " + DetectionStatusName(view.status) + (view.message.empty() ? "" : ": " + view.message));
  if (static_cast<int>(view.pixels_px.size()) != target.size()) {
    return Status::Error(view.name + ": has " + std::to_string(view.pixels_px.size()) + " points, the target " +
                         std::to_string(target.size()));
  }
  PlanarTarget seen;
  seen.type = TargetType::kPoints;
  std::vector<Eigen::Vector2d> pixels;
  std::vector<int> points;
  for (int i = 0; i < target.size(); ++i) {
    const bool used = view.relative_sigma.empty() || (i < static_cast<int>(view.relative_sigma.size()) && view.relative_sigma[i] > 0);
    if (!used || !view.pixels_px[i].allFinite()) continue;
    seen.points_mm.push_back(target.points_mm[i]);
    pixels.push_back(view.pixels_px[i]);
    points.push_back(i);
  }
  StatusOr<PoseEstimate> pose = EstimatePose(state_->camera, seen, pixels, EstimatorOptionsFor(Estimator::kRefined));
  if (!pose.ok()) return pose.status().WithContext(view.name);
  StatusOr<ViewOutlook> outlook = WithPose(pose->camera_from_target, points);
  if (!outlook.ok()) return outlook.status().WithContext(view.name);
  return outlook;
}

}  // namespace p4pcal
