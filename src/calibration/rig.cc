// SPDX-License-Identifier: Apache-2.0
// A rig's calibration (rig.h): each camera's own, the start along the cameras' shared frames, the
// joint solve and its covariance (rig_solve.cc).
#include "p4pcal/calibration/rig.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <string>
#include <unordered_map>
#include <vector>

#include <Eigen/Dense>
#include <ceres/jet.h>
#include <ceres/rotation.h>

#include "p4pcal/base/attitude.h"
#include "p4pcal/base/io.h"
#include "p4pcal/calibration/calibrate.h"
#include "calibration/calibrate_internal.h"
#include "calibration/rig_internal.h"

namespace p4pcal {
namespace {

using internal::kPose;
using PoseParameters = std::array<double, kPose>;

Pose PoseOf(const PoseParameters& p) {
  return {RotationFromRvec(Eigen::Vector3d(p[0], p[1], p[2])), Eigen::Vector3d(p[3], p[4], p[5])};
}

Status CheckRigInputs(const std::vector<RigCamera>& cameras, const RigOptions& options) {
  if (Status s = options.Validate(); !s.ok()) return s;
  if (cameras.size() < 2) return Status::Error("a rig needs two or more cameras, got " + std::to_string(cameras.size()));
  for (size_t c = 0; c < cameras.size(); ++c) {
    const RigCamera& camera = cameras[c];
    if (Status s = CheckRigCameraName(camera.name); !s.ok()) return s.WithContext("camera " + std::to_string(c + 1));
    for (size_t d = 0; d < c; ++d) {
      if (cameras[d].name == camera.name) return Status::Error("camera " + camera.name + ": the name is used twice");
    }
    if (camera.frames.size() != camera.views.size()) {
      return Status::Error("camera " + camera.name + ": " + std::to_string(camera.views.size()) + " views but " +
                           std::to_string(camera.frames.size()) + " frames");
    }
    std::map<std::string, size_t> seen;
    for (size_t v = 0; v < camera.frames.size(); ++v) {
      if (camera.frames[v].empty()) return Status::Error("camera " + camera.name + ": view " + camera.views[v].name + " has no frame");
      if (!seen.emplace(camera.frames[v], v).second) {
        return Status::Error("camera " + camera.name + ": frame " + camera.frames[v] + " twice (" +
                             camera.views[seen[camera.frames[v]]].name + ", " + camera.views[v].name + ")");
      }
    }
    if (camera.prior && camera.options.model == CameraModel::kSplined) {
      return Status::Error("camera " + camera.name + ": a prior on a splined lens is not supported (its knots have "
                           "no prior yet): hold its intrinsics or leave them free");
    }
    if (camera.prior) {
      const IntrinsicsCovariance& p = camera.prior_covariance;
      if (camera.prior->lens != LensOf(camera.options.model)) {
        return Status::Error("camera " + camera.name + ": the prior's lens is not the " +
                             CameraModelName(camera.options.model) + " model's");
      }
      if (!p.allFinite() || !p.isApprox(p.transpose(), 1e-9) || (p.diagonal().array() < 0).any() ||
          p.diagonal().maxCoeff() <= 0) {
        return Status::Error("camera " + camera.name + ": the prior's covariance is not a covariance (symmetric, "
                             "a positive diagonal where a parameter is free)");
      }
    }
    if (camera.options.board_warp != cameras[0].options.board_warp) {
      return Status::Error("camera " + camera.name + ": the board warp is fitted for some cameras and not others (one board, one warp)");
    }
  }
  return Status::Ok();
}

// The frames the cameras' own calibrations used, by name; per camera and problem view its frame.
std::vector<std::string> UsedFrames(const std::vector<RigCamera>& cameras, const std::vector<Calibration>& own,
                                    internal::RigProblem* rig) {
  std::vector<std::string> names;
  for (size_t c = 0; c < cameras.size(); ++c) {
    for (int input : own[c].state->problem.view) names.push_back(cameras[c].frames[input]);
  }
  std::sort(names.begin(), names.end());
  names.erase(std::unique(names.begin(), names.end()), names.end());
  for (size_t c = 0; c < cameras.size(); ++c) {
    rig->cameras.push_back(own[c].state->problem);
    std::vector<int> frames;
    for (int input : own[c].state->problem.view) {
      frames.push_back(static_cast<int>(std::lower_bound(names.begin(), names.end(), cameras[c].frames[input]) - names.begin()));
    }
    rig->frame_of_view.push_back(frames);
  }
  return names;
}

// The globals' information with the frames marginalised (S), what it determines (Observe, below
// 1e-12 rounding rather than information, as one camera's) and the covariance sigma^2 S^-1, sigma
// from the residuals' degrees of freedom: a splined lens's knots count as the share of them the
// regularisation leaves to the data (RegularizedShare).
StatusOr<internal::RigInformation> FillCovariance(const internal::RigProblem& rig, double fixed_sigma_px,
                                                  RigCalibration* out) {
  RigCalibration& result = *out;
  StatusOr<internal::RigInformation> information = internal::RigInformationOf(rig, result.names);
  if (!information.ok()) return information;
  StatusOr<Eigen::MatrixXd> schur = information->Schur();
  if (!schur.ok()) return schur.status();
  const Eigen::VectorXd scale = schur->diagonal().cwiseMax(1e-300).cwiseSqrt().cwiseInverse();
  const internal::Observability o = internal::Observe(scale.asDiagonal() * *schur * scale.asDiagonal());
  if (!o.determined || !(o.conditioning > 1e-12)) {
    std::string names;
    for (int i = 0; i < o.weakest.size(); ++i) {
      if (std::abs(o.weakest(i)) > 0.25) names += (names.empty() ? "" : ", ") + information->names[i];
    }
    return Status::Undetermined("the rig's frames do not determine " + names + " (conditioning " +
                                FormatNumber(o.conditioning, 2) + ")");
  }
  const Eigen::MatrixXd inverse = o.inverse.size() == 0 ? internal::SymmetricInverse(*schur)
                                                        : Eigen::MatrixXd(scale.asDiagonal() * o.inverse * scale.asDiagonal());
  result.information_conditioning = o.conditioning;
  result.parameter_names = information->names;
  result.ssr = information->ssr;
  result.n_points = rig.NumPoints();
  const double globals = static_cast<double>(result.parameter_names.size()) - internal::RegularizedShare(inverse, information->regularization);
  result.n_parameters = static_cast<int>(std::lround(globals)) + kPose * static_cast<int>(result.frames.size());
  result.degrees_of_freedom = 2 * result.n_points - result.n_parameters;
  if (fixed_sigma_px > 0) {
    result.sigma_px = fixed_sigma_px;
  } else {
    if (result.degrees_of_freedom <= 0) return Status::Error("cannot estimate the pixel sigma: no degrees of freedom");
    result.sigma_px = std::sqrt(result.ssr / result.degrees_of_freedom);
    result.sigma_estimated = true;
  }
  result.covariance = result.sigma_px * result.sigma_px * inverse;
  return information;
}

// The intrinsics held (RigOptions::hold_intrinsics) or their priors (RigCamera::prior) into the
// joint problem; the pixel sigma fixed before the solve (0: estimated after it).
double HoldOrPriors(const std::vector<RigCamera>& cameras, const RigOptions& options, const std::vector<Calibration>& own,
                    internal::RigProblem* rig, RigCalibration* result) {
  double ssr = 0, dof = 0;
  bool priors = false;
  for (size_t c = 0; c < cameras.size(); ++c) {
    ssr += own[c].ssr;
    dof += own[c].degrees_of_freedom;
    priors = priors || cameras[c].prior.has_value();
  }
  const double sigma = options.pixel_sigma_px > 0 ? options.pixel_sigma_px : priors && dof > 0 ? std::sqrt(ssr / dof) : 0.0;
  rig->hold_knots = options.hold_intrinsics;
  rig->prior_mean.assign(cameras.size(), IntrinsicParameters{});
  rig->prior_information.assign(cameras.size(), Eigen::Matrix<double, internal::kIntr, internal::kIntr>::Zero());
  for (size_t c = 0; c < cameras.size(); ++c) {
    internal::Problem& camera = rig->cameras[c];
    if (options.hold_intrinsics) {
      if (cameras[c].prior) {
        const IntrinsicParameters p = cameras[c].prior->Parameters();
        std::copy(p.begin(), p.end(), camera.intrinsics.begin());
      }
      camera.free.assign(camera.free.size(), false);
      continue;
    }
    if (!cameras[c].prior) continue;
    std::vector<int> free;
    for (int i = 0; i < internal::kIntr; ++i) {
      camera.free[i] = camera.free[i] && cameras[c].prior_covariance(i, i) > 0;
      if (camera.free[i]) free.push_back(i);
    }
    Eigen::MatrixXd block(free.size(), free.size());
    for (size_t a = 0; a < free.size(); ++a) {
      for (size_t b = 0; b < free.size(); ++b) block(a, b) = cameras[c].prior_covariance(free[a], free[b]);
    }
    const Eigen::MatrixXd information = internal::SymmetricInverse(block);
    rig->prior_mean[c] = cameras[c].prior->Parameters();
    for (size_t a = 0; a < free.size(); ++a) {
      for (size_t b = 0; b < free.size(); ++b) rig->prior_information[c](free[a], free[b]) = sigma * sigma * information(a, b);
    }
  }
  if (options.hold_intrinsics) {
    result->conditional = true;
    result->note = "the intrinsics were held exactly: the poses' sigmas are conditional on them and ignore their "
                   "uncertainty (give each camera's intrinsics as a prior instead)";
  }
  return sigma;
}

StatusOr<RigCalibration> CalibrateRigOrError(const PlanarTarget& target, const std::vector<RigCamera>& cameras,
                                             const RigOptions& options) {
  if (Status s = CheckRigInputs(cameras, options); !s.ok()) return s;
  RigCalibration result;
  const size_t n = cameras.size();
  for (size_t c = 0; c < n; ++c) {
    result.names.push_back(cameras[c].name);
    CalibrateOptions own = cameras[c].options;
    own.run = options.run;
    if (cameras[c].prior) {
      own.initial = *cameras[c].prior;
      own.initial->width_px = cameras[c].width_px;
      own.initial->height_px = cameras[c].height_px;
    }
    own.run.progress = nullptr;
    StatusOr<Calibration> calibration = Calibrate(target, cameras[c].width_px, cameras[c].height_px, cameras[c].views, own);
    if (!calibration.ok()) return calibration.status().WithContext("camera " + cameras[c].name);
    result.cameras.push_back(std::move(*calibration));
    options.run.Report(static_cast<long long>(c + 1), static_cast<long long>(n + 1));
  }
  internal::RigProblem rig;
  result.frames = UsedFrames(cameras, result.cameras, &rig);
  rig.reference_from_target.resize(result.frames.size());
  result.shared_frames = Eigen::MatrixXi::Zero(n, n);
  for (size_t a = 0; a < n; ++a) {
    for (size_t b = 0; b < n; ++b) {
      for (int fa : rig.frame_of_view[a]) {
        result.shared_frames(a, b) += static_cast<int>(std::count(rig.frame_of_view[b].begin(), rig.frame_of_view[b].end(), fa));
      }
    }
  }
  if (Status s = internal::StartRig(cameras, target, result.shared_frames, &rig); !s.ok()) return s;
  const double fixed_sigma = HoldOrPriors(cameras, options, result.cameras, &rig, &result);
  rig.board_warp = cameras[0].options.board_warp;
  rig.warp = rig.cameras[0].warp;
  const internal::SolveSummary solved =
      internal::SolveRig(&rig, result.names, options.max_iterations, options.run.threads, options.run.cancel);
  if (options.run.cancelled()) return Status::Interrupted("the rig's calibration was cancelled");
  if (!solved.usable) return Status::Error("the rig's joint solve failed: " + solved.message);
  result.iterations = solved.iterations;
  options.run.Report(static_cast<long long>(n + 1), static_cast<long long>(n + 1));
  StatusOr<internal::RigInformation> information = FillCovariance(rig, fixed_sigma, &result);
  if (!information.ok()) return information.status();
  result.rms_px = std::sqrt(result.ssr / result.n_points);
  for (size_t c = 0; c < n; ++c) {
    result.intrinsics.push_back(rig.cameras[c].Camera(cameras[c].width_px, cameras[c].height_px));
    result.camera_from_reference.push_back(PoseOf(rig.camera_from_reference[c]));
    result.camera_rms_px.push_back(std::sqrt(information->camera_ssr[c] / std::max(1, information->camera_points[c])));
  }
  for (const PoseParameters& p : rig.reference_from_target) result.reference_from_target.push_back(PoseOf(p));
  result.board_warp_mm = Eigen::Vector2d(rig.warp[0], rig.warp[1]);
  return result;
}

}  // namespace

Status RigOptions::Validate() const {
  if (max_iterations < 1) return Status::Error("max_iterations must be at least 1, got " + std::to_string(max_iterations));
  if (!std::isfinite(pixel_sigma_px) || pixel_sigma_px < 0) {
    return Status::Error("pixel_sigma_px must be 0 (estimated) or a positive number of px");
  }
  return run.Validate();
}

int RigCalibration::CameraIndex(const std::string& name) const {
  const auto at = std::find(names.begin(), names.end(), name);
  return at == names.end() ? -1 : static_cast<int>(at - names.begin());
}

int RigCalibration::ParameterIndex(const std::string& name) const {
  const auto at = std::find(parameter_names.begin(), parameter_names.end(), name);
  return at == parameter_names.end() ? -1 : static_cast<int>(at - parameter_names.begin());
}

Matrix6d RigCalibration::PoseCovariance(int c) const {
  const int first = c > 0 && c < static_cast<int>(names.size()) ? ParameterIndex(names[c] + ".rx") : -1;
  if (first < 0) return Matrix6d::Zero();
  return covariance.block<6, 6>(first, first);
}

double RigCalibration::Baseline(int c) const { return camera_from_reference[c].translation_mm.norm(); }

double RigCalibration::BaselineStdDev(int c) const {
  const double b = Baseline(c);
  if (b <= 0) return 0.0;
  const Eigen::Vector3d g = camera_from_reference[c].translation_mm / b;
  return std::sqrt(g.dot(PoseCovariance(c).bottomRightCorner<3, 3>() * g));
}

Eigen::Vector3d RigCalibration::Centre(int c) const {
  const Pose& p = camera_from_reference[c];
  return -p.rotation.transpose() * p.translation_mm;
}

Eigen::Matrix3d RigCalibration::CentreCovariance(int c) const {
  // C = -R(r)^T t = -(rotation by -r)(t), differentiated by Jets in (r, t), the covariance's order.
  using Jet = ceres::Jet<double, 6>;
  const Eigen::Vector3d r = RvecFromRotation(camera_from_reference[c].rotation);
  Jet minus_r[3], t[3], centre[3];
  for (int i = 0; i < 3; ++i) {
    minus_r[i] = -Jet(r(i), i);
    t[i] = Jet(camera_from_reference[c].translation_mm(i), 3 + i);
  }
  ceres::AngleAxisRotatePoint(minus_r, t, centre);
  Eigen::Matrix<double, 3, 6> j;
  for (int i = 0; i < 3; ++i) j.row(i) = -centre[i].v.transpose();
  return j * PoseCovariance(c) * j.transpose();
}

std::vector<int> RigCalibration::CameraParameterColumns(int c) const {
  // The camera's parameters by name in one pass over parameter_names (a splined lens has thousands:
  // ParameterIndex per entry would be quadratic, and the rig budget's Monte Carlo asks per trial).
  const std::string prefix = names[c] + ".";
  std::unordered_map<std::string, int> index;
  for (size_t k = 0; k < parameter_names.size(); ++k) {
    if (parameter_names[k].compare(0, prefix.size(), prefix) == 0) index.emplace(parameter_names[k].substr(prefix.size()), static_cast<int>(k));
  }
  const Intrinsics& camera = intrinsics[c];
  const int n_knots = camera.spline ? static_cast<int>(camera.spline->knots.size()) : 0;
  std::vector<int> columns;
  for (int i = 0; i < kNumIntrinsicParameters + n_knots; ++i) {
    const auto at = index.find(i < kNumIntrinsicParameters ? IntrinsicParameterName(i, camera.lens)
                                                           : camera.spline->model.KnotName(i - kNumIntrinsicParameters));
    columns.push_back(at == index.end() ? -1 : at->second);
  }
  return columns;
}

bool RigCalibration::RotationAbsorbedByLens(int c) const {
  auto knots_estimated = [this](int camera) {
    const std::vector<int> columns = CameraParameterColumns(camera);
    return std::any_of(columns.begin() + kNumIntrinsicParameters, columns.end(), [](int k) { return k >= 0; });
  };
  return c > 0 && c < static_cast<int>(names.size()) && (knots_estimated(c) || knots_estimated(0));
}

CameraCalibrationInfo RigCalibration::CameraInfo(int c) const {
  CameraCalibrationInfo info = cameras[c].Info();
  info.avg_reprojection_error_px = camera_rms_px[c];
  info.pixel_sigma_px = sigma_px;
  const std::vector<int> columns = CameraParameterColumns(c);
  auto covariance_of = [&](int a, int b) { return a >= 0 && b >= 0 ? covariance(a, b) : 0.0; };
  const int n = static_cast<int>(info.intrinsics_names.size());
  for (int i = 0; i < n; ++i) {
    for (int j = 0; j < n; ++j) {
      info.intrinsics_covariance(i, j) = covariance_of(ParameterIndex(names[c] + "." + info.intrinsics_names[i]),
                                                       ParameterIndex(names[c] + "." + info.intrinsics_names[j]));
    }
  }
  const int k = static_cast<int>(columns.size()) - kNumIntrinsicParameters;
  info.knots_covariance.resize(k, k);
  for (int i = 0; i < k; ++i) {
    for (int j = 0; j < k; ++j) info.knots_covariance(i, j) = covariance_of(columns[kNumIntrinsicParameters + i], columns[kNumIntrinsicParameters + j]);
  }
  return info;
}

Status CheckRigCameraName(const std::string& name) {
  const bool first_ok = !name.empty() && (std::isalpha(static_cast<unsigned char>(name[0])) || name[0] == '_');
  const bool rest_ok = std::all_of(name.begin(), name.end(), [](char ch) {
    return std::isalnum(static_cast<unsigned char>(ch)) || ch == '_' || ch == '-';
  });
  if (first_ok && rest_ok) return Status::Ok();
  return Status::Error("camera name '" + name + "': letters, digits, _ and - only, a letter or _ first (it is a key of the rig file)");
}

StatusOr<RigCalibration> CalibrateRig(const PlanarTarget& target, const std::vector<RigCamera>& cameras,
                                      const RigOptions& options) {
  return NoThrow("rig calibration", [&]() -> StatusOr<RigCalibration> { return CalibrateRigOrError(target, cameras, options); });
}

}  // namespace p4pcal
