// SPDX-License-Identifier: Apache-2.0
#include "p4pcal/calibration/calibration_record.h"

#include "p4pcal/base/camera.h"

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

}  // namespace p4pcal
