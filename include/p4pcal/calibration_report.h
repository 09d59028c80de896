// The pictures people look at after a calibration, as SVG, and a short report.md linking them
// with the key numbers:
//   residuals.svg               every point's residual vector over the image (all views), magnified
//   residual_histogram.svg      the x and y residuals against the Gaussian N(0, sigma) the covariance assumes
//   coverage.svg                where the points fell in the image, per view
//   projection_uncertainty.svg  the projection uncertainty grid at the views' range, with contours
//   view_rms.svg                per-view RMS bars
#pragma once

#include <string>
#include <vector>

#include "p4pcal/calibrate.h"
#include "p4pcal/target.h"

namespace p4pcal {

struct ReportFile {
  std::string name;      // file name inside the report directory
  std::string contents;
};

// The files CalibrationReport writes, in its order: known before any work, so that a command can
// check them as outputs first.
inline constexpr const char* kCalibrationReportFiles[] = {"residuals.svg", "residual_histogram.svg", "coverage.svg",
                                                          "projection_uncertainty.svg", "view_rms.svg", "report.md"};

std::vector<ReportFile> CalibrationReport(const Calibration& calibration, const PlanarTarget& target);

}  // namespace p4pcal
