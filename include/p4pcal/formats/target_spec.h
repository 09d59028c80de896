// SPDX-License-Identifier: Apache-2.0
// Targets as users name them: spec strings on the command line and target YAML files.
#pragma once

#include <string>

#include "p4pcal/base/error.h"
#include "p4pcal/base/target.h"

namespace p4pcal {

// A target from a spec string, as the tools take it:
//   checkerboard:COLSxROWS:PITCH_MM   inner corners, e.g. checkerboard:9x6:25
//   circles:COLSxROWS:PITCH_MM        symmetric circle grid
//   acircles:COLSxROWS:PITCH_MM       asymmetric circle grid, OpenCV's convention
//   square:SIDE_MM[:MARKER_DIAMETER_MM]  the seed's 4-marker square
//   charuco:COLSxROWS:SQUARE_MM:MARKER_MM:DICT[:legacy]  ChArUco, squares across and down,
//                                     e.g. charuco:5x7:40:20:DICT_6X6_250 (coded_target.h)
//   aprilgrid:COLSxROWS:TAG_MM:SPACING_RATIO  Kalibr's AprilGrid, tags across and down
// or the path of a YAML file: p4pcal's `target:` map (docs/config.md), or Kalibr's target file
// (target_type: aprilgrid | checkerboard | circlegrid, lengths in metres). Grids from spec
// strings are not centred: point 1 is the origin, as OpenCV's samples place it; coded targets
// are in OpenCV's (ChArUco) and Kalibr's (AprilGrid) frames.
StatusOr<PlanarTarget> ParseTargetSpec(const std::string& spec);

// Whether ParseTargetSpec reads `spec` as a file's path (it starts with none of the kinds above).
bool NamesTargetFile(const std::string& spec);
// A target file's text, as ParseTargetSpec reads the file; `source` names it in errors. What a
// caller that keeps the file's contents (Python's pickled Target) parses again.
StatusOr<PlanarTarget> ParseTargetFile(const std::string& text, const std::string& source);

}  // namespace p4pcal
