// SPDX-License-Identifier: Apache-2.0
// Private to formats/: the help of the columns that key a budget's and a simulation's rows (one
// estimator, attitude, quantity and source), the first seven of both CSVs.
#pragma once

#include <vector>

namespace p4pcal::internal {

inline std::vector<const char*> AttitudeRowKeyHelp() {
  return {"paper, closed_form or refined",
          "the target points the pose sees",
          "the nominal attitude's azimuth, deg",
          "its pitch, deg",
          "its roll, deg",
          "azimuth, pitch, roll (deg) or tx, ty, tz (mm)",
          "the error source: image_noise, distortion, principal_point, focal_length, target_points or total"};
}

}  // namespace p4pcal::internal
