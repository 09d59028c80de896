// SPDX-License-Identifier: Apache-2.0
// Intrinsics from and to OpenCV's arrays (camera_file.h).
#include <vector>

#include <Eigen/Core>

#include "p4pcal/base/camera.h"
#include "p4pcal/formats/camera_file.h"
#include "formats/camera_file_internal.h"

namespace p4pcal {

StatusOr<Intrinsics> IntrinsicsFromOpenCv(const Eigen::Matrix3d& camera_matrix,
                                          const std::vector<double>& distortion_coefficients, int width_px,
                                          int height_px) {
  Intrinsics camera;
  const Eigen::Matrix<double, 3, 3, Eigen::RowMajor> k = camera_matrix;
  if (Status s = internal::FromMatrix(k.data(), "", "K", &camera); !s.ok()) return s;
  if (Status s = internal::FromCoefficients(distortion_coefficients, "", "dist", &camera.distortion); !s.ok()) return s;
  camera.width_px = width_px;
  camera.height_px = height_px;
  if (Status s = camera.Validate(); !s.ok()) return s;
  return camera;
}

StatusOr<Intrinsics> IntrinsicsFromOpenCvFisheye(const Eigen::Matrix3d& camera_matrix, const std::vector<double>& d,
                                                 int width_px, int height_px) {
  Intrinsics camera;
  const Eigen::Matrix<double, 3, 3, Eigen::RowMajor> k = camera_matrix;
  if (Status s = internal::FromMatrix(k.data(), "", "K", &camera); !s.ok()) return s;
  if (Status s = internal::FromKb4Coefficients(d, "", "D", &camera); !s.ok()) return s;
  camera.width_px = width_px;
  camera.height_px = height_px;
  if (Status s = camera.Validate(); !s.ok()) return s;
  return camera;
}

std::vector<double> OpenCvDistortionCoefficients(const Intrinsics& camera) {
  return internal::Coefficients(camera, camera.distortion.IsRational());
}

}  // namespace p4pcal
