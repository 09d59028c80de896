// SPDX-License-Identifier: Apache-2.0
#include "p4pcal/analysis/rig_budget.h"

#include <cmath>
#include <string>
#include <vector>

#include <Eigen/Eigenvalues>

#include "p4pcal/analysis/triangulate.h"
#include "p4pcal/base/attitude.h"
#include "p4pcal/base/io.h"
#include "analysis/trial_noise.h"
#include "base/parallel.h"

namespace p4pcal {
namespace {

// "camera.parameter" split at its last dot.
std::string PointText(const Eigen::Vector3d& p) {
  return "(" + FormatNumber(p(0), 6) + ", " + FormatNumber(p(1), 6) + ", " + FormatNumber(p(2), 6) + ") mm";
}

// Each point's exact pixels in every camera that sees it (in front, inside its image).
StatusOr<std::vector<RigObservation>> ExactObservations(const RigCalibration& rig, const std::vector<Eigen::Vector3d>& points_mm) {
  std::vector<RigObservation> out;
  for (size_t i = 0; i < points_mm.size(); ++i) {
    int seen = 0;
    for (size_t c = 0; c < rig.names.size(); ++c) {
      const Eigen::Vector3d x = rig.camera_from_reference[c].Apply(points_mm[i]);
      const Intrinsics& k = rig.intrinsics[c];
      Eigen::Vector2d px;
      if (!(x(2) > 0) || !PixelFromCamera(k, x, &px) || px(0) < 0 || px(1) < 0 || px(0) > k.width_px || px(1) > k.height_px) continue;
      out.push_back({"p" + std::to_string(i), rig.names[c], px});
      ++seen;
    }
    if (seen < 2) {
      return Status::Error("working point " + std::to_string(i + 1) + " " + PointText(points_mm[i]) + ": seen by " +
                           std::to_string(seen) + " of the rig's cameras (in front, in the image): a point needs two");
    }
  }
  return out;
}

// The rig with its parameters moved by `delta` (in parameter_names' order): a rotation vector's
// components and the intrinsics additively, as the covariance states them.
RigCalibration Perturbed(const RigCalibration& rig, const Eigen::VectorXd& delta) {
  RigCalibration out;
  // What Triangulate reads; not the cameras' own calibrations or the frames (a copy per trial).
  out.names = rig.names;
  out.intrinsics = rig.intrinsics;
  out.camera_from_reference = rig.camera_from_reference;
  out.parameter_names = rig.parameter_names;
  out.covariance = rig.covariance;
  out.sigma_px = rig.sigma_px;
  for (size_t c = 0; c < rig.names.size(); ++c) {  // the warp is no part of a triangulation
    const std::vector<int> columns = rig.CameraParameterColumns(static_cast<int>(c));
    Eigen::VectorXd parameters = CameraParameterVector(rig.intrinsics[c]);
    for (size_t i = 0; i < columns.size(); ++i) {
      if (columns[i] >= 0) parameters(i) += delta(columns[i]);
    }
    SetCameraParameterVector(parameters, &out.intrinsics[c]);
    Vector6d pose;
    pose << RvecFromRotation(rig.camera_from_reference[c].rotation), rig.camera_from_reference[c].translation_mm;
    for (int i = 0; i < 6; ++i) {
      const int k = rig.ParameterIndex(rig.names[c] + "." + kRigPoseNames[i]);
      if (k >= 0) pose(i) += delta(k);
    }
    out.camera_from_reference[c] = {RotationFromRvec(pose.head<3>()), pose.tail<3>()};
  }
  return out;
}

}  // namespace

StatusOr<RigCalibration> DesignRig(const SystemDesign& design) {
  if (!design.rig) return Status::Error("the design has no rig section (docs/config.md, rig:)");
  const RigDesign& d = *design.rig;
  RigCalibration rig;
  rig.names = {"reference"};
  rig.names.insert(rig.names.end(), d.names.begin(), d.names.end());
  rig.camera_from_reference = {Pose{}};
  rig.camera_from_reference.insert(rig.camera_from_reference.end(), d.camera_from_reference.begin(), d.camera_from_reference.end());
  const Intrinsics& k = design.camera;
  const double f = design.errors.focal_length_percent / 100;
  const Eigen::Vector2d& pp = design.errors.principal_point_px;
  std::vector<double> variances;
  for (size_t c = 0; c < rig.names.size(); ++c) {
    rig.intrinsics.push_back(k);
    const double intrinsic_sigma[4] = {f * k.fx_px, f * k.fy_px, pp(0), pp(1)};
    for (int i = 0; i < 4; ++i) {
      rig.parameter_names.push_back(rig.names[c] + "." + IntrinsicParameterName(i, k.lens));
      variances.push_back(intrinsic_sigma[i] * intrinsic_sigma[i]);
    }
  }
  const double rotation_rad = d.rotation_sigma_deg * M_PI / 180;
  for (size_t c = 1; c < rig.names.size(); ++c) {
    for (int i = 0; i < 6; ++i) {
      rig.parameter_names.push_back(rig.names[c] + "." + kRigPoseNames[i]);
      const double sigma = i < 3 ? rotation_rad : d.translation_sigma_mm;
      variances.push_back(sigma * sigma);
    }
  }
  rig.covariance = Eigen::Map<const Eigen::VectorXd>(variances.data(), static_cast<Eigen::Index>(variances.size())).asDiagonal();
  rig.sigma_px = design.errors.image_noise_px;
  rig.shared_frames = Eigen::MatrixXi::Zero(static_cast<Eigen::Index>(rig.names.size()), static_cast<Eigen::Index>(rig.names.size()));
  return rig;
}

namespace {

// The budget at `points_mm`, whose exact pixels are `observations` (ExactObservations).
StatusOr<std::vector<RigPointBudget>> BudgetAt(const RigCalibration& rig, const std::vector<Eigen::Vector3d>& points_mm,
                                               const std::vector<RigObservation>& observations, double image_noise_px) {
  if (!(image_noise_px > 0) || !std::isfinite(image_noise_px)) {
    return Status::Error("image noise: expected a positive number of px, got " + FormatNumber(image_noise_px, 6));
  }
  TriangulateOptions options;
  options.observation_sigma_px = image_noise_px;
  StatusOr<Triangulation> t = Triangulate(rig, observations, options);
  if (!t.ok()) return t.status();
  // The covariance of the intrinsics alone (a splined lens's knots with them; every other row and
  // column zero).
  std::vector<bool> intrinsic(rig.parameter_names.size(), false);
  for (size_t c = 0; c < rig.names.size(); ++c) {
    for (int k : rig.CameraParameterColumns(static_cast<int>(c))) {
      if (k >= 0) intrinsic[k] = true;
    }
  }
  Eigen::MatrixXd intrinsics_only = rig.covariance;
  for (size_t k = 0; k < rig.parameter_names.size(); ++k) {
    if (intrinsic[k]) continue;
    intrinsics_only.row(k).setZero();
    intrinsics_only.col(k).setZero();
  }
  std::vector<RigPointBudget> out;
  for (size_t i = 0; i < points_mm.size(); ++i) {
    const TriangulatedPoint& p = t->points[i];
    RigPointBudget b;
    b.point_mm = points_mm[i];
    b.n_cameras = p.n_cameras;
    b.image_noise = p.observation_covariance;
    b.intrinsics = p.calibration_sensitivity * intrinsics_only * p.calibration_sensitivity.transpose();
    b.extrinsics = p.calibration_covariance - b.intrinsics;
    out.push_back(b);
  }
  return out;
}

}  // namespace

StatusOr<std::vector<RigPointBudget>> ComputeRigBudget(const RigCalibration& rig, const std::vector<Eigen::Vector3d>& points_mm,
                                                       double image_noise_px) {
  StatusOr<std::vector<RigObservation>> observations = ExactObservations(rig, points_mm);
  if (!observations.ok()) return observations.status();
  return BudgetAt(rig, points_mm, *observations, image_noise_px);
}

StatusOr<std::vector<RigPointBudget>> ComputeRigBudget(const SystemDesign& design) {
  StatusOr<RigCalibration> rig = DesignRig(design);
  if (!rig.ok()) return rig.status();
  return ComputeRigBudget(*rig, design.rig->points_mm, design.errors.image_noise_px);
}

StatusOr<RigBudgetInput> RigBudgetInputOf(const SystemDesign& design, const RigCalibration* measured) {
  RigBudgetInput in;
  in.points_mm = design.rig ? design.rig->points_mm : std::vector<Eigen::Vector3d>{design.translation_mm};
  in.image_noise_px = design.errors.image_noise_px;
  if (measured != nullptr) {
    in.rig = *measured;
    return in;
  }
  StatusOr<RigCalibration> rig = DesignRig(design);
  if (!rig.ok()) return rig.status();
  in.rig = std::move(*rig);
  return in;
}

Status RigSimulationOptions::Validate() const {
  if (trials < 2 || trials > 10000000) return Status::Error("trials: expected 2 to 10^7, got " + std::to_string(trials));
  return run.Validate();
}

StatusOr<std::vector<RigPointSimulation>> SimulateRigBudget(const RigCalibration& rig, const std::vector<Eigen::Vector3d>& points_mm,
                                                            double image_noise_px, const RigSimulationOptions& options) {
  if (Status s = options.Validate(); !s.ok()) return s;
  StatusOr<std::vector<RigObservation>> exact = ExactObservations(rig, points_mm);
  if (!exact.ok()) return exact.status();
  StatusOr<std::vector<RigPointBudget>> budget = BudgetAt(rig, points_mm, *exact, image_noise_px);
  if (!budget.ok()) return budget.status();
  // C = V D V^T: a draw V sqrt(D) z (a covariance with zero rows, a held term, is semidefinite).
  const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eigen(rig.covariance);
  const Eigen::MatrixXd root = eigen.eigenvectors() * eigen.eigenvalues().cwiseMax(0).cwiseSqrt().asDiagonal();
  const size_t n = points_mm.size();
  std::vector<Eigen::Vector3d> errors(static_cast<size_t>(options.trials) * n, Eigen::Vector3d::Constant(NAN));
  internal::ParallelFor(options.trials, options.run, [&](int trial) {
    internal::TrialNoise noise(internal::SplitMix(options.seed ^ internal::SplitMix(static_cast<uint64_t>(trial))));
    Eigen::VectorXd z(root.cols());
    for (Eigen::Index i = 0; i < z.size(); ++i) z(i) = noise.Gaussian();
    const RigCalibration erring = Perturbed(rig, root * z);
    std::vector<RigObservation> observed = *exact;
    for (RigObservation& o : observed) o.pixel_px += image_noise_px * Eigen::Vector2d(noise.Gaussian(), noise.Gaussian());
    TriangulateOptions triangulate;
    triangulate.observation_sigma_px = image_noise_px;
    const StatusOr<Triangulation> t = Triangulate(erring, observed, triangulate);
    if (!t.ok()) return;  // left NaN: counted out below
    for (size_t i = 0; i < n; ++i) errors[trial * n + i] = t->points[i].position_mm - points_mm[i];
  });
  if (options.run.cancelled()) return Status::Interrupted("rig simulation interrupted");
  std::vector<RigPointSimulation> out(n);
  for (size_t i = 0; i < n; ++i) {
    Eigen::Vector3d sum_sq = Eigen::Vector3d::Zero();
    for (int trial = 0; trial < options.trials; ++trial) {
      const Eigen::Vector3d& e = errors[trial * n + i];
      if (!e.allFinite()) continue;
      sum_sq += e.cwiseProduct(e);
      ++out[i].trials;
    }
    out[i].point_mm = points_mm[i];
    out[i].predicted_sigma_mm = (*budget)[i].Sigma((*budget)[i].Total());
    out[i].rms_mm = (sum_sq / std::max(out[i].trials, 1)).cwiseSqrt();
  }
  return out;
}

}  // namespace p4pcal
