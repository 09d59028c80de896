// SPDX-License-Identifier: Apache-2.0
// Overlays of detections for `detect` and `pose`: each point circled and labelled with its id,
// optionally the reprojection (a cross) and the residual magnified, written whole or not at all.
#pragma once

#include <string>
#include <vector>

#include <Eigen/Core>

#include "p4pcal/base/error.h"
#include "p4pcal/base/io.h"

namespace p4pcal::cli {

struct Overlay {
  std::string image;                          // the image drawn on
  std::vector<int> ids;                       // per point
  std::vector<Eigen::Vector2d> points_px;     // detected
  std::vector<Eigen::Vector2d> reprojected;   // empty, or one per point
  double gain = 1.0;                          // residual magnification
  std::string label;                          // the first line of text
};

// Each image's overlay path in `dir`: <stem>_overlay.png; where two images of the batch share a
// stem (y.png and y.jpg), <name with '.' as '_'>_overlay.png; where they share that too (a/x.jpg
// and b/x.jpg), with _<1-based index in the batch> before _overlay. The caller checks them against
// its inputs and other outputs (CheckOutputFiles) before any work.
std::vector<std::string> OverlayPaths(const std::vector<std::string>& images, const std::string& dir);
// The batch's overlays as outputs for CheckOutputFiles, named by `flag`.
std::vector<NamedFile> OverlayOutputs(const std::vector<std::string>& images, const std::string& dir,
                                      const std::string& flag);

// Writes the overlay to `path` (OverlayPaths).
Status SaveOverlay(const Overlay& overlay, const std::string& path);

}  // namespace p4pcal::cli
