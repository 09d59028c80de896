// SPDX-License-Identifier: Apache-2.0
// The diff of two rigs (analysis/rig_diff.h, and each camera's projection diff) as CSV and SVG.
#pragma once

#include <string>
#include <utility>
#include <vector>

#include "p4pcal/analysis/projection_diff.h"
#include "p4pcal/analysis/rig_diff.h"

namespace p4pcal {

// Every camera's projection diff rows (formats/projection_diff_report.h) after a first column
// `camera`, the cameras in order.
std::string RigProjectionDiffCsv(const std::vector<std::pair<std::string, ProjectionDiff>>& cameras);

inline constexpr const char* kRigPoseDiffCsvHeader =
    "camera,d_rx_deg,d_ry_deg,d_rz_deg,d_tx_mm,d_ty_mm,d_tz_mm,z_rx,z_ry,z_rz,z_tx,z_ty,z_tz,mahalanobis,p_value,moved,"
    "d_cx_mm,d_cy_mm,d_cz_mm,z_cx,z_cy,z_cz,judged_parameters";
// One row per camera but the reference: B - A of its pose from the reference (rotation vector in
// deg, translation in mm), each component's z-score, the Mahalanobis distance, its p-value, and
// whether it is below `significance` (moved); then the optical centre's change (mm, the reference's
// frame) and its z-scores, and what the Mahalanobis distance judged (6: the pose; 3: the centre
// alone, whose rotation a splined lens absorbs: the pose's z cells empty).
std::string RigPoseDiffCsv(const RigPoseDiff& diff, double significance);

// Every camera's projection diff maps (ProjectionDiffSvg), one column per camera.
std::string RigProjectionDiffSvg(const std::vector<std::pair<std::string, ProjectionDiff>>& cameras,
                                 const std::vector<std::pair<int, int>>& sizes_px, const std::string& a_name,
                                 const std::string& b_name);

}  // namespace p4pcal
