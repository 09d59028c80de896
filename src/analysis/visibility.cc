// SPDX-License-Identifier: Apache-2.0
#include "p4pcal/analysis/visibility.h"

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <string>
#include <vector>

#include "p4pcal/base/camera.h"
#include "p4pcal/base/io.h"
#include "p4pcal/base/pose.h"

namespace p4pcal {
namespace {

// A whole non-negative id, at most kMaxTargetPoints (no target has more points).
bool ParseId(const std::string& text, int* id) {
  if (text.empty() || text.find_first_not_of("0123456789") != std::string::npos) return false;
  errno = 0;
  const long value = std::strtol(text.c_str(), nullptr, 10);
  if (errno != 0 || value >= kMaxTargetPoints) return false;
  *id = static_cast<int>(value);
  return true;
}

std::vector<std::string> Split(const std::string& text, char separator) {
  std::vector<std::string> fields;
  size_t start = 0;
  for (size_t comma; (comma = text.find(separator, start)) != std::string::npos; start = comma + 1) {
    fields.push_back(text.substr(start, comma - start));
  }
  fields.push_back(text.substr(start));
  return fields;
}

// Where `point` images, if it is seen: in front of the camera, inside the image less `margin_px`,
// and where the lens model is one to one (undistorting the pixel gives the point back: beyond the
// radius where the distortion folds over, the model's pixel is not where the lens puts the point).
bool Seen(const Intrinsics& camera, const Pose& camera_from_target, const Eigen::Vector2d& point_mm,
          double margin_px) {
  const Eigen::Vector3d x = camera_from_target.Apply(Eigen::Vector3d(point_mm(0), point_mm(1), 0.0));
  Eigen::Vector2d p;
  if (!PixelFromCamera(camera, x, &p)) return false;  // behind, or outside a fisheye's field
  const double lo = -0.5 + margin_px;
  if (!(p(0) >= lo && p(1) >= lo && p(0) <= camera.width_px - 0.5 - margin_px &&
        p(1) <= camera.height_px - 0.5 - margin_px)) {
    return false;
  }
  if (camera.lens != LensModel::kBrownConrady) return true;  // one to one within the field
  const Eigen::Vector2d k = x.head<2>() / x(2);
  if (camera.distortion.IsZero()) return true;
  StatusOr<Eigen::Vector2d> back = NormalizedFromPixel(camera, p);
  // 1e-9 in k is 1e-5 px at a focal length of 1e4 px, far above the undistortion's 1e-14.
  return back.ok() && (*back - k).norm() <= 1e-9 * (1.0 + k.norm());
}

std::string ImageName(const Intrinsics& camera) {
  return std::to_string(camera.width_px) + "x" + std::to_string(camera.height_px) + " image";
}

// Why target point `id` is not seen, for an error that names it.
std::string NotSeen(const Intrinsics& camera, const Pose& camera_from_target, const PlanarTarget& target, int id) {
  const Eigen::Vector2d& xy = target.points_mm[id];
  const Eigen::Vector3d x = camera_from_target.Apply(Eigen::Vector3d(xy(0), xy(1), 0.0));
  std::string where = camera.lens == LensModel::kBrownConrady ? "is behind the camera" : "is outside the lens's field";
  if (Eigen::Vector2d p; PixelFromCamera(camera, x, &p)) {
    where = "images at (" + FormatNumber(p(0), 6) + ", " + FormatNumber(p(1), 6) + ") px, outside the " +
            ImageName(camera) + " or beyond the lens model's range";
  }
  return "target point " + std::to_string(id + 1) + " (id " + std::to_string(id) + ") " + where +
         " (visibility in_image takes only the points seen)";
}

}  // namespace

StatusOr<std::vector<int>> ParsePointIds(const std::string& text) {
  std::vector<int> ids;
  for (const std::string& field : Split(text, ',')) {
    const std::vector<std::string> ends = Split(field, '-');
    int first = 0, last = 0;
    if (ends.size() > 2 || !ParseId(ends.front(), &first) || !ParseId(ends.back(), &last) || last < first) {
      return Status::Error("'" + field + "' is not a point id or a range FIRST-LAST of ids (0-based, as in '0-11,24')");
    }
    // Bounded as it grows: "0-9999" a thousand times is not ten million ids.
    if (static_cast<long long>(ids.size()) + (last - first + 1) > kMaxTargetPoints) {
      return Status::Error("more than " + std::to_string(kMaxTargetPoints) + " point ids, the most a target has");
    }
    for (int id = first; id <= last; ++id) ids.push_back(id);
  }
  return ids;
}

std::string FormatPointIds(const std::vector<int>& ids) {
  std::string text;
  for (size_t i = 0; i < ids.size();) {
    size_t j = i;
    while (j + 1 < ids.size() && ids[j + 1] == ids[j] + 1) ++j;
    if (!text.empty()) text += ',';
    text += std::to_string(ids[i]);
    if (j > i) text += '-' + std::to_string(ids[j]);
    i = j + 1;
  }
  return text;
}

StatusOr<Visibility> Visibility::Parse(const std::string& spec) {
  const size_t colon = spec.find(':');
  const std::string mode = spec.substr(0, colon);
  const std::string argument = colon == std::string::npos ? "" : spec.substr(colon + 1);
  Visibility v;
  if (mode == "all" && colon == std::string::npos) return v;
  if (mode == "in_image") {
    v.mode = Mode::kInImage;
    if (colon == std::string::npos) return v;
    char* end = nullptr;
    v.margin_px = std::strtod(argument.c_str(), &end);
    if (!argument.empty() && *end == '\0' && std::isfinite(v.margin_px) && v.margin_px >= 0) return v;
    return Status::Error("'" + spec + "': the margin must be a non-negative number of px");
  }
  if (mode == "points" && colon != std::string::npos) {
    v.mode = Mode::kPoints;
    StatusOr<std::vector<int>> ids = ParsePointIds(argument);
    if (!ids.ok()) return ids.status().WithContext("'" + spec + "'");
    v.point_ids = std::move(*ids);
    return v;
  }
  return Status::Error("'" + spec + "': expected all, in_image, in_image:MARGIN_PX or points:IDS");
}

std::string Visibility::Spec() const {
  switch (mode) {
    case Mode::kAll: return "all";
    case Mode::kInImage: return margin_px > 0 ? "in_image:" + FormatNumber(margin_px) : "in_image";
    case Mode::kPoints: return "points:" + FormatPointIds(point_ids);
  }
  return "all";
}

Status Visibility::Validate(const PlanarTarget& target) const {
  if (!std::isfinite(margin_px) || margin_px < 0) {
    return Status::Error("the margin must be a non-negative number of px");
  }
  return mode == Mode::kPoints ? SubTarget(target, point_ids).status() : Status::Ok();
}

StatusOr<VisibleTarget> VisibleTargetAt(const Visibility& visibility, const Intrinsics& camera,
                                        const PlanarTarget& target, const Pose& camera_from_target) {
  if (Status s = visibility.Validate(target); !s.ok()) return s.WithContext("visibility");
  if (Status s = camera.Validate(); !s.ok()) return s.WithContext("camera");
  if (Status s = camera_from_target.Validate(); !s.ok()) return s.WithContext("pose");
  std::vector<int> candidates = visibility.point_ids;
  std::sort(candidates.begin(), candidates.end());
  if (visibility.mode != Visibility::Mode::kPoints) {
    candidates.resize(target.points_mm.size());
    for (int i = 0; i < target.size(); ++i) candidates[i] = i;
  }
  VisibleTarget visible;
  for (int id : candidates) {
    if (Seen(camera, camera_from_target, target.points_mm[id], visibility.margin_px)) {
      visible.point_ids.push_back(id);
    } else if (visibility.mode != Visibility::Mode::kInImage) {
      return Status::Error(NotSeen(camera, camera_from_target, target, id));
    }
  }
  if (visible.point_ids.size() == target.points_mm.size()) {
    visible.target = target;  // its geometry is its own, checked where it is used
    return visible;
  }
  StatusOr<PlanarTarget> sub = SubTarget(target, visible.point_ids);
  if (!sub.ok()) return sub.status();
  visible.target = std::move(*sub);
  if (Status s = CheckTargetGeometry(visible.target); !s.ok()) {
    return Status::Error(std::to_string(visible.point_ids.size()) + " of " + std::to_string(target.size()) +
                         " target points are seen in the " + ImageName(camera) + " (visibility " + visibility.Spec() +
                         "): they cannot determine a pose (" + s.message() + ")");
  }
  return visible;
}

}  // namespace p4pcal
