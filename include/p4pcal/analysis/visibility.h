// SPDX-License-Identifier: Apache-2.0
// Which of a target's points a design's camera sees at a nominal pose: all of them (the seed's
// design: a point outside the image is an error), a listed subset (a board partly occluded or cut
// off by the rig), or whatever the image contains at that pose (a design study of a board larger
// than the field of view). Budgets and simulations use the points seen and say how many.
#pragma once

#include <string>
#include <vector>

#include "p4pcal/base/error.h"
#include "p4pcal/base/target.h"

namespace p4pcal {

struct Intrinsics;
struct Pose;

struct Visibility {
  enum class Mode {
    kAll,      // every target point; one outside the image is an error
    kPoints,   // the listed ids; one of them outside the image is an error
    kInImage,  // the points that image inside the image (less the margin) at each pose
  };
  Mode mode = Mode::kAll;
  std::vector<int> point_ids;  // kPoints: ids (0-based, as detections and corners files number them)
  double margin_px = 0.0;      // kInImage: how far inside the image's edge a point must image

  // "all", "in_image", "in_image:MARGIN_PX" or "points:IDS" (IDS as ParsePointIds reads them).
  // An error quotes the spec.
  static StatusOr<Visibility> Parse(const std::string& spec);
  std::string Spec() const;  // Parse's inverse
  // The ids on `target` (each once), the margin finite and non-negative; the error names the id.
  Status Validate(const PlanarTarget& target) const;
};

// Comma-separated ids and inclusive ranges, "0-11,24,30-35", in any order, each id once.
StatusOr<std::vector<int>> ParsePointIds(const std::string& text);
// The shortest such text of `ids` as given (ranges where consecutive): "0-11,24".
std::string FormatPointIds(const std::vector<int>& ids);

// The points seen and the target made of them, in id order (the target itself when all are seen).
struct VisibleTarget {
  PlanarTarget target;
  std::vector<int> point_ids;
};

// The points of `target` that `visibility` takes at `camera_from_target`. A point is seen when it
// is in front of the camera and images inside the image (OpenCV's pixel convention, centres from
// -0.5 to size - 0.5, narrowed by the margin) where the lens model is one to one (a point beyond
// the radius the distortion folds back at is not seen, wherever its formula puts it). kAll and
// kPoints: an error naming the first point not seen; every mode: an error when the points seen
// cannot determine a pose (fewer than 4, or on one line).
StatusOr<VisibleTarget> VisibleTargetAt(const Visibility& visibility, const Intrinsics& camera,
                                        const PlanarTarget& target, const Pose& camera_from_target);

}  // namespace p4pcal
