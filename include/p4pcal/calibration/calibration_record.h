// SPDX-License-Identifier: Apache-2.0
// The record of a calibration that camera files carry beside the intrinsics: the model, the fit
// and the intrinsics' covariance (formats/camera_file.h reads and writes it;
// Calibration::Info() makes it).
#pragma once

#include <string>
#include <vector>

#include <Eigen/Core>

#include "p4pcal/base/camera.h"

namespace p4pcal {

// What `p4pcal calibrate` writes beside the intrinsics, under these key names.
struct CameraCalibrationInfo {
  std::string model;                       // CameraModelName: pinhole, opencv4, opencv5, opencv8, kb4, ds, splined
  double avg_reprojection_error_px = 0.0;  // RMS per point (OpenCV's definition)
  double pixel_sigma_px = 0.0;             // the sigma the covariance is scaled by
  int n_views = 0;
  int n_points = 0;
  std::vector<std::string> intrinsics_names;  // camera.h names, e.g. fx fy cx cy k1 k2 p1 p2 k3
  Eigen::MatrixXd intrinsics_covariance;      // in intrinsics_names order (px, unitless)
  // A splined lens's knots (2 nx ny square, camera.h's knot order, the regularisation's information
  // included as Calibration::knots_covariance); empty for every other lens. The core and the knots
  // do not covary (the core is held).
  Eigen::MatrixXd knots_covariance;

  // Standard deviations in intrinsics_names order.
  Eigen::VectorXd StdDev() const { return intrinsics_covariance.diagonal().cwiseMax(0.0).cwiseSqrt(); }
  // The covariance in camera.h's 12-parameter order; parameters not named have zero rows.
  IntrinsicsCovariance FullCovariance() const;
  // FullCovariance, then the knots': over CameraParameterVector's order (camera.h).
  Eigen::MatrixXd ParameterCovariance() const;
};

}  // namespace p4pcal
