// SPDX-License-Identifier: Apache-2.0
// The objectives of next_view.h: their names, parsing, validation and scores.
#include "calibration/next_view_internal.h"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <limits>
#include <sstream>
#include <string>
#include <vector>

#include "p4pcal/base/io.h"
#include "p4pcal/base/names.h"
#include "p4pcal/estimators/covariance.h"

namespace p4pcal {
namespace {

constexpr NamedValue<NextViewObjective> kObjectiveNames[] = {
    {NextViewObjective::kWorstProjection, "worst"},
    {NextViewObjective::kMeanProjection, "mean"},
    {NextViewObjective::kParameters, "parameters"},
    {NextViewObjective::kPose, "pose"},
};

constexpr double kInfinity = std::numeric_limits<double>::infinity();

}  // namespace

const char* NextViewObjectiveName(NextViewObjective objective) { return NameOf(kObjectiveNames, objective); }

const char* NextViewObjectiveUnit(NextViewObjective objective) {
  return objective == NextViewObjective::kWorstProjection || objective == NextViewObjective::kMeanProjection ? "px"
                                                                                                             : "ratio";
}

Status ParseNextViewObjective(const std::string& text, CameraModel model, NextViewOptions* options) {
  if (text == "worst" || text == "mean" || text == "pose") {
    options->objective = ParseName(kObjectiveNames, text, "objective").value();
    return Status::Ok();
  }
  const LensModel lens = LensOf(model);
  const std::vector<int> model_parameters = ModelParameters(model);
  options->objective = NextViewObjective::kParameters;
  options->parameters.clear();
  options->required_sigma.clear();
  std::stringstream in(text);
  for (std::string item; std::getline(in, item, ',');) {
    const size_t eq = item.find('=');
    const std::string name = item.substr(0, eq);
    const int index = IntrinsicParameterIndex(name);
    if (index < 0 || name != IntrinsicParameterName(index, lens) ||
        std::find(model_parameters.begin(), model_parameters.end(), index) == model_parameters.end()) {
      return Status::Error("objective: '" + name + "' is not worst, mean, pose or a parameter of the " +
                           CameraModelName(model) + " model");
    }
    double required = 0;
    if (eq != std::string::npos) {
      char* end = nullptr;
      const std::string value = item.substr(eq + 1);
      required = std::strtod(value.c_str(), &end);
      if (value.empty() || *end != '\0' || !(required > 0) || !std::isfinite(required)) {
        return Status::Error("objective: " + name + "'s required sigma must be a number > 0, got '" + value + "'");
      }
    }
    if (std::find(options->parameters.begin(), options->parameters.end(), index) != options->parameters.end()) {
      return Status::Error("objective: " + name + " is named twice");
    }
    options->parameters.push_back(index);
    options->required_sigma.push_back(required);
  }
  if (options->parameters.empty()) return Status::Error("objective: expected worst, mean, pose or parameter names");
  return Status::Ok();
}

Status NextViewOptions::Validate() const {
  if (!(range_mm >= 0) || !std::isfinite(range_mm)) return Status::Error("range_mm: must be >= 0 mm (0: the calibration's)");
  if (grid_cols < 1 || grid_rows < 1 || grid_cols > 1000 || grid_rows > 1000) {
    return Status::Error("grid: 1 to 1000 cells across and down");
  }
  if (!(margin_px >= 0) || !std::isfinite(margin_px)) return Status::Error("margin_px: must be >= 0 px");
  if (!(required_px >= 0) || !std::isfinite(required_px)) return Status::Error("required_px: must be >= 0 px (0: none)");
  if (objective == NextViewObjective::kParameters) {
    if (parameters.empty() || parameters.size() != required_sigma.size()) {
      return Status::Error("parameters: name at least one, each with a required sigma (0: its current one)");
    }
    for (double r : required_sigma) {
      if (!(r >= 0) || !std::isfinite(r)) return Status::Error("required_sigma: each must be >= 0 (0: the current sigma)");
    }
  }
  if (objective == NextViewObjective::kPose && pose_requirement.empty()) {
    return Status::Error("pose_requirement: the pose objective needs one (a required sigma per quantity)");
  }
  if (working_pose) {
    if (Status s = working_pose->Validate(); !s.ok()) return s.WithContext("working pose");
  }
  return Status::Ok();
}

Eigen::VectorXd ViewOutlook::StdDev(const std::vector<int>& parameters) const {
  Eigen::VectorXd s(parameters.size());
  for (size_t i = 0; i < parameters.size(); ++i) s(i) = std::sqrt(covariance(parameters[i], parameters[i]));
  return s;
}

}  // namespace p4pcal

namespace p4pcal::internal {
namespace {

// kPose's terms: the working pose and the pose's covariance from the pixel noise there.
Status PreparePose(const PlanarTarget& target, const Calibration& calibration, double range_mm,
                   const NextViewOptions& next, ObjectiveTerms* terms) {
  terms->camera = calibration.camera;
  terms->target = next.pose_target.points_mm.empty() ? target : next.pose_target;
  Eigen::Vector2d centre = Eigen::Vector2d::Zero();
  for (const Eigen::Vector2d& p : terms->target.points_mm) centre += p;
  centre /= std::max<size_t>(1, terms->target.points_mm.size());
  terms->working = next.working_pose ? *next.working_pose
                                     : Pose{Eigen::Matrix3d::Identity(), Eigen::Vector3d(-centre(0), -centre(1), range_mm)};
  StatusOr<std::vector<Eigen::Vector2d>> pixels = ProjectTarget(calibration.camera, terms->working, terms->target);
  if (!pixels.ok()) return pixels.status().WithContext("the working pose");
  for (size_t i = 0; i < pixels->size(); ++i) {
    const Eigen::Vector2d& q = (*pixels)[i];
    if (q(0) < -0.5 || q(1) < -0.5 || q(0) > calibration.camera.width_px - 0.5 || q(1) > calibration.camera.height_px - 0.5) {
      return Status::Error("the working pose: pose target point " + std::to_string(i) + " is outside the image, at (" +
                           FormatNumber(q(0), 5) + ", " + FormatNumber(q(1), 5) + ") px");
    }
  }
  StatusOr<PoseCovariance> noise = ComputePoseCovariance(calibration.camera, terms->target, *pixels, terms->working,
                                                         std::max(calibration.sigma_px, kMinPixelSigmaPx));
  if (!noise.ok()) return noise.status().WithContext("the working pose");
  terms->noise = noise->quantities;
  return Status::Ok();
}

}  // namespace

StatusOr<ObjectiveTerms> PrepareObjective(const PlanarTarget& target, const Calibration& calibration, double range_mm,
                                          const NextViewOptions& next) {
  ObjectiveTerms terms;
  if (next.objective == NextViewObjective::kParameters) {
    terms.required = true;
    for (size_t i = 0; i < next.parameters.size(); ++i) {
      const int k = next.parameters[i];
      const auto at = std::find(calibration.parameters.begin(), calibration.parameters.end(), k);
      const char* name = IntrinsicParameterName(k, calibration.camera.lens);
      if (at == calibration.parameters.end() || !calibration.free[at - calibration.parameters.begin()]) {
        return Status::Error(std::string("objective: ") + name + " is not estimated by this calibration (held or not in its model)");
      }
      const double now = std::sqrt(calibration.covariance(k, k));
      if (!(now > 0)) return Status::Error(std::string("objective: ") + name + " has no sigma (noise-free views?)");
      terms.reference_sigma.push_back(next.required_sigma[i] > 0 ? next.required_sigma[i] : now);
      terms.required = terms.required && next.required_sigma[i] > 0;
    }
  }
  if (next.objective == NextViewObjective::kPose) {
    if (Status s = PreparePose(target, calibration, range_mm, next, &terms); !s.ok()) return s;
  }
  return terms;
}

void ScoreOutlook(const NextViewOptions& next, const ObjectiveTerms& terms, ViewOutlook* outlook) {
  double objective = 0;
  bool met = false;
  switch (next.objective) {
    case NextViewObjective::kWorstProjection:
    case NextViewObjective::kMeanProjection: {
      double sum = 0;
      int n = 0;
      for (double s : outlook->projection_uncertainty.sigma_px) {
        if (std::isfinite(s)) sum += s, ++n;
      }
      objective = next.objective == NextViewObjective::kWorstProjection ? outlook->projection_uncertainty.Range().second
                                                                       : (n > 0 ? sum / n : kInfinity);
      met = next.required_px > 0 && objective <= next.required_px;
      break;
    }
    case NextViewObjective::kParameters:
      for (size_t i = 0; i < next.parameters.size(); ++i) {
        const int k = next.parameters[i];
        objective = std::max(objective, std::sqrt(outlook->covariance(k, k)) / terms.reference_sigma[i]);
      }
      met = terms.required && objective <= 1;
      break;
    case NextViewObjective::kPose: {
      StatusOr<Matrix6d> intrinsics = PropagateIntrinsicsCovariance(terms.camera, terms.target, terms.working, outlook->covariance);
      if (!intrinsics.ok()) {
        objective = kInfinity;
        break;
      }
      outlook->pose_sigmas = (terms.noise + *intrinsics).diagonal().cwiseMax(0.0).cwiseSqrt();
      for (int q = 0; q < 6; ++q) {
        const double required = next.pose_requirement.max_sigma(q);
        if (std::isfinite(required)) objective = std::max(objective, outlook->pose_sigmas(q) / required);
      }
      met = objective <= 1;
      break;
    }
  }
  outlook->objective = objective;
  outlook->met = met;
}

}  // namespace p4pcal::internal
