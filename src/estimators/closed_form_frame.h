// SPDX-License-Identifier: Apache-2.0
// The frame a camera's pixels are solved in by the closed form, shared by the estimate
// (estimator.cc) and its sensitivity (sensitivity.cc), so that the covariance is the estimate's:
// the same coordinates, frame and options, computed once.
#pragma once

#include <vector>

#include <Eigen/Core>

#include "p4pcal/base/camera.h"
#include "p4pcal/base/error.h"
#include "p4pcal/base/pose.h"
#include "p4pcal/base/target.h"
#include "p4pcal/estimators/closed_form.h"

namespace p4pcal::internal {

// The pixels as the closed form sees them: the normalized coordinates (X / Z, Y / Z) of their
// bearings in a frame turned from the camera's by camera_from_frame. A Brown-Conrady lens: the
// camera's own frame, its pixels undistorted. A fisheye, whose points may lie 90 deg and more off
// the axis where no X / Z exists: a virtual pinhole looking along the points' mean bearing (a
// board spans far less than 180 deg of it).
struct ClosedFormFrame {
  std::vector<Eigen::Vector2d> normalized;
  Eigen::Matrix3d camera_from_frame = Eigen::Matrix3d::Identity();
  bool turned = false;  // camera_from_frame is not the identity (the solution is turned back)
};
StatusOr<ClosedFormFrame> ClosedFormFrameOf(const Intrinsics& camera, const std::vector<Eigen::Vector2d>& pixels);

// SolveClosedForm in the frame, its pose turned into the camera's.
StatusOr<ClosedFormSolution> SolveClosedFormInFrame(ClosedFormVariant variant, const PlanarTarget& target,
                                                    const ClosedFormFrame& frame, const ClosedFormOptions& options);

// d(azimuth, pitch, roll, tx, ty, tz) / d(x_1, y_1, ...) of the pixels, of the camera's pose that
// SolveClosedFormInFrame gives: ClosedFormSensitivity in the frame, chained through each point's
// d(normalized) / d(pixel) = (d(pixel) / d(normalized))^-1, the pixel of camera_from_frame (k, 1).
// The frame must be one that SolveClosedFormInFrame solved.
// An error naming the point where the lens's projection is singular.
StatusOr<Matrix6Xd> ClosedFormPixelSensitivityInFrame(ClosedFormVariant variant, const Intrinsics& camera,
                                                      const PlanarTarget& target, const ClosedFormFrame& frame);

}  // namespace p4pcal::internal
