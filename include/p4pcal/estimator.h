// The pose estimators p4pcal offers by name, and the one entry point that runs any of them on
// observed pixels. Order of every pose-quantity vector and matrix in p4pcal:
//   (azimuth, pitch, roll [rad], tx, ty, tz [mm])   -- see docs/conventions.md.
#pragma once

#include <string>
#include <vector>

#include <Eigen/Core>

#include "p4pcal/attitude.h"
#include "p4pcal/camera.h"
#include "p4pcal/error.h"
#include "p4pcal/target.h"

namespace p4pcal {

enum class Estimator {
  kPaper,       // the seed's eq. 7-11 as printed (closed_form.h, kPaper)
  kClosedForm,  // the same, projected onto the nearest rotation
  kRefined,     // Ceres refinement of the reprojection error from closed_form (refine.h)
};

using Vector6d = Eigen::Matrix<double, 6, 1>;
using Matrix6Xd = Eigen::Matrix<double, 6, Eigen::Dynamic>;

const char* EstimatorName(Estimator estimator);  // "paper", "closed_form", "refined"
StatusOr<Estimator> ParseEstimator(const std::string& name);
// A comma-separated list such as "paper,closed_form"; names the unknown entry on error.
StatusOr<std::vector<Estimator>> ParseEstimatorList(const std::string& names);

struct PoseEstimate {
  Estimator estimator = Estimator::kClosedForm;
  Eigen::Matrix3d rotation = Eigen::Matrix3d::Identity();  // camera_from_target
  Eigen::Vector3d translation_mm = Eigen::Vector3d::Zero();
  Attitude attitude;  // from `rotation` by the element formulas of attitude.h
  double condition_number = 0.0;

  // (azimuth, pitch, roll, tx, ty, tz).
  Vector6d Quantities() const;
};

// Estimates camera_from_target from observed (distorted) pixels of the target points
// (kRefined with default RefineOptions; call RefinePose for options and the summary).
StatusOr<PoseEstimate> EstimatePose(Estimator estimator, const Intrinsics& camera,
                                    const PlanarTarget& target,
                                    const std::vector<Eigen::Vector2d>& pixels);

// d(azimuth, pitch, roll, tx, ty, tz) / d(x_1, y_1, x_2, y_2, ...) of the observed pixels, at
// those observations: 6 x 2n.
StatusOr<Matrix6Xd> PoseSensitivity(Estimator estimator, const Intrinsics& camera,
                                    const PlanarTarget& target,
                                    const std::vector<Eigen::Vector2d>& pixels);

}  // namespace p4pcal
