// Camera files users already have, read and written:
//  - OpenCV FileStorage YAML (`%YAML:1.0`, `camera_matrix` and `distortion_coefficients` as
//    `!!opencv-matrix`, `image_width`, `image_height`), as OpenCV's calibration sample writes;
//  - ROS `camera_info` YAML (camera_calibration_parsers: `image_width`, `image_height`,
//    `camera_matrix: {rows, cols, data}`, `distortion_model: plumb_bob`,
//    `distortion_coefficients: {rows, cols, data}`);
//  - p4pcal's own YAML: a `camera:` map with the keys of docs/config.md.
// Written as OpenCV FileStorage YAML. Distortion beyond OpenCV's first five coefficients
// (rational, thin prism, tilt) is an error unless those extra coefficients are zero.
#pragma once

#include <string>

#include "p4pcal/camera.h"
#include "p4pcal/error.h"

namespace p4pcal {

// Errors are one line naming the file and the key ("cam.yaml: camera_matrix: missing").
StatusOr<Intrinsics> ParseCameraFile(const std::string& text, const std::string& source);
StatusOr<Intrinsics> LoadCameraFile(const std::string& path);

std::string OpenCvCameraYaml(const Intrinsics& camera);
Status SaveCameraFile(const std::string& path, const Intrinsics& camera);  // atomic

}  // namespace p4pcal
