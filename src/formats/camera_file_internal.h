// SPDX-License-Identifier: Apache-2.0
// Private: the pieces camera_file.cc shares with the ROS reader and writer (ros_camera_info.cc).
#pragma once

#include <string>
#include <vector>

#include <yaml-cpp/yaml.h>

#include "p4pcal/base/camera.h"
#include "p4pcal/base/error.h"
#include "p4pcal/formats/camera_file.h"
#include "formats/yaml_sections.h"

namespace p4pcal::internal {

// "source: key: what" (no source: "key: what").
// OpenCV's 4, 5, 8, 12 or 14 distortion coefficients (the tail beyond 8 zero).
Status FromCoefficients(const std::vector<double>& c, const std::string& source, const std::string& key, Distortion* d);
// cv::fisheye's 4 coefficients, a kb4 lens; with `ds`, the double sphere's xi alpha.
Status FromKb4Coefficients(const std::vector<double>& c, const std::string& source, const std::string& key,
                           Intrinsics* camera, bool ds = false);
// The camera matrix [fx 0 cx; 0 fy cy; 0 0 1], row-major.
Status FromMatrix(const double* k, const std::string& source, const std::string& key, Intrinsics* camera);
// The lens's coefficients as OpenCV's files hold them (Brown-Conrady: 5, or 8 with `eight`).
std::vector<double> Coefficients(const Intrinsics& c, bool eight);
// mrcal's .cameramodel text (mrcal_cameramodel.cc): a dict literal with a 'lensmodel' key.
bool IsMrcalCameramodel(const std::string& text);
StatusOr<CameraFile> ParseMrcalCameramodel(const std::string& text, const std::string& source);
// A ROS camera_info map at the root.
Status ParseRosCameraInfo(const Reader& r, const YAML::Node& root, const std::string& source, Intrinsics* out);

}  // namespace p4pcal::internal
