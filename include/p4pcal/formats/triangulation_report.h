// SPDX-License-Identifier: Apache-2.0
// triangulate's files (analysis/triangulate.h): the pixels CSV it reads, the points CSV and the
// YAML with every covariance it writes.
#pragma once

#include <string>
#include <vector>

#include "p4pcal/analysis/triangulate.h"
#include "p4pcal/base/error.h"

namespace p4pcal {

// Rows `point,camera,x_px,y_px` (a header naming those columns, in any order, others ignored).
// Errors name the file and the line.
StatusOr<std::vector<RigObservation>> ParseRigObservationsCsv(const std::string& text, const std::string& source);
StatusOr<std::vector<RigObservation>> LoadRigObservationsCsv(const std::string& path);

// One row per point: point, x_mm, y_mm, z_mm (the reference camera's frame), sigma_x_mm ..
// sigma_z_mm (the total), their parts sigma_x_calibration_mm .. and sigma_x_observation_mm ..,
// n_cameras, rms_px.
std::string TriangulationCsv(const Triangulation& t);

// Every point's position and 3 x 3 covariances (total, calibration, observation), the calibration's
// cross covariance of all points (3n x 3n, points in order, x y z each), the lengths with their
// sigmas and expanded uncertainty U = k sigma (k = 2), and the precision along the reference axis.
std::string TriangulationYaml(const Triangulation& t, const std::vector<MeasuredLength>& lengths,
                              const std::vector<AxisPrecision>& axis);

// sigma_z of a point on the reference camera's axis against its range, log-log SVG: the total and its
// calibration and observation parts along `curve` (ranges in order), `marked` (the asked ranges) as
// dots, and the line sigma_z = range / 10 above which the rays are nearly parallel and the linear
// prediction no longer holds.
std::string DepthPrecisionSvg(const std::vector<AxisPrecision>& curve, const std::vector<AxisPrecision>& marked);

// The coverage factor of a 95 % region of a 3D Gaussian (chi^2 with 3 degrees of freedom: k = 2.796;
// k = 2 covers 74 % in 3D) and of a length (one dimension, 95.4 %).
inline constexpr double kPointCoverageFactor95 = 2.796;
inline constexpr double kLengthCoverageFactor = 2.0;

}  // namespace p4pcal
