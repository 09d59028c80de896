// SPDX-License-Identifier: Apache-2.0
// What a calibrated rig (calibration/rig.h) measures: 3D points from their pixels in two or more
// cameras, with their uncertainty split into what the calibration contributes (the same for every
// later measurement: it does not average out, and it correlates the points) and what each
// measurement's own pixel noise contributes (independent per observation).
//   A point X (mm, the reference camera's frame) minimises sum_i |pi_c(i)(R_c X + t_c) - u_i|^2 over
// its observations u_i (the midpoint of the bearings' rays, then Gauss-Newton). With J_X = d pi / d X
// (2k x 3) and J_theta = d pi / d theta over the rig's calibrated parameters (rig.h's
// parameter_names: every camera's free intrinsics and every pose but the reference's):
//   observation:  C_obs = s^2 (J_X^T J_X)^-1                  (s the observation sigma, px)
//   calibration:  A = dX/dtheta = -(J_X^T J_X)^-1 J_X^T J_theta,  C_cal = A C_theta A^T,
// and between points a and b the calibration's cross covariance A_a C_theta A_b^T (the observation
// terms of different points are independent). A length |X_a - X_b| has variance g^T (C_a + C_b -
// C_ab - C_ba) g, g the unit vector from b to a. First order: a warning where rays are so near
// parallel that sigma_z exceeds a tenth of the range.
#pragma once

#include <string>
#include <vector>

#include <Eigen/Core>

#include "p4pcal/base/error.h"
#include "p4pcal/calibration/rig.h"

namespace p4pcal {

// One pixel of a point in one camera of the rig.
struct RigObservation {
  std::string point;
  std::string camera;  // a name of the rig's cameras
  Eigen::Vector2d pixel_px = Eigen::Vector2d::Zero();
};

struct TriangulateOptions {
  // The observations' pixel sigma (px, per coordinate); 0: the rig's calibration sigma.
  double observation_sigma_px = 0.0;
  int max_iterations = 50;

  Status Validate() const;  // names the offending field
};

struct TriangulatedPoint {
  std::string name;
  Eigen::Vector3d position_mm = Eigen::Vector3d::Zero();  // in the reference camera's frame
  Eigen::Matrix3d calibration_covariance = Eigen::Matrix3d::Zero();
  Eigen::Matrix3d observation_covariance = Eigen::Matrix3d::Zero();
  Eigen::MatrixXd calibration_sensitivity;  // A = dX / dtheta, 3 x the rig's parameters
  int n_cameras = 0;
  double rms_px = 0.0;  // of its observations' residuals

  Eigen::Matrix3d Covariance() const { return calibration_covariance + observation_covariance; }
};

struct Triangulation {
  std::vector<TriangulatedPoint> points;  // in the order the points first appear
  double observation_sigma_px = 0.0;
  Eigen::MatrixXd parameter_covariance;  // the rig's C_theta, for the cross terms

  int PointIndex(const std::string& name) const;  // -1 when there is none
  // The calibration's cross covariance of points a and b (a == b: its calibration_covariance).
  Eigen::Matrix3d CalibrationCrossCovariance(int a, int b) const;
};

// Triangulates every point with observations in two or more cameras. Errors name the point or the
// camera: a camera the rig does not have, a point seen by fewer than two cameras or twice by one, a
// pixel the lens cannot unproject, a solution behind a camera, rays that meet nowhere (parallel).
StatusOr<Triangulation> Triangulate(const RigCalibration& rig, const std::vector<RigObservation>& observations,
                                    const TriangulateOptions& options = {});

// The distance between two triangulated points with its sigma split as the points'.
struct MeasuredLength {
  std::string a, b;
  double length_mm = 0.0, calibration_sigma_mm = 0.0, observation_sigma_mm = 0.0;
  double Sigma() const;
};
StatusOr<MeasuredLength> LengthBetween(const Triangulation& t, const std::string& a, const std::string& b);

// The precision of a point on the reference camera's optical axis at `range_mm`, seen by every
// camera that images it (its exact pixels triangulated): sigmas of x, y, z split as above, after
// how many averaged observations the calibration's part dominates (sigma_obs^2 / sigma_cal^2 of z),
// and whether the rays are so near parallel that the first order no longer holds.
struct AxisPrecision {
  double range_mm = 0.0;
  int n_cameras = 0;
  Eigen::Vector3d calibration_sigma_mm = Eigen::Vector3d::Zero(), observation_sigma_mm = Eigen::Vector3d::Zero();
  double observations_until_calibration_dominates = 0.0;
  bool nearly_parallel = false;  // sigma_z above a tenth of the range
};
StatusOr<AxisPrecision> PrecisionOnAxis(const RigCalibration& rig, double range_mm, const TriangulateOptions& options = {});

}  // namespace p4pcal
