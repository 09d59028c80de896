// SPDX-License-Identifier: Apache-2.0
#include "p4pcal/calibration/calibration.h"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <string>
#include <vector>

#include "p4pcal/base/io.h"
#include "p4pcal/base/names.h"
#include "p4pcal/estimators/refine.h"

namespace p4pcal {

constexpr NamedValue<CameraModel> kCameraModelNames[] = {
    {CameraModel::kPinhole, "pinhole"},
    {CameraModel::kOpenCv4, "opencv4"},
    {CameraModel::kOpenCv5, "opencv5"},
    {CameraModel::kOpenCv8, "opencv8"},
    {CameraModel::kKb4, "kb4"},
    {CameraModel::kDs, "ds"},
    {CameraModel::kSplined, "splined"},
};

const char* CameraModelName(CameraModel value) { return NameOf(kCameraModelNames, value); }

StatusOr<CameraModel> ParseCameraModel(const std::string& name, SplinedModel* splined) {
  if (name == "fisheye") return CameraModel::kKb4;  // OpenCV's name for it (cv::fisheye)
  if (name.rfind("splined:", 0) == 0) {
    SplinedModel m;
    char tail = 0;
    if (std::sscanf(name.c_str(), "splined:%d:%d:%d:%lf%c", &m.order, &m.nx, &m.ny, &m.fov_x_deg, &tail) != 4) {
      return Status::Error("camera model '" + name + "': a splined grid is splined:ORDER:NX:NY:FOV_DEG, e.g. splined:3:30:20:170");
    }
    if (Status s = m.Validate(); !s.ok()) return s.WithContext("camera model '" + name + "'");
    if (splined != nullptr) *splined = m;
    return CameraModel::kSplined;
  }
  return ParseName(kCameraModelNames, name, "camera model");
}

LensModel LensOf(CameraModel model) {
  if (model == CameraModel::kKb4) return LensModel::kKannalaBrandt;
  if (model == CameraModel::kDs) return LensModel::kDoubleSphere;
  if (model == CameraModel::kSplined) return LensModel::kSplined;
  return LensModel::kBrownConrady;
}

std::vector<int> ModelParameters(CameraModel model) {
  if (model == CameraModel::kKb4) return {0, 1, 2, 3, 4, 5, 8, 9};  // k1 k2 k3 k4 in slots 4, 5, 8, 9
  if (model == CameraModel::kDs) return {0, 1, 2, 3, 4, 5};        // xi alpha in slots 4, 5
  const int count = model == CameraModel::kPinhole || model == CameraModel::kSplined ? 4 : model == CameraModel::kOpenCv4 ? 8
                    : model == CameraModel::kOpenCv5 ? 9 : 12;
  std::vector<int> indices(count);
  std::iota(indices.begin(), indices.end(), 0);
  return indices;
}

Status CalibrateOptions::Validate() const {
  if (!(outlier_sigma >= 0) || !std::isfinite(outlier_sigma)) {
    return Status::Error("outlier sigma must be a finite number >= 0 (0: off), got " + FormatNumber(outlier_sigma));
  }
  if (outlier_sigma > 0 && outlier_sigma < 1) return Status::Error("outlier sigma must be at least 1 (or 0: off)");
  if (max_outlier_passes < 1 || max_outlier_passes > 100) return Status::Error("outlier passes must be in 1..100");
  if (Status s = CheckPixelSigma(pixel_sigma_px, "pixel sigma"); !s.ok()) return s;
  if (max_iterations < 1 || max_iterations > 100000) return Status::Error("max iterations must be in 1..100000");
  if (threads < 1 || threads > 256) return Status::Error("threads must be in 1..256");
  if (uncertainty_grid_cols < 1 || uncertainty_grid_rows < 1 || uncertainty_grid_cols > 1000 ||
      uncertainty_grid_rows > 1000) {
    return Status::Error("uncertainty grid must have 1..1000 cells per axis");
  }
  if (!(uncertainty_range_mm >= 0) || !std::isfinite(uncertainty_range_mm)) {
    return Status::Error("uncertainty range must be a finite number >= 0 mm (0: median view range), got " +
                         FormatNumber(uncertainty_range_mm));
  }
  if (initial) {
    if (Status s = initial->Validate(); !s.ok()) return Status::Error("initial intrinsics: " + s.message());
  }
  if (model == CameraModel::kSplined) {
    if (spline_start == CameraModel::kSplined) return Status::Error("spline start: must be a lean model (e.g. opencv8, kb4), not splined");
    if (splined.nx != 0) {
      if (Status s = splined.Validate(); !s.ok()) return s.WithContext("splined grid");
    }
    // The knots' covariance is dense: 2 nx ny <= 5000 keeps it (and the solve's Schur complement) at
    // most 200 MB.
    if (2 * splined.nx * splined.ny > 5000) {
      return Status::Error("splined grid " + std::to_string(splined.nx) + " x " + std::to_string(splined.ny) +
                           ": at most 2500 knots (2 nx ny <= 5000 parameters)");
    }
    CalibrateOptions lean = *this;
    lean.model = spline_start;
    return lean.Validate().WithContext("the splined model's start (" + std::string(CameraModelName(spline_start)) + ")");
  }
  const std::vector<int> model_parameters = ModelParameters(model);
  const LensModel lens = LensOf(model);
  if (initial && initial->lens != lens) {
    return Status::Error(std::string("the initial camera is a ") + LensModelName(initial->lens) + " lens: the " +
                         CameraModelName(model) + " model is a " + LensModelName(lens) + " lens (choose the model of the camera's file)");
  }
  for (const std::string& name : fixed) {
    const int index = IntrinsicParameterIndex(name);
    if (index < 0 || name != IntrinsicParameterName(index, lens)) {
      std::string names;
      for (int i : model_parameters) names += std::string(names.empty() ? "" : " ") + IntrinsicParameterName(i, lens);
      return Status::Error("cannot fix '" + name + "': not a parameter of the " + CameraModelName(model) + " model (" +
                           names + ")");
    }
    if (std::find(model_parameters.begin(), model_parameters.end(), index) == model_parameters.end()) {
      return Status::Error("cannot fix '" + name + "': the " + CameraModelName(model) + " model has no such parameter");
    }
  }
  return Status::Ok();
}


Eigen::VectorXd Calibration::StdDev() const {
  Eigen::VectorXd s(parameters.size());
  for (size_t i = 0; i < parameters.size(); ++i) s(i) = std::sqrt(std::max(0.0, covariance(parameters[i], parameters[i])));
  return s;
}

Eigen::MatrixXd Calibration::ParameterCovariance() const { return Info().ParameterCovariance(); }

CameraCalibrationInfo Calibration::Info() const {
  CameraCalibrationInfo info;
  info.model = CameraModelName(model);
  info.avg_reprojection_error_px = rms_px;
  info.pixel_sigma_px = sigma_px;
  info.n_points = n_points;
  for (const CalibratedView& v : views) info.n_views += v.used ? 1 : 0;
  info.knots_covariance = knots_covariance;
  const int n = static_cast<int>(parameters.size());
  info.intrinsics_covariance.resize(n, n);
  for (int i = 0; i < n; ++i) {
    info.intrinsics_names.push_back(IntrinsicParameterName(parameters[i], camera.lens));
    for (int j = 0; j < n; ++j) info.intrinsics_covariance(i, j) = covariance(parameters[i], parameters[j]);
  }
  return info;
}

}  // namespace p4pcal
