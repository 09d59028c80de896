// SPDX-License-Identifier: Apache-2.0
// The views a calibration starts from: detections in image files, or a corners file made
// elsewhere (corners_file.h). `p4pcal calibrate` and the Python module both read them here.
#pragma once

#include <functional>
#include <string>
#include <vector>

#include "p4pcal/base/error.h"
#include "p4pcal/base/run_control.h"
#include "p4pcal/base/target.h"
#include "p4pcal/calibration/calibrate.h"
#include "p4pcal/vision/detect.h"

namespace p4pcal {

struct CalibrationInput {
  std::vector<CalibrationView> views;  // one per image, in input order
  int width_px = 0, height_px = 0;     // the images' common size
};

// Detects `target` in each file (DetectTargetInFiles: `run`'s threads, progress after each
// image). A failed detection is a view with its status and message and no points. The image size
// is the most common among the images where the target was found; an image with the target in
// another size is an error naming it (one calibration is one camera), one without it keeps its own
// status. An error too when no image could be read, and when a checkerboard is found in none but
// the first image holds one of a corner fewer each way (its squares given for its inner corners:
// the error names the spec to give); Interrupted when `run.cancel` was set.
StatusOr<CalibrationInput> CalibrationViewsFromImages(const std::vector<std::string>& files,
                                                      const PlanarTarget& target, const DetectOptions& detect,
                                                      const RunControl& run = {});

// The views of a corners file (corners_file.h); an image without a detection is a view with
// status "not_found". Errors name the file and the line.
StatusOr<std::vector<CalibrationView>> CalibrationViewsFromCornersFile(const std::string& path,
                                                                       const PlanarTarget& target);

}  // namespace p4pcal
