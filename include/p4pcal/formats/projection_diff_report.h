// SPDX-License-Identifier: Apache-2.0
// A projection diff (analysis/projection_diff.h) as CSV (one row per map and cell) and as an SVG
// of its maps: the difference in px, and with covariances the difference in sigma, each with
// pixel axes, a colourbar and labelled contours.
#pragma once

#include <string>

namespace p4pcal {

struct ProjectionDiff;

inline constexpr const char* kProjectionDiffCsvHeader =
    "range_mm,col,row,x_px,y_px,dx_px,dy_px,difference_px,sigma_px,sigmas";
// range_mm is "inf" for the map at infinity; empty cells where a value is not defined.
std::string ProjectionDiffCsv(const ProjectionDiff& diff);
// `a_name`, `b_name`: how the title names the two calibrations (file names).
std::string ProjectionDiffSvg(const ProjectionDiff& diff, int width_px, int height_px, const std::string& a_name,
                              const std::string& b_name);

}  // namespace p4pcal
