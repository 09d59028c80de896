// SPDX-License-Identifier: Apache-2.0
// The checks of the verdict (verdict.h), one function each, shared by verdict.cc (the order and
// the headline), verdict_uncertainty.cc (parameters, projection uncertainty, coverage) and
// verdict_views.cc (views, residuals, sigma).
#pragma once

#include <string>
#include <vector>

#include "p4pcal/analysis/verdict.h"
#include "p4pcal/calibration/calibrate.h"
#include "p4pcal/estimators/refine.h"  // kMinPixelSigmaPx: below it, no noise at all

namespace p4pcal::internal {

// A finding of `check`, ok until a check says otherwise.
Finding MakeFinding(VerdictCheck check, double figure, double threshold, const std::string& unit,
                    const std::string& option);

// The CLI flag of a calibration option, with its value ("--model opencv8"): how an action names what
// to change, through CalibrateOptionFields (a field the table lacks is a contract violation).
// Python's keyword is the field itself (docs/architecture.md).
std::string CalibrateFlag(const char* field, const std::string& value = "");
// The CLI flag of a verdict option with its default and `then` ("--significance (default 0.01)"),
// through VerdictOptionFields; the default alone, with its unit, is VerdictDefault ("1 px").
std::string VerdictOption(const char* field, const std::string& then = "");
std::string VerdictDefault(const char* field);

// The region of the image (3 x 3: "top-left corner", "top edge", ..., "centre") of pixel `px`.
std::string ImageRegion(const Eigen::Vector2d& px, int width_px, int height_px);
// The regions listed ("the top-left and bottom-right corners", "the image corners", ...).
std::string ListRegions(const std::vector<std::string>& regions);

// The views whose RMS exceeds options.view_rms_factor times the median view RMS (`median_px`),
// each as "name (RMS px)", worst first; and the worst ratio to the median.
struct OutlyingViews {
  double median_px = 0;
  double worst_ratio = 0;
  std::vector<std::string> names;
};
OutlyingViews FindOutlyingViews(const Calibration& c, const VerdictOptions& options);
// The first `limit` names, then "and N more".
std::string NameList(const std::vector<std::string>& names, size_t limit = 4);

// `grid` as options (with --spline-start kb4 after a fisheye model), and when the views do not
// determine it (SupportOfGrid below kMinPointsPerKnotCell, calibrate.h) the observations it would
// have per knot cell beside it: the verdict recommends no grid the data cannot determine.
std::string SplinedGridOption(const Calibration& c, const SplinedModel& grid);
// The grid with its knots scaled by `factor` each way (at least order + 1 knots).
SplinedModel ScaledGrid(const SplinedModel& grid, double factor);

Finding CheckDeterminedParameters(const Calibration& c, const VerdictOptions& options);
Finding CheckDistortionTerms(const Calibration& c, const VerdictOptions& options);
Finding CheckProjectionUncertainty(const Calibration& c, const ProjectionUncertainty& map,
                                   const VerdictOptions& options, bool working_range);
Finding CheckCoverage(const Calibration& c);

Finding CheckViewRms(const Calibration& c, const VerdictOptions& options);
Finding CheckViewCount(const Calibration& c, const VerdictOptions& options);
Finding CheckDuplicateViews(const Calibration& c);
Finding CheckSamePoseViews(const Calibration& c, const VerdictOptions& options);
Finding CheckResidualDistribution(const Calibration& c, const VerdictOptions& options);
Finding CheckLensModel(const Calibration& c, const VerdictOptions& options);
Finding CheckResidualPattern(const Calibration& c, const VerdictOptions& options);
Finding CheckPixelSigma(const Calibration& c);

}  // namespace p4pcal::internal
