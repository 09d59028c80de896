// SPDX-License-Identifier: Apache-2.0
// The poses of a batch of images (vision/image_pose.h) as CSV, one row per image, and as YAML
// with the full covariance, the detected points and the mirror solution.
#pragma once

#include <string>
#include <vector>

#include "p4pcal/estimators/pose_requirement.h"
#include "p4pcal/formats/table.h"
#include "p4pcal/vision/image_pose.h"

namespace p4pcal {

inline constexpr const char* kPoseCsvHeader =
    "image,status,n_points,azimuth_deg,pitch_deg,roll_deg,tx_mm,ty_mm,tz_mm,sigma_azimuth_deg,"
    "sigma_pitch_deg,sigma_roll_deg,sigma_tx_mm,sigma_ty_mm,sigma_tz_mm,rms_px,rvec_x,rvec_y,"
    "rvec_z,ambiguous,meets,message";
// The CSV as cells (table.h).
Table ImagePosesTable(const std::vector<ImagePose>& poses, const PoseRequirement* requirement = nullptr);
// `meets`: with a requirement, yes or no (no for an image without a pose or covariance); else empty.
std::string ImagePosesCsv(const std::vector<ImagePose>& poses, const PoseRequirement* requirement = nullptr);
// Whether `pose` meets `requirement`: empty when it does, else why not.
std::string UnmetRequirement(const ImagePose& pose, const PoseRequirement& requirement);
// Adds the full 6x6 covariance, the detected points and the mirror solution.
std::string ImagePosesYaml(const std::vector<ImagePose>& poses);

}  // namespace p4pcal
