// SPDX-License-Identifier: Apache-2.0
#include "p4pcal/calibration/calibration.h"

#include <algorithm>
#include <cmath>
#include <limits>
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

std::string CameraModelSpec(CameraModel model, const SplinedModel& grid) {
  if (model != CameraModel::kSplined || grid.nx == 0) return CameraModelName(model);
  return "splined:" + std::to_string(grid.order) + ":" + std::to_string(grid.nx) + ":" + std::to_string(grid.ny) + ":" +
         FormatNumber(grid.fov_x_deg);
}

namespace {

Status ParseModelField(const std::string& text, CalibrateOptions* o) {
  StatusOr<CameraModel> model = ParseCameraModel(text, &o->splined);
  if (!model.ok()) return model.status().WithContext("model");
  o->model = *model;
  return Status::Ok();
}
std::string FormatModelField(const CalibrateOptions& o) { return CameraModelSpec(o.model, o.splined); }

Status ParseSplineStartField(const std::string& text, CalibrateOptions* o) {
  StatusOr<CameraModel> model = ParseCameraModel(text);
  if (!model.ok()) return model.status().WithContext("spline_start");
  o->spline_start = *model;
  return Status::Ok();
}
std::string FormatSplineStartField(const CalibrateOptions& o) { return CameraModelName(o.spline_start); }

Status ParseFixField(const std::string& text, CalibrateOptions* o) {
  o->fix = SplitList(text);
  return Status::Ok();
}
std::string FormatFixField(const CalibrateOptions& o) {
  std::string text;
  for (const std::string& name : o.fix) text += (text.empty() ? "" : ",") + name;
  return text;
}

std::vector<OptionField<CalibrateOptions>> MakeCalibrateOptionFields() {
  using O = CalibrateOptions;
  return {
      TextField<O>("model", ParseModelField, FormatModelField,
                   "pinhole, opencv4, opencv5, opencv8, kb4 (fisheye), ds or splined[:ORDER:NX:NY:FOV_DEG]"),
      TextField<O>("spline_start", ParseSplineStartField, FormatSplineStartField,
                   "with model splined: the lean model fitted first, whose core the splined model keeps "
                   "(opencv8; kb4 for a fisheye)"),
      BoolField<O>("fix_aspect_ratio", &O::fix_aspect_ratio, "hold fy = fx (aspect ratio 1)"),
      BoolField<O>("fix_principal_point", &O::fix_principal_point,
                   "hold (cx, cy) at the image centre ((w-1)/2, (h-1)/2) px"),
      BoolField<O>("zero_tangent", &O::zero_tangent, "hold p1 = p2 = 0"),
      TextField<O>("fix", ParseFixField, FormatFixField,
                   "comma-separated parameters to hold at their start (distortion at 0): fx,fy,cx,cy,k1,...,k6 "
                   "(ds: xi, alpha)")
          .WithPlaceholder("NAMES")
          .AsList(),
      BoolField<O>("board_warp", &O::board_warp, "fit mrcal's board flatness model (two parabolas, mm) and report it"),
      NumberField<O>("outlier_sigma", &O::outlier_sigma, 1, std::numeric_limits<double>::infinity(), "off",
                     "a finite number >= 1 of sigmas, or 0 (off)",
                     "K > 0: drop points whose residual exceeds K sigma and re-solve; 0: off")
          .WithPlaceholder("K"),
      IntField<O>("max_outlier_passes", &O::max_outlier_passes, 1, 100, "1 to 100 passes",
                  "at most this many outlier passes (drop, re-solve)"),
      NumberField<O>("pixel_sigma_px", &O::pixel_sigma_px, kMinPixelSigmaPx, kMaxPixelSigmaPx,
                     "estimated from the residuals", "a pixel sigma in [1e-6, 1000] px, or 0 (estimated)",
                     "image noise for the covariance, px, or auto (estimated from the residuals)")
          .WithZeroWord("auto")
          .WithPlaceholder("PX|auto")
          .WithFormerName("pixel_sigma")
          .WithCheck([](double sigma_px, const char* name) { return CheckPixelSigma(sigma_px, name); }),
      IntField<O>("max_iterations", &O::max_iterations, 1, 100000, "1 to 100000 iterations",
                  "at most this many Levenberg-Marquardt iterations per solve"),
      IntField<O>("uncertainty_grid_cols", &O::uncertainty_grid_cols, 1, 1000, "1 to 1000 cells",
                  "cells across the image of the projection-uncertainty map"),
      IntField<O>("uncertainty_grid_rows", &O::uncertainty_grid_rows, 1, 1000, "1 to 1000 cells",
                  "cells down the image of the projection-uncertainty map"),
      NumberField<O>("working_range_mm", &O::working_range_mm, 0, std::numeric_limits<double>::infinity(), "",
                     "a finite range >= 0 mm (0: the median board range)",
                     "range of the projection-uncertainty map, mm (0: the median board range)"),
      BoolField<O>("keep_duplicates", &O::keep_duplicates,
                   "use every copy of a view with the same points (default: once; copies count their noise again)"),
  };
}

}  // namespace

const std::vector<OptionField<CalibrateOptions>>& CalibrateOptionFields() {
  static const std::vector<OptionField<CalibrateOptions>> fields = MakeCalibrateOptionFields();
  return fields;
}

Status CalibrateOptions::Validate() const {
  if (Status s = CheckFields(CalibrateOptionFields(), *this); !s.ok()) return s;
  if (Status s = run.Validate(); !s.ok()) return s;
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
  for (const std::string& name : fix) {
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
