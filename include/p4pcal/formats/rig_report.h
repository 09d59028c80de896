// SPDX-License-Identifier: Apache-2.0
// A rig's report (calibrate --camera ... --report DIR): the rig seen from above and from the side,
// every camera's optical centre with its 95 % uncertainty ellipse (the shadow of its 3D ellipsoid,
// k = 2.796, magnified as the figure says) and its optical axis, the frames' boards as dots;
// report.md with the rig's numbers, its verdict and links; and each camera's own report (the
// figures one camera gets, formats/calibration_report.h, of its own calibration) in NAME/.
#pragma once

#include <string>
#include <vector>

#include "p4pcal/analysis/rig_verdict.h"
#include "p4pcal/base/target.h"
#include "p4pcal/calibration/rig.h"
#include "p4pcal/formats/calibration_report.h"

namespace p4pcal {

// The rig's own files, before the cameras' (NAME/ + kCalibrationReportFiles each).
inline constexpr const char* kRigReportFiles[] = {"rig_top.svg", "rig_side.svg", "report.md"};

// Every file, its name relative to the report directory (a camera's under "NAME/").
std::vector<ReportFile> RigReport(const RigCalibration& rig, const PlanarTarget& target, const RigVerdict* verdict = nullptr);

}  // namespace p4pcal
