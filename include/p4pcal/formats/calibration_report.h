// SPDX-License-Identifier: Apache-2.0
// The pictures people look at after a calibration, as SVG (pixel axes with round ticks, a
// colourbar or legend wherever colour means something), report.md linking them with the verdict
// and the key numbers, and report.html: one self-contained page with all of it inline.
//   residuals.svg                        every residual vector, coloured by length, magnified, a scale arrow
//   residuals_worst_views.svg            the same for the four views of the largest RMS
//   residual_histogram.svg               the x and y residuals against N(0, sigma), which the covariance assumes
//   coverage.svg                         observations per image cell, with the points
//   projection_uncertainty.svg           at the working range: log colour, labelled contours, observations
//   projection_uncertainty_infinity.svg  the same at infinity
//   distortion.svg                       how far the lens model moves each pixel from the pinhole projection; a
//                                        splined lens: its correction and its knots, filled where observations
//                                        constrain them (mrcal-show-splined-model-correction's picture)
//   view_rms.svg                         per-view RMS, the median, the views above twice it marked
#pragma once

#include <string>
#include <vector>

#include "p4pcal/formats/table.h"

namespace p4pcal {

struct Calibration;
struct PlanarTarget;
struct Verdict;

struct ReportFile {
  std::string name;      // file name inside the report directory
  std::string contents;
};

// The files CalibrationReport writes, in its order: known before any work, so that a command can
// check them as outputs first.
inline constexpr const char* kCalibrationReportFiles[] = {
    "residuals.svg",   "residuals_worst_views.svg", "residual_histogram.svg", "coverage.svg",
    "projection_uncertainty.svg", "projection_uncertainty_infinity.svg", "distortion.svg", "view_rms.svg",
    "residual_pattern.svg", "board_poses.svg", "residual_directions.svg", "report.md", "report.html"};

// With a verdict (analysis/verdict.h), report.md opens with it: the headline and every finding.
std::vector<ReportFile> CalibrationReport(const Calibration& calibration, const PlanarTarget& target,
                                          const Verdict* verdict = nullptr);

inline constexpr const char* kCalibrationCsvHeader =
    "image,status,n_points,n_outliers,rms_px,azimuth_deg,pitch_deg,roll_deg,tx_mm,ty_mm,tz_mm,message";
// One row per view (angles deg, lengths mm, px), in input order.
std::string CalibrationViewsCsv(const Calibration& calibration);
Table CalibrationViewCells(const Calibration& calibration);  // the same as cells (table.h)
std::vector<TableColumn> CalibrationViewColumns();             // its columns, each with its help

}  // namespace p4pcal
