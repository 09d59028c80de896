// SPDX-License-Identifier: Apache-2.0
// The ranking of `p4pcal next-view` as CSV (one row per candidate, best first, for a spreadsheet or
// pandas), YAML (for a capture script) and SVG (where the target should appear in the image).
#pragma once

#include <string>
#include <vector>

#include <Eigen/Core>

#include "p4pcal/base/camera.h"
#include "p4pcal/base/pose.h"
#include "p4pcal/calibration/next_view.h"

namespace p4pcal {

// One candidate: a sampled pose ("sampled") or a listed view (its image name).
struct RankedView {
  std::string image;
  Pose camera_from_target;
  double distance_mm = 0.0, tilt_deg = 0.0;  // of the target's centre from the camera, and of its normal
  ViewOutlook outlook;
  std::vector<Eigen::Vector2d> outline_px;  // TargetOutlinePx
};

struct NextViewReport {
  NextViewOptions options;
  std::vector<int> parameters;  // the free intrinsics (their sigma columns), camera.h indices
  Intrinsics camera;
  double range_mm = 0.0;        // of the projection uncertainty
  int views = 0;                // the calibration's views used
  ViewOutlook current;
  bool met = false;             // the stop rule (calibrate's verdict for the projection objectives)
  std::string requirement;      // e.g. "--max-uncertainty 0.5 px"; empty: none
  std::vector<RankedView> ranked;                         // best first
  std::vector<std::vector<Eigen::Vector2d>> view_outlines;  // the views so far
  std::string background_image;  // the href drawn under the picture (a path or a data: URI); empty: none
};

// rank,image,expected_objective,unit,gain_percent,met,n_points,distance_mm,tilt_deg,azimuth_deg,
// pitch_deg,roll_deg,tx_mm,ty_mm,tz_mm, then sigma_<parameter> (its unit: _px or none) per free
// parameter, and sigma_<quantity>_deg|_mm for the pose objective.
std::string NextViewCsv(const NextViewReport& report);
std::string NextViewYaml(const NextViewReport& report);
// The image frame with the views so far (grey) and the candidates' outlines (the best bold),
// numbered by rank; over `background_image` when set.
std::string NextViewSvg(const NextViewReport& report);

}  // namespace p4pcal
