// Overlays of detections for `detect` and `pose`: each point circled and labelled with its id,
// optionally the reprojection (a cross) and the residual magnified, written whole or not at all.
#pragma once

#include <string>
#include <vector>

#include <Eigen/Core>

#include "p4pcal/base/error.h"

namespace p4pcal::cli {

struct Overlay {
  std::string image;                          // the image drawn on
  std::vector<int> ids;                       // per point
  std::vector<Eigen::Vector2d> points_px;     // detected
  std::vector<Eigen::Vector2d> reprojected;   // empty, or one per point
  double gain = 1.0;                          // residual magnification
  std::string label;                          // the first line of text
};

// Writes DIR/<image stem>_overlay.png.
Status SaveOverlay(const Overlay& overlay, const std::string& dir);

}  // namespace p4pcal::cli
