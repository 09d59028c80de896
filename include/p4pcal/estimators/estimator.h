// SPDX-License-Identifier: Apache-2.0
// The pose estimators p4pcal offers by name, and the one entry point that runs any of them on
// observed pixels. Order of every pose-quantity vector and matrix in p4pcal:
//   (azimuth, pitch, roll [rad], tx, ty, tz [mm])   -- see docs/conventions.md.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "p4pcal/base/attitude.h"
#include "p4pcal/base/camera.h"
#include "p4pcal/base/error.h"
#include "p4pcal/base/pose.h"
#include "p4pcal/base/target.h"
#include "p4pcal/estimators/closed_form.h"
#include "p4pcal/estimators/covariance.h"
#include "p4pcal/estimators/estimator_names.h"
#include "p4pcal/estimators/refine.h"

namespace p4pcal {

// The closed form an estimator starts from (kPaper: as printed; else the nearest rotation).
ClosedFormVariant ClosedFormVariantOf(Estimator estimator);

struct EstimatorOptions {
  Estimator estimator = Estimator::kRefined;
  ClosedFormOptions closed_form;
  // kRefined's refinement: its loss, tolerances, mirror test, and the image noise
  // (refine.pixel_sigma_px: > 0 given, 0 estimated from the residuals).
  RefineOptions refine;
  // One known sigma per point, px (empty: refine.pixel_sigma_px for every point): weights the
  // refinement, its mirror test and the covariance.
  std::vector<double> point_sigmas_px;
  // Also the covariance of the estimate (PoseEstimate::covariance), weighted as the refinement
  // is: for kRefined from the Jacobian at the optimum (covariance.h); for the closed forms their
  // first-order propagation S Sigma S^T (sensitivity.h). The refinement then runs for every
  // estimator: it estimates sigma when it is not given, and tests the mirror pose.
  bool covariance = false;

  Status Validate() const;
};

// The defaults with `estimator` chosen.
inline EstimatorOptions EstimatorOptionsFor(Estimator estimator) {
  EstimatorOptions options;
  options.estimator = estimator;
  return options;
}

struct PoseEstimate {
  Estimator estimator = Estimator::kClosedForm;
  // For kPaper the rotation is the matrix of eq. 10 as solved, not exactly orthonormal.
  Pose camera_from_target;
  Attitude attitude;  // from the rotation by the element formulas of attitude.h
  double condition_number = 0.0;  // of the closed form's linear system
  // kRefined, or a covariance with an estimated sigma: the refinement (mirror, summary, sigma).
  std::optional<RefinedPose> refined;
  std::optional<PoseCovariance> covariance;  // when options.covariance and it could be computed
  std::string covariance_error;              // why not, when options.covariance but no covariance

  // (azimuth, pitch, roll, tx, ty, tz).
  Vector6d Quantities() const;
};

// Estimates camera_from_target from observed (distorted) pixels of the target points: the one
// entry point of every caller (pose, simulate, budget, calibrate, the benchmarks).
StatusOr<PoseEstimate> EstimatePose(const Intrinsics& camera, const PlanarTarget& target,
                                    const std::vector<Eigen::Vector2d>& pixels,
                                    const EstimatorOptions& options = {});

// d(azimuth, pitch, roll, tx, ty, tz) / d(x_1, y_1, x_2, y_2, ...) of the observed pixels for
// `estimator`, at those observations (for kRefined: at the refined optimum of them): 6 x 2n.
// The closed forms by ClosedFormPixelSensitivity, kRefined by LinearizeRefinedPose
// (sensitivity.h).
StatusOr<Matrix6Xd> PoseSensitivity(Estimator estimator, const Intrinsics& camera, const PlanarTarget& target,
                                    const std::vector<Eigen::Vector2d>& pixels);

}  // namespace p4pcal
