// SPDX-License-Identifier: Apache-2.0
// Sampled next views and their local search (next_view.h, SuggestViews).
#include <algorithm>
#include <array>
#include <functional>
#include <limits>
#include <cmath>
#include <random>
#include <string>
#include <utility>
#include <vector>

#include <Eigen/Geometry>

#include "p4pcal/base/attitude.h"
#include "p4pcal/base/io.h"
#include "p4pcal/calibration/next_view.h"

namespace p4pcal {
namespace {

// A candidate pose's six coordinates: where the target's centre appears (px), its distance (mm),
// the tilt of its normal from the line of sight, the tilt's direction and the roll about the
// normal (rad).
using Coordinates = std::array<double, 6>;
enum { kU, kV, kDistance, kTilt, kDirection, kRoll };

struct Search {
  const NextViewPlanner& planner;
  const FeasiblePoses& feasible;
  double min_distance_mm, max_distance_mm;
  Eigen::Vector2d centre_mm;  // of the target's points
  CameraProjection projection;
  mutable int scored = 0;  // outlooks computed
};

bool InImage(const Intrinsics& camera, const Eigen::Vector2d& q, double margin_px) {
  return q(0) >= margin_px - 0.5 && q(1) >= margin_px - 0.5 && q(0) <= camera.width_px - 0.5 - margin_px &&
         q(1) <= camera.height_px - 0.5 - margin_px;
}

// The pose of `x`; false when its centre's pixel has no bearing.
bool PoseOf(const Search& search, const Coordinates& x, Pose* pose) {
  StatusOr<Eigen::Vector3d> bearing = search.projection.Bearing(Eigen::Vector2d(x[kU], x[kV]));
  if (!bearing.ok()) return false;
  const Eigen::Vector3d b = bearing->normalized();
  const Eigen::Matrix3d align = Eigen::Quaterniond::FromTwoVectors(Eigen::Vector3d::UnitZ(), b).toRotationMatrix();
  const Eigen::Vector3d axis(std::cos(x[kDirection]), std::sin(x[kDirection]), 0.0);
  const Eigen::Matrix3d rotation = align * Eigen::AngleAxisd(x[kTilt], axis).toRotationMatrix() *
                                   Eigen::AngleAxisd(x[kRoll], Eigen::Vector3d::UnitZ()).toRotationMatrix();
  pose->rotation = rotation;
  pose->translation_mm = x[kDistance] * b - rotation * Eigen::Vector3d(search.centre_mm(0), search.centre_mm(1), 0.0);
  return true;
}

// The outlook of `x` when it is feasible: within the ranges, and the target inside the image as
// FeasiblePoses asks.
bool Score(const Search& search, const Coordinates& x, SuggestedView* out) {
  const FeasiblePoses& f = search.feasible;
  if (x[kDistance] < search.min_distance_mm || x[kDistance] > search.max_distance_mm || x[kTilt] < 0 ||
      x[kTilt] > RadFromDeg(f.max_tilt_deg)) {
    return false;
  }
  Pose pose;
  if (!PoseOf(search, x, &pose)) return false;
  const PlanarTarget& target = search.planner.target();
  const Intrinsics& camera = search.planner.camera();
  const double margin_px = f.margin_fraction * std::min(camera.width_px, camera.height_px);
  int inside = 0;
  for (const Eigen::Vector2d& p : target.points_mm) {
    Eigen::Vector2d q;
    if (search.projection.Project(pose.Apply(Eigen::Vector3d(p(0), p(1), 0.0)), &q) && InImage(camera, q, margin_px)) {
      ++inside;
    }
  }
  if (f.whole_target || !target.coded() ? inside < target.size() : 2 * inside < target.size()) return false;
  ++search.scored;
  StatusOr<ViewOutlook> outlook = search.planner.WithPose(pose);
  if (!outlook.ok()) return false;
  out->camera_from_target = pose;
  out->distance_mm = x[kDistance];
  out->tilt_deg = DegFromRad(x[kTilt]);
  out->centre_px = Eigen::Vector2d(x[kU], x[kV]);
  out->outlook = std::move(*outlook);
  return true;
}

// Coordinate search from `x`: a step along each coordinate either way is taken when it lowers the
// objective; after a pass with none taken every step is halved. At most `feasible.steps` scores.
void Refine(const Search& search, Coordinates* x, SuggestedView* best) {
  const Intrinsics& camera = search.planner.camera();
  Coordinates step = {camera.width_px / 8.0, camera.height_px / 8.0, (search.max_distance_mm - search.min_distance_mm) / 8,
                      RadFromDeg(search.feasible.max_tilt_deg) / 4, RadFromDeg(30.0), RadFromDeg(30.0)};
  int scored = 0;
  while (scored < search.feasible.steps) {
    bool moved = false;
    for (int i = 0; i < 6 && scored < search.feasible.steps; ++i) {
      for (double sign : {1.0, -1.0}) {
        Coordinates y = *x;
        y[i] += sign * step[i];
        SuggestedView candidate;
        ++scored;
        if (Score(search, y, &candidate) && candidate.outlook.objective < best->outlook.objective) {
          *x = y;
          *best = std::move(candidate);
          moved = true;
          break;
        }
      }
    }
    if (!moved) {
      for (double& s : step) s /= 2;
    }
  }
}

// The largest distance between two outlines' corners, the second's corners in their best cyclic order.
double OutlineDistancePx(const std::vector<Eigen::Vector2d>& a, const std::vector<Eigen::Vector2d>& b) {
  if (a.size() != 5 || b.size() != 5) return std::numeric_limits<double>::infinity();
  double best = std::numeric_limits<double>::infinity();
  for (int shift = 0; shift < 4; ++shift) {
    for (int direction : {1, -1}) {
      double worst = 0;
      for (int i = 0; i < 4; ++i) worst = std::max(worst, (a[i] - b[((direction * i + shift) % 4 + 4) % 4]).norm());
      best = std::min(best, worst);
    }
  }
  return best;
}

// The distance range: the options' bounds, or (0) 0.8 x the nearest and 1.25 x the farthest view's distance.
Status ResolveDistanceRange(const NextViewPlanner& planner, Search* search) {
  std::vector<double> distances;
  for (const Pose& pose : planner.view_poses()) {
    distances.push_back(pose.Apply(Eigen::Vector3d(search->centre_mm(0), search->centre_mm(1), 0.0)).norm());
  }
  const auto [nearest, farthest] = std::minmax_element(distances.begin(), distances.end());
  if (search->min_distance_mm == 0) search->min_distance_mm = 0.8 * *nearest;
  if (search->max_distance_mm == 0) search->max_distance_mm = std::max(search->min_distance_mm, 1.25 * *farthest);
  if (search->min_distance_mm > search->max_distance_mm) {
    return Status::Error("distance range: the nearest, " + FormatNumber(search->min_distance_mm, 4) +
                         " mm (" + OptionFlag(FeasiblePosesFields(), "min_distance_mm") + ", or 0.8 x the nearest view's), exceeds the farthest, " +
                         FormatNumber(search->max_distance_mm, 4) + " mm");
  }
  return Status::Ok();
}

}  // namespace

namespace {

std::vector<OptionField<FeasiblePoses>> MakeFeasiblePosesFields() {
  using F = FeasiblePoses;
  constexpr double kInf = std::numeric_limits<double>::infinity();
  return {
      NumberField<F>("min_distance_mm", &F::min_distance_mm, 0, kInf, "",
                     "a finite distance >= 0 mm (0: 0.8 x the nearest view's)",
                     "nearest distance of the target's centre, mm (0: 0.8 x the nearest view's)"),
      NumberField<F>("max_distance_mm", &F::max_distance_mm, 0, kInf, "",
                     "a finite distance >= 0 mm (0: 1.25 x the farthest view's)",
                     "farthest distance of the target's centre, mm (0: 1.25 x the farthest view's)"),
      NumberField<F>("max_tilt_deg", &F::max_tilt_deg, 0, std::nextafter(90.0, 0.0), "",
                     "a tilt of 0 to less than 90 deg", "largest tilt of the target from facing the camera, deg"),
      BoolField<F>("whole_target", &F::whole_target,
                   "every point of a coded target (ChArUco, AprilGrid) inside the image (default: half of them; "
                   "other targets always whole)"),
      NumberField<F>("margin_fraction", &F::margin_fraction, 0, std::nextafter(0.5, 0.0), "",
                     "a share of 0 to less than 0.5",
                     "a point is inside when at least this share of the image's smaller side from its edge")
          .WithPlaceholder("SHARE"),
      IntField<F>("samples", &F::samples, 1, 10000000, "1 to 10^7 poses",
                  "random feasible poses scored before the best are refined by local search"),
      IntField<F>("refined", &F::refined, 0, 10000000, "0 to 10^7 poses",
                  "the best sampled poses (at most all) refined by local search"),
      IntField<F>("steps", &F::steps, 0, 100000, "0 to 100000 evaluations", "local-search evaluations per refined pose"),
      IntField<F>("seed", &F::seed, 0, std::numeric_limits<int>::max(), "a seed >= 0",
                  "random seed of the sampled poses"),
  };
}

}  // namespace

const std::vector<OptionField<FeasiblePoses>>& FeasiblePosesFields() {
  static const std::vector<OptionField<FeasiblePoses>> fields = MakeFeasiblePosesFields();
  return fields;
}

Status FeasiblePoses::Validate() const {
  if (Status s = CheckFields(FeasiblePosesFields(), *this); !s.ok()) return s;
  if (max_distance_mm > 0 && max_distance_mm < min_distance_mm) {
    return FieldError("max_distance_mm", "a distance >= min_distance_mm or 0", FormatNumber(max_distance_mm, 6));
  }
  return Status::Ok();
}

StatusOr<ViewSuggestions> SuggestViews(const NextViewPlanner& planner, const FeasiblePoses& feasible, int count,
                                       const RunControl& run) {
  if (Status s = feasible.Validate(); !s.ok()) return s;
  if (count < 1) return Status::Error("count: at least 1");
  const Intrinsics& camera = planner.camera();
  const PlanarTarget& target = planner.target();
  Search search{planner, feasible, feasible.min_distance_mm, feasible.max_distance_mm, Eigen::Vector2d::Zero(),
                CameraProjection(camera)};
  for (const Eigen::Vector2d& p : target.points_mm) search.centre_mm += p / target.size();
  if (Status s = ResolveDistanceRange(planner, &search); !s.ok()) return s;
  std::mt19937 random(static_cast<unsigned>(feasible.seed));
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  const double cos_max = std::cos(RadFromDeg(feasible.max_tilt_deg));
  std::vector<std::pair<Coordinates, SuggestedView>> sampled;
  const long long total = static_cast<long long>(feasible.samples) + std::min(feasible.refined, feasible.samples);
  for (int i = 0; i < feasible.samples; ++i) {
    const Coordinates x = {unit(random) * camera.width_px - 0.5, unit(random) * camera.height_px - 0.5,
                           search.min_distance_mm + unit(random) * (search.max_distance_mm - search.min_distance_mm),
                           std::acos(1 - unit(random) * (1 - cos_max)), unit(random) * 2 * kPi, unit(random) * 2 * kPi};
    SuggestedView view;
    if (Score(search, x, &view)) sampled.emplace_back(x, std::move(view));
    run.Report(i + 1, total);
    if (run.cancelled()) return Status::Interrupted("next-view: interrupted");
  }
  if (sampled.empty()) {
    return Status::Error("none of " + std::to_string(feasible.samples) +
                         " sampled poses is feasible (the target inside the image at the distances and tilts allowed)");
  }
  auto better = [](const auto& a, const auto& b) { return a.second.outlook.objective < b.second.outlook.objective; };
  std::sort(sampled.begin(), sampled.end(), better);
  for (int i = 0; i < std::min<int>(feasible.refined, sampled.size()); ++i) {
    Refine(search, &sampled[i].first, &sampled[i].second);
    run.Report(feasible.samples + i + 1, total);
    if (run.cancelled()) return Status::Interrupted("next-view: interrupted");
  }
  std::sort(sampled.begin(), sampled.end(), better);
  ViewSuggestions result;
  result.sampled = feasible.samples;
  result.feasible = static_cast<int>(sampled.size());
  std::vector<SuggestedView>& chosen = result.views;
  std::vector<std::vector<Eigen::Vector2d>> outlines;
  const double near_px = 0.05 * std::hypot(camera.width_px, camera.height_px);
  for (auto& [x, view] : sampled) {
    if (static_cast<int>(chosen.size()) == count) break;
    std::vector<Eigen::Vector2d> outline = TargetOutlinePx(camera, target, view.camera_from_target, 1);
    bool near = false;
    for (const auto& other : outlines) near = near || OutlineDistancePx(outline, other) < near_px;
    if (near) continue;
    outlines.push_back(std::move(outline));
    chosen.push_back(std::move(view));
  }
  result.scored = search.scored;
  return result;
}

void TargetGeometry(const PlanarTarget& target, const Pose& camera_from_target, double* distance_mm, double* tilt_deg) {
  Eigen::Vector2d centre = Eigen::Vector2d::Zero();
  for (const Eigen::Vector2d& p : target.points_mm) centre += p / std::max<double>(1, target.size());
  const Eigen::Vector3d c = camera_from_target.Apply(Eigen::Vector3d(centre(0), centre(1), 0.0));
  const Eigen::Vector3d normal = camera_from_target.rotation.col(2);
  *distance_mm = c.norm();
  *tilt_deg = DegFromRad(std::acos(std::min(1.0, std::abs(normal.dot(c.normalized())))));
}

std::vector<Eigen::Vector2d> TargetOutlinePx(const Intrinsics& camera, const PlanarTarget& target,
                                             const Pose& camera_from_target, int per_edge) {
  if (target.points_mm.empty() || per_edge < 1) return {};
  Eigen::Vector2d lo = target.points_mm[0], hi = target.points_mm[0];
  for (const Eigen::Vector2d& p : target.points_mm) lo = lo.cwiseMin(p), hi = hi.cwiseMax(p);
  const Eigen::Vector2d corners[5] = {lo, {hi(0), lo(1)}, hi, {lo(0), hi(1)}, lo};
  const CameraProjection projection(camera);
  std::vector<Eigen::Vector2d> outline;
  for (int edge = 0; edge < 4; ++edge) {
    for (int i = 0; i < per_edge + (edge == 3 ? 1 : 0); ++i) {
      const Eigen::Vector2d p = corners[edge] + (corners[edge + 1] - corners[edge]) * i / per_edge;
      Eigen::Vector2d q;
      if (projection.Project(camera_from_target.Apply(Eigen::Vector3d(p(0), p(1), 0.0)), &q)) outline.push_back(q);
    }
  }
  return outline;
}

}  // namespace p4pcal
