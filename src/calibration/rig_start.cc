// SPDX-License-Identifier: Apache-2.0
// A rig's start (rig.h): each camera's pose from the views of the frames it shares, and one
// labelling of each frame's points. A target that maps onto itself under a half turn in its plane
// with point k becoming point N-1-k (a checkerboard's or circle grid's corners, row-major) may be
// labelled either way round by a detector, and two cameras may see one frame labelled differently:
// each camera pair's relative pose is taken from the labelling most frames agree on, and every view
// is then relabelled, where needed, to its frame's.
#include "calibration/rig_internal.h"

#include <algorithm>
#include <cmath>
#include <map>
#include <queue>
#include <string>
#include <vector>

#include <Eigen/Geometry>

#include "p4pcal/base/attitude.h"
#include "base/statistics.h"

namespace p4pcal::internal {
namespace {

using PoseVector = std::array<double, kPose>;

PoseVector Inverse(const PoseVector& a_from_b) {
  const Eigen::Matrix3d r = RotationFromRvec(Eigen::Vector3d(a_from_b[0], a_from_b[1], a_from_b[2]));
  const Eigen::Vector3d t = -r.transpose() * Eigen::Vector3d(a_from_b[3], a_from_b[4], a_from_b[5]);
  return {-a_from_b[0], -a_from_b[1], -a_from_b[2], t(0), t(1), t(2)};
}

// The half turn about the target's normal through `centre`, as a target_from_target pose.
PoseVector HalfTurn(const Eigen::Vector2d& centre) { return {0, 0, M_PI, 2 * centre(0), 2 * centre(1), 0}; }

// The centre about which the target is half-turn symmetric with point k -> N-1-k, if it is.
bool HalfTurnCentre(const PlanarTarget& target, Eigen::Vector2d* centre) {
  const int n = target.size();
  if (n < 2) return false;
  *centre = 0.5 * (target.points_mm.front() + target.points_mm.back());
  double scale = 0;
  for (const Eigen::Vector2d& p : target.points_mm) scale = std::max(scale, (p - *centre).norm());
  for (int k = 0; k < n; ++k) {
    if ((target.points_mm[n - 1 - k] - (2 * *centre - target.points_mm[k])).norm() > 1e-9 * scale) return false;
  }
  return true;
}

// How far two poses are apart: the rotation between them (rad) and the translations' distance
// relative to the first's length (1 mm at least).
bool Near(const PoseVector& a, const PoseVector& b) {
  const Eigen::Vector3d ra(a[0], a[1], a[2]), rb(b[0], b[1], b[2]);
  const double angle = Eigen::AngleAxisd(RotationFromRvec(ra).transpose() * RotationFromRvec(rb)).angle();
  const double distance = (Eigen::Vector3d(a[3], a[4], a[5]) - Eigen::Vector3d(b[3], b[4], b[5])).norm();
  return angle < 3 * M_PI / 180 && distance < 0.1 * std::max(1.0, Eigen::Vector3d(a[3], a[4], a[5]).norm());
}

// c_from_p from the frames both saw: each frame's estimate under both labellings of c's view (one
// when the target has no half turn); the estimate that most frames have one near, then per
// component the median of each frame's nearer one.
PoseVector RelativePose(const std::map<int, PoseVector>& c_seen, const std::map<int, PoseVector>& p_seen,
                            const PoseVector* half_turn) {
  std::vector<std::vector<PoseVector>> per_frame;
  for (const auto& [frame, c_from_target] : c_seen) {
    auto at = p_seen.find(frame);
    if (at == p_seen.end()) continue;
    std::vector<PoseVector> both = {ComposePoses(c_from_target, Inverse(at->second))};
    if (half_turn != nullptr) both.push_back(ComposePoses(ComposePoses(c_from_target, *half_turn), Inverse(at->second)));
    per_frame.push_back(both);
  }
  PoseVector best = per_frame[0][0];
  size_t best_support = 0;
  for (const auto& frame : per_frame) {
    for (const PoseVector& candidate : frame) {
      size_t support = 0;
      for (const auto& other : per_frame) {
        support += std::any_of(other.begin(), other.end(), [&](const PoseVector& x) { return Near(candidate, x); }) ? 1 : 0;
      }
      if (support > best_support) best = candidate, best_support = support;
    }
  }
  std::array<std::vector<double>, kPose> components;
  for (const auto& frame : per_frame) {
    const PoseVector& nearer = frame.size() > 1 && Near(best, frame[1]) && !Near(best, frame[0]) ? frame[1] : frame[0];
    for (int i = 0; i < kPose; ++i) components[i].push_back(nearer[i]);
  }
  PoseVector out{};
  for (int i = 0; i < kPose; ++i) out[i] = Median(components[i]);
  return out;
}

// Camera c's view v relabelled by the half turn: point k observed is point N-1-k.
void Relabel(const PlanarTarget& target, const PoseVector& half_turn, Problem* camera, size_t v) {
  ViewPoints& p = camera->points[v];
  for (int i = 0; i < p.size(); ++i) {
    p.index[i] = target.size() - 1 - p.index[i];
    p.xy_mm[i] = target.points_mm[p.index[i]];  // the warp basis is even in x and y: unchanged
  }
  camera->poses[v] = ComposePoses(camera->poses[v], half_turn);
}

}  // namespace

Status StartRig(const std::vector<RigCamera>& cameras, const PlanarTarget& target, const Eigen::MatrixXi& shared,
                RigProblem* rig) {
  const size_t n = cameras.size();
  Eigen::Vector2d centre;
  const bool symmetric = HalfTurnCentre(target, &centre);
  const PoseVector half_turn = HalfTurn(symmetric ? centre : Eigen::Vector2d::Zero());
  // Per camera: frame -> its view's pose (camera_from_target).
  std::vector<std::map<int, PoseVector>> seen(n);
  for (size_t c = 0; c < n; ++c) {
    for (size_t v = 0; v < rig->cameras[c].poses.size(); ++v) seen[c][rig->frame_of_view[c][v]] = rig->cameras[c].poses[v];
  }
  rig->camera_from_reference.assign(n, PoseVector{});
  std::vector<bool> reached(n, false);
  reached[0] = true;
  std::queue<size_t> next;
  next.push(0);
  while (!next.empty()) {
    const size_t p = next.front();
    next.pop();
    for (size_t c = 0; c < n; ++c) {
      if (reached[c] || shared(p, c) == 0) continue;
      const PoseVector c_from_p = RelativePose(seen[c], seen[p], symmetric ? &half_turn : nullptr);
      rig->camera_from_reference[c] = ComposePoses(c_from_p, rig->camera_from_reference[p]);
      reached[c] = true;
      next.push(c);
    }
  }
  for (size_t c = 0; c < n; ++c) {
    if (!reached[c]) {
      return Status::Undetermined("camera " + cameras[c].name + " shares no frame with " + cameras[0].name +
                                  " or a camera that does: its pose in the rig is undetermined");
    }
  }
  // Each frame's target pose and labelling from the first camera that saw it; the other cameras'
  // views of it relabelled where the half turn puts their pose nearer the frame's.
  std::vector<bool> started(rig->reference_from_target.size(), false);
  for (size_t c = 0; c < n; ++c) {
    for (size_t v = 0; v < rig->cameras[c].poses.size(); ++v) {
      const int frame = rig->frame_of_view[c][v];
      const PoseVector& c_from_target = rig->cameras[c].poses[v];
      if (!started[frame]) {
        rig->reference_from_target[frame] = ComposePoses(Inverse(rig->camera_from_reference[c]), c_from_target);
        started[frame] = true;
        continue;
      }
      const PoseVector predicted = ComposePoses(rig->camera_from_reference[c], rig->reference_from_target[frame]);
      if (symmetric && !Near(predicted, c_from_target) && Near(predicted, ComposePoses(c_from_target, half_turn))) {
        Relabel(target, half_turn, &rig->cameras[c], v);
      }
    }
  }
  return Status::Ok();
}

}  // namespace p4pcal::internal
