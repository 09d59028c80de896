// The pictures people look at after a calibration, as SVG, and a short report.md linking them
// with the verdict and the key numbers:
//   residuals.svg               every point's residual vector over the image (all views), magnified
//   residual_histogram.svg      the x and y residuals against the Gaussian N(0, sigma) the covariance assumes
//   coverage.svg                where the points fell in the image, per view
//   projection_uncertainty.svg  the projection uncertainty grid at the views' range, with contours
//   view_rms.svg                per-view RMS bars
#pragma once

#include <string>
#include <vector>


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
inline constexpr const char* kCalibrationReportFiles[] = {"residuals.svg", "residual_histogram.svg", "coverage.svg",
                                                          "projection_uncertainty.svg", "view_rms.svg", "report.md"};

// With a verdict (analysis/verdict.h), report.md opens with it: the headline and every finding.
std::vector<ReportFile> CalibrationReport(const Calibration& calibration, const PlanarTarget& target,
                                          const Verdict* verdict = nullptr);

inline constexpr const char* kCalibrationCsvHeader =
    "image,status,n_points,n_outliers,rms_px,azimuth_deg,pitch_deg,roll_deg,tx_mm,ty_mm,tz_mm,message";
// One row per view (angles deg, lengths mm, px), in input order.
std::string CalibrationViewsCsv(const Calibration& calibration);

}  // namespace p4pcal
