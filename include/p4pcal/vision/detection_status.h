// SPDX-License-Identifier: Apache-2.0
// What became of a detection: found, or why not. Its own header so that a calibration's views
// (calibration.h) carry it without the detectors' (OpenCV's) headers.
#pragma once

#include <string>

#include "p4pcal/base/error.h"

namespace p4pcal {

enum class DetectionStatus {
  kOk,
  kNotFound,       // the target is not in the image
  kUnreadable,     // not an image, corrupt, empty
  kTooFewPoints,   // fewer points found than the target has
  kSizeMismatch,   // the image size differs from the camera file's
  kUnsupported,    // no detector for this target type yet
  kFailed,         // decoding or detection could not finish (out of memory); the message says why
  kDuplicateIds,   // a coded target's marker seen twice (two copies of the board): no points taken
};
const char* DetectionStatusName(DetectionStatus status);  // ok, not_found, unreadable, ...
StatusOr<DetectionStatus> ParseDetectionStatus(const std::string& name);

}  // namespace p4pcal
