// SPDX-License-Identifier: Apache-2.0
#include "p4pcal/base/pose.h"

#include <cmath>

#include "p4pcal/base/io.h"

namespace p4pcal {

Status Pose::Validate() const {
  // Products only on the passing path (a Monte Carlo trial projects through it); NaN fails every
  // comparison below.
  const double orthogonality = (rotation.transpose() * rotation - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff();
  const double det = rotation.determinant();
  const bool rotation_ok = orthogonality <= kRotationTolerance && std::abs(det - 1) <= kRotationTolerance;
  if (rotation_ok && translation_mm.allFinite()) return Status::Ok();
  if (!rotation.allFinite()) return Status::Error("camera_from_target rotation is not finite");
  if (!translation_mm.allFinite()) return Status::Error("camera_from_target translation is not finite");
  return Status::Error("camera_from_target rotation is not a rotation (|R^T R - I| = " + FormatNumber(orthogonality, 3) +
                       ", det R = " + FormatNumber(det, 6) + ")");
}

}  // namespace p4pcal
