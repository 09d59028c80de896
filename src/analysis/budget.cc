// SPDX-License-Identifier: Apache-2.0
#include "p4pcal/analysis/budget.h"

#include <cmath>
#include <string>
#include <vector>

#include <Eigen/SparseCore>

#include "p4pcal/analysis/visibility.h"
#include "p4pcal/base/camera.h"
#include "p4pcal/base/io.h"
#include "p4pcal/base/names.h"
#include "p4pcal/base/pose.h"
#include "p4pcal/base/target.h"
#include "p4pcal/estimators/estimator.h"
#include "p4pcal/estimators/sensitivity.h"

namespace p4pcal {
namespace {

// Each source is given as the pixel perturbations of its independent error parameters, each at
// its stated size: the columns of `columns` (2n x m). The first-order value is their
// root-sum-square for a random source and their signed sum for a systematic one; the worst
// case is the sum of their absolute effects (every parameter's sign adverse).
// `columns` is sparse: image noise and target points perturb one coordinate per parameter, so
// that a term costs O(n).
BudgetTerm Term(BudgetSource source, const Matrix6Xd& sensitivity, const Eigen::SparseMatrix<double>& columns) {
  const Matrix6Xd effects = sensitivity * columns;
  BudgetTerm term;
  term.source = source;
  term.first_order =
      IsRandomSource(source) ? Vector6d(effects.rowwise().norm()) : Vector6d(effects.rowwise().sum());
  term.worst_case = effects.cwiseAbs().rowwise().sum();
  return term;
}

}  // namespace

Status ErrorSources::Validate() const {
  struct Limit {
    double value;
    const char* key;
    double max;
    const char* unit;
  };
  for (const Limit& l : {Limit{image_noise_px, "image_noise_px", kMaxImageNoisePx, "px"},
                         Limit{distortion_percent, "distortion_percent", kMaxDistortionPercent, "%"},
                         Limit{focal_length_percent, "focal_length_percent", kMaxFocalLengthPercent, "%"},
                         Limit{target_points_mm, "target_points_mm", kMaxTargetPointErrorMm, "mm"},
                         Limit{std::abs(principal_point_px(0)), "principal_point_px", kMaxPrincipalPointErrorPx, "px"},
                         Limit{std::abs(principal_point_px(1)), "principal_point_px", kMaxPrincipalPointErrorPx, "px"}}) {
    if (!std::isfinite(l.value) || l.value < 0) return Status::Error(std::string(l.key) + " must be a non-negative number");
    if (l.value > l.max) {
      return Status::Error(std::string(l.key) + " " + FormatNumber(l.value, 6) + " " + l.unit +
                           " is beyond physical sense: at most " + FormatNumber(l.max) + " " + l.unit +
                           " (docs/config.md)");
    }
  }
  return Status::Ok();
}

constexpr NamedValue<BudgetSource> kBudgetSourceNames[] = {
    {BudgetSource::kImageNoise, "image_noise"},
    {BudgetSource::kDistortion, "distortion"},
    {BudgetSource::kPrincipalPoint, "principal_point"},
    {BudgetSource::kFocalLength, "focal_length"},
    {BudgetSource::kTargetPoints, "target_points"},
    {BudgetSource::kTargetPointsSeed, "target_points_seed"},
    {BudgetSource::kTotal, "total"},
};

const char* BudgetSourceName(BudgetSource value) { return NameOf(kBudgetSourceNames, value); }

bool IsRandomSource(BudgetSource source) {
  return source == BudgetSource::kImageNoise || source == BudgetSource::kTargetPoints ||
         source == BudgetSource::kTargetPointsSeed;
}

bool Budget::has(BudgetSource source) const {
  for (const BudgetTerm& t : terms) {
    if (t.source == source) return true;
  }
  return false;
}

const BudgetTerm& Budget::term(BudgetSource source) const {
  for (const BudgetTerm& t : terms) {
    if (t.source == source) return t;
  }
  ContractViolation("Budget::term: source not in this budget", BudgetSourceName(source));
}

namespace {

// How each error source moves the pixels (2n rows): image noise, one parameter per coordinate;
// distortion, its one fraction; principal point, (dcx, dcy); focal length, (dfx, dfy); target
// points, one per target coordinate (seed eq. 20: dk = dX / Tz, taken to pixels through the
// camera model at k_i).
struct PixelShifts {
  std::vector<Eigen::Triplet<double>> noise, distortion, principal_point, focal, target;
};

PixelShifts ShiftsOfErrors(const Intrinsics& camera, const ErrorSources& errors,
                           const std::vector<Eigen::Vector2d>& pixels, const std::vector<Eigen::Vector2d>& normalized,
                           double depth_mm) {
  const Eigen::Vector2d principal_point(camera.cx_px, camera.cy_px);
  const double distortion = errors.distortion_percent / 100.0;
  const double focal = errors.focal_length_percent / 100.0;
  PixelShifts shifts;
  for (size_t i = 0; i < pixels.size(); ++i) {
    const Eigen::Vector2d from_center = pixels[i] - principal_point;
    const Eigen::Matrix2d target_block =
        PixelFromNormalizedJacobian(camera, normalized[i]) * (errors.target_points_mm / depth_mm);
    for (int axis = 0; axis < 2; ++axis) {
      const int row = 2 * static_cast<int>(i) + axis;
      shifts.noise.emplace_back(row, row, errors.image_noise_px);
      shifts.distortion.emplace_back(row, 0, distortion * from_center(axis));
      shifts.principal_point.emplace_back(row, axis, -errors.principal_point_px(axis));
      shifts.focal.emplace_back(row, axis, -focal * from_center(axis));
      for (int c = 0; c < 2; ++c) shifts.target.emplace_back(row, 2 * static_cast<int>(i) + c, target_block(axis, c));
    }
  }
  return shifts;
}

Eigen::SparseMatrix<double> Sparse(int rows, int cols, const std::vector<Eigen::Triplet<double>>& entries) {
  Eigen::SparseMatrix<double> m(rows, cols);
  m.setFromTriplets(entries.begin(), entries.end());
  return m;
}

// The total of the independent sources (seed eq. 22: root sum of squares; worst case: sum); an
// error when any term is not finite.
Status AddTotal(std::vector<BudgetTerm>* terms) {
  BudgetTerm total;
  total.source = BudgetSource::kTotal;
  for (const BudgetTerm& term : *terms) {
    if (term.source == BudgetSource::kTargetPointsSeed) continue;  // not a sixth source
    total.first_order += term.first_order.cwiseAbs2();
    total.worst_case += term.worst_case;
  }
  total.first_order = total.first_order.cwiseSqrt();
  terms->push_back(total);
  for (const BudgetTerm& term : *terms) {
    if (!term.first_order.allFinite() || !term.worst_case.allFinite()) {
      return Status::Error(std::string("the ") + BudgetSourceName(term.source) +
                           " term is not finite: the error sizes are beyond any first-order budget");
    }
  }
  return Status::Ok();
}

StatusOr<Budget> ComputeBudgetOrThrow(Estimator estimator, const Intrinsics& camera,
                               const PlanarTarget& target, const Pose& camera_from_target,
                               const ErrorSources& errors) {
  if (Status s = camera.Validate(); !s.ok()) return s.WithContext("camera");
  if (Status s = errors.Validate(); !s.ok()) return s.WithContext("error sources");
  StatusOr<std::vector<Eigen::Vector2d>> normalized = NormalizedTargetImage(camera_from_target, target);
  if (!normalized.ok()) return normalized.status();
  // A budget for points the camera does not see is none.
  if (Status s = VisibleTargetAt(Visibility{}, camera, target, camera_from_target).status(); !s.ok()) return s;
  std::vector<Eigen::Vector2d> pixels;
  for (const Eigen::Vector2d& k : *normalized) pixels.push_back(PixelFromNormalized(camera, k));
  StatusOr<Matrix6Xd> sensitivity = PoseSensitivity(estimator, camera, target, pixels);
  if (!sensitivity.ok()) return sensitivity.status();
  const Matrix6Xd& s = *sensitivity;
  const int n = target.size();
  const PixelShifts shifts = ShiftsOfErrors(camera, errors, pixels, *normalized, camera_from_target.translation_mm(2));
  Budget budget;
  budget.estimator = estimator;
  budget.n_points = n;
  budget.target_points = n;
  budget.point_ids.resize(n);
  for (int i = 0; i < n; ++i) budget.point_ids[i] = i;
  budget.nominal_attitude = AttitudeFromRotation(camera_from_target.rotation);
  budget.nominal_translation_mm = camera_from_target.translation_mm;
  budget.terms = {
      Term(BudgetSource::kImageNoise, s, Sparse(2 * n, 2 * n, shifts.noise)),
      Term(BudgetSource::kDistortion, s, Sparse(2 * n, 1, shifts.distortion)),
      Term(BudgetSource::kPrincipalPoint, s, Sparse(2 * n, 2, shifts.principal_point)),
      Term(BudgetSource::kFocalLength, s, Sparse(2 * n, 2, shifts.focal)),
  };
  if (estimator == Estimator::kRefined) {
    // Exact: the residuals' own dependence on the target coordinates.
    StatusOr<RefinedSensitivity> lin = LinearizeRefinedPose(camera, target, camera_from_target);
    if (!lin.ok()) return lin.status();
    std::vector<Eigen::Triplet<double>> target_noise;
    for (int row = 0; row < 2 * n; ++row) target_noise.emplace_back(row, row, errors.target_points_mm);
    budget.terms.push_back(Term(BudgetSource::kTargetPoints, lin->target_points, Sparse(2 * n, 2 * n, target_noise)));
    budget.terms.push_back(Term(BudgetSource::kTargetPointsSeed, s, Sparse(2 * n, 2 * n, shifts.target)));
  } else {
    budget.terms.push_back(Term(BudgetSource::kTargetPoints, s, Sparse(2 * n, 2 * n, shifts.target)));
  }
  if (Status status = AddTotal(&budget.terms); !status.ok()) return status;
  return budget;
}

}  // namespace

StatusOr<Budget> ComputeBudget(Estimator estimator, const Intrinsics& camera,
                               const PlanarTarget& target, const Pose& camera_from_target,
                               const ErrorSources& errors) {
  return NoThrow("budget", [&]() -> StatusOr<Budget> {
    return ComputeBudgetOrThrow(estimator, camera, target, camera_from_target, errors);
  });
}

void SetIntrinsicErrorsFromCovariance(const Intrinsics& calibrated, const IntrinsicsCovariance& covariance,
                                      ErrorSources* errors) {
  auto sd = [&](int i) { return std::sqrt(std::max(0.0, covariance(i, i))); };
  errors->principal_point_px = Eigen::Vector2d(sd(2), sd(3));
  errors->focal_length_percent = 100.0 * std::max(sd(0) / calibrated.fx_px, sd(1) / calibrated.fy_px);
}

}  // namespace p4pcal
