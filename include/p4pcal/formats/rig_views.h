// SPDX-License-Identifier: Apache-2.0
// A rig's views from files (calibration/rig.h): each camera's images named by a glob with one '*',
// the text the '*' matches being the frame (left07.jpg and right07.jpg are frame 07), detected in
// the images or read from one corners file for every camera (corners_file.h). `p4pcal calibrate
// --camera` and the Python module both read them here.
#pragma once

#include <string>
#include <utility>
#include <vector>

#include "p4pcal/base/error.h"
#include "p4pcal/base/run_control.h"
#include "p4pcal/base/target.h"
#include "p4pcal/calibration/rig.h"
#include "p4pcal/formats/camera_file.h"
#include "p4pcal/vision/detect.h"

namespace p4pcal {

struct RigCameraGlob {
  std::string name, glob;  // the glob has exactly one '*' and no '?' or '['
};

// "NAME=GLOB"; the error says the form.
StatusOr<RigCameraGlob> ParseRigCameraGlob(const std::string& spec);
// The text the glob's '*' matched in `path`, or empty when the glob does not match it.
std::string FrameOfPath(const RigCameraGlob& camera, const std::string& path);

// Each camera's views detected in its glob's images (CalibrationViewsFromImages: the size is the
// images'; `run`'s progress counts every camera's images together), each with `options`. Errors
// name the camera.
StatusOr<std::vector<RigCamera>> RigCamerasFromImages(const std::vector<RigCameraGlob>& cameras, const PlanarTarget& target,
                                                      const DetectOptions& detect, const CalibrateOptions& options,
                                                      const RunControl& run = {});
// Each camera's views from a corners file: its glob matched against the file's image names, the
// image size of each camera given (in `cameras`' order).
StatusOr<std::vector<RigCamera>> RigCamerasFromCornersFile(const std::vector<RigCameraGlob>& cameras, const std::string& path,
                                                           const PlanarTarget& target,
                                                           const std::vector<std::pair<int, int>>& sizes_px,
                                                           const CalibrateOptions& options);

// A camera file's intrinsics and their covariance as `camera`'s prior (RigCamera::prior), its model
// the file's. Errors: a file without a covariance; `model_named` (the user gave the camera a model)
// and the file's model is another. The error names the model, not the file (the caller adds it).
Status SetRigCameraPrior(const CameraFile& file, bool model_named, RigCamera* camera);

}  // namespace p4pcal
