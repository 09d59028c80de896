// SPDX-License-Identifier: Apache-2.0
// Private: the figures of the calibration report (calibration_report.h lists the files), each a
// whole SVG drawn by svg_plot.h's rules.
#pragma once

#include <string>

#include "p4pcal/base/target.h"
#include "p4pcal/calibration/calibrate.h"

namespace p4pcal::internal {

// Every residual vector over the image, coloured by its length, magnified, with a scale arrow.
std::string ResidualsFigure(const Calibration& c);
// The same, one panel per view, for the (up to) four views of the largest RMS.
std::string WorstViewsFigure(const Calibration& c);
// The x and y residuals' histogram against N(0, sigma).
std::string HistogramFigure(const Calibration& c);
// The observations' density over the image (points per cell), with the points.
std::string CoverageFigure(const Calibration& c);
// A projection-uncertainty map on a log colour scale, labelled contours, the observations.
std::string UncertaintyFigure(const Calibration& c, const ProjectionUncertainty& u);
// How far the lens moves each pixel from the pinhole projection (px).
std::string DistortionFigure(const Calibration& c);
// A splined lens (c.camera.spline set): its correction |f Delta u| over the image (px), and its knots
// where they fall in the image, filled where observations constrain them (SupportOfGrid), open where
// only the regularisation holds them (spline_figure.cc).
std::string SplineCorrectionFigure(const Calibration& c);
// The mean residual per cell of the residual-pattern test (8 x 6), as a vector field, with the
// test's F and p.
std::string ResidualPatternFigure(const Calibration& c);
// Every observation coloured by the direction of its residual (Schoeps et al., CVPR 2020).
std::string ResidualDirectionFigure(const Calibration& c);
// The boards' outlines in the camera frame from above (x, z) and from the side (z, y), numbered as
// the views, with the camera's field of view (MATLAB's showExtrinsics, in two orthographic views).
std::string BoardPosesFigure(const Calibration& c, const PlanarTarget& target);
// Per-view RMS bars, the median, and the views above `flag_factor` times it marked.
std::string ViewRmsFigure(const Calibration& c, double flag_factor);

}  // namespace p4pcal::internal
