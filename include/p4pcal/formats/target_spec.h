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
// or the path of a YAML file with a `target:` map (docs/config.md). Grids from spec strings are
// not centred: point 1 is the origin, as OpenCV's samples place it.
StatusOr<PlanarTarget> ParseTargetSpec(const std::string& spec);

}  // namespace p4pcal
