// SPDX-License-Identifier: Apache-2.0
// The seed's first-order error budget (section 3, eq. 12-22), for any estimator and all six
// pose quantities. Each source is expressed as a perturbation of the observed pixels and
// pushed through the estimator's sensitivity S = d(quantities)/d(pixels) (estimator.h):
//
//   image_noise      random      sigma px on every coordinate                  (eq. 12-13)
//   distortion       systematic  every point moved radially by a fraction of
//                                its distance from the principal point          (eq. 14-15)
//   principal_point  systematic  the model's (cx, cy) off by (dcx, dcy): the
//                                same as moving every observation by -(dcx, dcy) (eq. 16-17)
//   focal_length     systematic  the model's fx, fy too large by a fraction p:
//                                the same as moving observations by -p (x - c)   (eq. 18-19)
//   target_points    random      every target coordinate off by sigma mm, taken
//                                to the image as dk = dX / Tz (seed's approximation) (eq. 20-21);
//                                for `refined` the exact propagation -A G J_X dX instead, and
//   target_points_seed           (refined only) the seed's approximation, not in the total
//   total            eq. 22: root-sum-square of the five first-order values
//
// Each source has independent error parameters: image noise and target points one per
// coordinate, distortion its one fraction, principal point (dcx, dcy), focal length (dfx, dfy).
// `first_order` is the root-sum-square of the parameters' effects for a random source and
// their signed sum for a systematic one; `worst_case` is the sum of their absolute effects
// (every parameter's sign adverse), as in the seed's section 4.2 check.
#pragma once

#include <string>
#include <vector>

#include <Eigen/Core>

#include "p4pcal/base/camera.h"
#include "p4pcal/base/error.h"
#include "p4pcal/estimators/estimator_names.h"
#include "p4pcal/estimators/refine.h"  // kMaxPixelSigmaPx

namespace p4pcal {

struct PlanarTarget;
struct Pose;

// The largest error sizes a design may give: beyond them no image holds the target (noise, a
// principal point off by more than a large sensor), the lens model is no lens (a radial
// displacement beyond the distance itself, a focal length off by all of it) or the target is no
// target (its points misplaced by a metre).
inline constexpr double kMaxImageNoisePx = kMaxPixelSigmaPx;  // refine.h
inline constexpr double kMaxDistortionPercent = 100.0;
inline constexpr double kMaxPrincipalPointErrorPx = 1e4;
inline constexpr double kMaxFocalLengthPercent = 100.0;
inline constexpr double kMaxTargetPointErrorMm = 1e3;

struct ErrorSources {
  double image_noise_px = 0.0;       // 1-sigma (or half-range) per image coordinate
  double distortion_percent = 0.0;   // radial displacement, % of distance from (cx, cy)
  Eigen::Vector2d principal_point_px = Eigen::Vector2d::Zero();  // (dcx, dcy)
  double focal_length_percent = 0.0;  // dF / F, % (same for fx and fy)
  double target_points_mm = 0.0;      // 1-sigma per target coordinate (X and Y)

  // All finite, non-negative (the principal point's magnitude) and within physical sense (the
  // limits below, docs/config.md). Names the key.
  Status Validate() const;
};

enum class BudgetSource {
  kImageNoise,
  kDistortion,
  kPrincipalPoint,
  kFocalLength,
  kTargetPoints,
  kTargetPointsSeed,  // refined only
  kTotal,
};
const char* BudgetSourceName(BudgetSource source);  // image_noise, distortion, ...
bool IsRandomSource(BudgetSource source);

struct BudgetTerm {
  BudgetSource source = BudgetSource::kTotal;
  Vector6d first_order = Vector6d::Zero();  // (azimuth, pitch, roll [rad], tx, ty, tz [mm])
  Vector6d worst_case = Vector6d::Zero();
};

struct Budget {
  Estimator estimator = Estimator::kPaper;
  int n_points = 0;
  // The points the budget is of, ids of the design's target of `target_points` points (a design's
  // visibility may leave some unseen: visibility.h).
  std::vector<int> point_ids;
  int target_points = 0;
  Attitude nominal_attitude;
  Eigen::Vector3d nominal_translation_mm = Eigen::Vector3d::Zero();
  // One per BudgetSource in enum order, total last; kTargetPointsSeed only for kRefined.
  std::vector<BudgetTerm> terms;

  bool has(BudgetSource source) const;
  const BudgetTerm& term(BudgetSource source) const;  // requires has(source)
};

// Measured rather than assumed intrinsic errors: the principal-point error (dcx, dcy) from the
// calibration's standard deviations of cx and cy (px), the focal-length error from the larger
// relative standard deviation of fx and fy (%). `covariance` in camera.h order.
void SetIntrinsicErrorsFromCovariance(const Intrinsics& calibrated, const IntrinsicsCovariance& covariance,
                                      ErrorSources* errors);

// The budget of `estimator` observing `target` at `camera_from_target` through `camera`.
StatusOr<Budget> ComputeBudget(Estimator estimator, const Intrinsics& camera,
                               const PlanarTarget& target, const Pose& camera_from_target,
                               const ErrorSources& errors);

}  // namespace p4pcal
