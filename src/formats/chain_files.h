// SPDX-License-Identifier: Apache-2.0
// Private: the writers of the files that hold a chain of cameras, shared by one camera's forms
// (camera_file.h: KalibrCamchainYaml, BasaltCalibrationJson) and a rig's (rig_file.h).
#pragma once

#include <string>
#include <vector>

#include "p4pcal/base/camera.h"
#include "p4pcal/base/error.h"
#include "p4pcal/base/pose.h"

namespace p4pcal::internal {

struct ChainCamera {
  std::string name;  // in errors ("camera right: ..."); empty for one camera
  Intrinsics camera;
  Pose camera_from_reference;  // the first camera's the identity
  std::vector<int> overlaps;  // Kalibr's cam_overlaps: the cameras sharing frames with this one
  std::string rostopic;       // Kalibr's, when given
};

// Kalibr's camchain: cam0, cam1, ... with T_cn_cnm1 (metres) for n > 0 and cam_overlaps.
StatusOr<std::string> KalibrCamchainText(const std::vector<ChainCamera>& chain);
// Basalt's calibration: T_imu_cam (metres; the reference camera the IMU), intrinsics, resolution.
StatusOr<std::string> BasaltCalibrationText(const std::vector<ChainCamera>& chain);

}  // namespace p4pcal::internal
