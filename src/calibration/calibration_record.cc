// SPDX-License-Identifier: Apache-2.0
#include "p4pcal/calibration/calibration_record.h"

#include "p4pcal/base/camera.h"
#include "p4pcal/calibration/calibrate.h"

namespace p4pcal {

IntrinsicsCovariance CameraCalibrationInfo::FullCovariance() const {
  IntrinsicsCovariance full = IntrinsicsCovariance::Zero();
  const int n = static_cast<int>(intrinsics_names.size());
  for (int i = 0; i < n; ++i) {
    for (int j = 0; j < n; ++j) {
      full(IntrinsicParameterIndex(intrinsics_names[i]), IntrinsicParameterIndex(intrinsics_names[j])) =
          intrinsics_covariance(i, j);
    }
  }
  return full;
}

Eigen::MatrixXd CameraCalibrationInfo::ParameterCovariance() const {
  const int k = static_cast<int>(knots_covariance.rows());
  Eigen::MatrixXd c = Eigen::MatrixXd::Zero(kNumIntrinsicParameters + k, kNumIntrinsicParameters + k);
  c.topLeftCorner(kNumIntrinsicParameters, kNumIntrinsicParameters) = FullCovariance();
  c.bottomRightCorner(k, k) = knots_covariance;
  return c;
}

Eigen::MatrixXd Calibration::ParameterCovariance() const { return Info().ParameterCovariance(); }

CameraCalibrationInfo Calibration::Info() const {
  CameraCalibrationInfo info;
  info.model = CameraModelName(model);
  info.avg_reprojection_error_px = rms_px;
  info.pixel_sigma_px = sigma_px;
  info.n_points = n_points;
  for (const CalibratedView& v : views) info.n_views += v.used ? 1 : 0;
  info.knots_covariance = knots_covariance;
  const int n = static_cast<int>(parameters.size());
  info.intrinsics_covariance.resize(n, n);
  for (int i = 0; i < n; ++i) {
    info.intrinsics_names.push_back(IntrinsicParameterName(parameters[i], camera.lens));
    for (int j = 0; j < n; ++j) info.intrinsics_covariance(i, j) = covariance(parameters[i], parameters[j]);
  }
  return info;
}

}  // namespace p4pcal
