#include "p4pcal/estimator.h"

#include <sstream>

#include "p4pcal/closed_form.h"
#include "p4pcal/covariance.h"
#include "p4pcal/refine.h"
#include "p4pcal/pose.h"

namespace p4pcal {
namespace {

ClosedFormVariant VariantOf(Estimator estimator) {
  return estimator == Estimator::kPaper ? ClosedFormVariant::kPaper
                                        : ClosedFormVariant::kNearestRotation;
}

Status CheckCounts(const PlanarTarget& target, const std::vector<Eigen::Vector2d>& pixels) {
  if (static_cast<int>(pixels.size()) != target.size()) {
    return Status::Error("the target has " + std::to_string(target.size()) + " points but " +
                         std::to_string(pixels.size()) + " image points were given");
  }
  return Status::Ok();
}

}  // namespace

const char* EstimatorName(Estimator estimator) {
  switch (estimator) {
    case Estimator::kPaper: return "paper";
    case Estimator::kClosedForm: return "closed_form";
    case Estimator::kRefined: return "refined";
  }
  return "closed_form";
}

StatusOr<Estimator> ParseEstimator(const std::string& name) {
  for (Estimator e : {Estimator::kPaper, Estimator::kClosedForm, Estimator::kRefined}) {
    if (name == EstimatorName(e)) return e;
  }
  return Status::Error("unknown estimator '" + name + "' (known: paper, closed_form, refined)");
}

StatusOr<std::vector<Estimator>> ParseEstimatorList(const std::string& names) {
  std::vector<Estimator> estimators;
  std::stringstream stream(names);
  std::string name;
  while (std::getline(stream, name, ',')) {
    StatusOr<Estimator> e = ParseEstimator(name);
    if (!e.ok()) return e.status();
    estimators.push_back(*e);
  }
  if (estimators.empty()) return Status::Error("empty estimator list");
  return estimators;
}

Vector6d PoseEstimate::Quantities() const {
  Vector6d q;
  q << attitude.Vector(), translation_mm;
  return q;
}

StatusOr<PoseEstimate> EstimatePose(Estimator estimator, const Intrinsics& camera,
                                    const PlanarTarget& target,
                                    const std::vector<Eigen::Vector2d>& pixels) {
  if (Status s = CheckCounts(target, pixels); !s.ok()) return s;
  StatusOr<std::vector<Eigen::Vector2d>> normalized = NormalizedFromPixels(camera, pixels);
  if (!normalized.ok()) return normalized.status();
  StatusOr<ClosedFormSolution> solution =
      SolveClosedForm(VariantOf(estimator), target, *normalized);
  if (!solution.ok()) return solution.status();
  PoseEstimate estimate;
  estimate.estimator = estimator;
  estimate.rotation = solution->rotation;
  estimate.translation_mm = solution->translation_mm;
  if (estimator == Estimator::kRefined) {
    StatusOr<RefinedPose> refined = RefinePose(camera, target, pixels,
                                               {solution->rotation, solution->translation_mm});
    if (!refined.ok()) return refined.status();
    estimate.rotation = refined->camera_from_target.rotation;
    estimate.translation_mm = refined->camera_from_target.translation_mm;
  }
  estimate.attitude = AttitudeFromRotation(estimate.rotation);
  estimate.condition_number = solution->condition_number;
  return estimate;
}

StatusOr<Matrix6Xd> PoseSensitivity(Estimator estimator, const Intrinsics& camera,
                                    const PlanarTarget& target,
                                    const std::vector<Eigen::Vector2d>& pixels) {
  if (estimator == Estimator::kRefined) {
    StatusOr<PoseEstimate> estimate = EstimatePose(estimator, camera, target, pixels);
    if (!estimate.ok()) return estimate.status();
    StatusOr<RefinedSensitivity> lin = LinearizeRefinedPose(
        camera, target, {estimate->rotation, estimate->translation_mm});
    if (!lin.ok()) return lin.status();
    return lin->pixels;
  }
  if (Status s = CheckCounts(target, pixels); !s.ok()) return s;
  StatusOr<std::vector<Eigen::Vector2d>> normalized = NormalizedFromPixels(camera, pixels);
  if (!normalized.ok()) return normalized.status();
  // Validates the geometry before differentiating.
  if (StatusOr<ClosedFormSolution> s = SolveClosedForm(VariantOf(estimator), target, *normalized);
      !s.ok()) {
    return s.status();
  }
  const Matrix6Xd d_quantities_d_k = ClosedFormSensitivity(VariantOf(estimator), target, *normalized);
  // Chain rule through the undistortion: dk/dx = (dx/dk)^-1 per point.
  Matrix6Xd sensitivity(6, 2 * target.size());
  for (int i = 0; i < target.size(); ++i) {
    const Eigen::Matrix2d d_k_d_pixel =
        PixelFromNormalizedJacobian(camera, (*normalized)[i]).inverse();
    sensitivity.middleCols<2>(2 * i) = d_quantities_d_k.middleCols<2>(2 * i) * d_k_d_pixel;
  }
  return sensitivity;
}

}  // namespace p4pcal
