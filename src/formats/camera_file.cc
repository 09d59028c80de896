// SPDX-License-Identifier: Apache-2.0
#include "p4pcal/formats/camera_file.h"

#include "p4pcal/analysis/verdict.h"

#include <filesystem>
#include <functional>
#include <optional>
#include <sstream>
#include <vector>

#include <opencv2/core.hpp>

#include "p4pcal/base/camera.h"
#include "p4pcal/base/io.h"
#include "formats/camera_file_internal.h"
#include "formats/opencv_storage.h"
#include "formats/yaml_sections.h"

namespace p4pcal {
namespace internal {

// The first eight coefficients of an OpenCV/ROS distortion vector; the rest must be zero.
Status FromCoefficients(const std::vector<double>& c, const std::string& source,
                        const std::string& key, Distortion* d) {
  if (!(c.empty() || c.size() == 4 || c.size() == 5 || c.size() == 8 || c.size() == 12 ||
        c.size() == 14)) {
    return Error(source, key, "expected 4, 5, 8, 12 or 14 coefficients, got " + std::to_string(c.size()));
  }
  for (size_t i = 8; i < c.size(); ++i) {
    if (c[i] != 0.0) {
      return Error(source, key, "coefficient " + std::to_string(i + 1) +
                                    " is not zero: only k1 k2 p1 p2 k3 k4 k5 k6 are supported");
    }
  }
  std::vector<double> eight(8, 0.0);
  for (size_t i = 0; i < std::min<size_t>(8, c.size()); ++i) eight[i] = c[i];
  *d = {eight[0], eight[1], eight[2], eight[3], eight[4], eight[5], eight[6], eight[7]};
  return Status::Ok();
}

// cv::fisheye's four coefficients (k1 k2 k3 k4): a Kannala-Brandt lens (camera.h); with `ds`,
// the double sphere's xi alpha.
Status FromKb4Coefficients(const std::vector<double>& c, const std::string& source, const std::string& key,
                           Intrinsics* camera, bool ds) {
  if (ds) {
    if (c.size() != 2) {
      return Error(source, key, "a ds (double sphere) lens has 2 coefficients xi alpha, got " + std::to_string(c.size()));
    }
    camera->lens = LensModel::kDoubleSphere;
    camera->distortion = {};
    camera->distortion.xi = c[0];
    camera->distortion.alpha = c[1];
    return Status::Ok();
  }
  if (c.size() != 4) {
    return Error(source, key, "a kb4 (Kannala-Brandt, cv::fisheye) lens has 4 coefficients k1 k2 k3 k4, got " +
                                  std::to_string(c.size()));
  }
  camera->lens = LensModel::kKannalaBrandt;
  camera->distortion = {};
  camera->distortion.k1 = c[0];
  camera->distortion.k2 = c[1];
  camera->distortion.k3 = c[2];
  camera->distortion.k4 = c[3];
  return Status::Ok();
}

Status FromMatrix(const double* k, const std::string& source, const std::string& key,
                  Intrinsics* camera) {
  if (k[1] != 0.0 || k[3] != 0.0 || k[6] != 0.0 || k[7] != 0.0 || k[8] != 1.0) {
    return Error(source, key, "expected [fx 0 cx; 0 fy cy; 0 0 1] (skew is not supported)");
  }
  camera->fx_px = k[0];
  camera->cx_px = k[2];
  camera->fy_px = k[4];
  camera->cy_px = k[5];
  return Status::Ok();
}

}  // namespace internal

namespace {

using internal::Error;
using internal::FromCoefficients;
using internal::FromKb4Coefficients;
using internal::FromMatrix;
using internal::ReadCalibrationInfo;
using internal::ReadKnotsCovariance;
using internal::ReadMatrix;
using internal::ReadSplined;

// The one of `keys` the file has ("" when none); two of them are an error naming both.
StatusOr<std::string> OneKey(const cv::FileStorage& fs, const std::vector<std::string>& keys, const std::string& source) {
  std::string found;
  for (const std::string& key : keys) {
    if (fs[key].empty()) continue;
    if (!found.empty()) return Error(source, key, "given with " + found + ": one of them");
    found = key;
  }
  return found;
}

StatusOr<CameraFile> ParseOpenCv(const std::string& text, const std::string& source) {
  CameraFile file;
  Intrinsics& camera = file.camera;
  if (Status s = internal::CheckNestingDepth(text, source, 64); !s.ok()) return s;  // OpenCV's parser has no limit
  try {
    cv::FileStorage fs(text, cv::FileStorage::READ | cv::FileStorage::MEMORY | cv::FileStorage::FORMAT_YAML);
    if (!fs.isOpened()) return Status::Error(source + ": not a readable OpenCV FileStorage file");
    // p4pcal's and OpenCV's sample keys, and the names cv2 scripts write (K and D, as
    // cv2.fisheye names them; cameraMatrix and distCoeffs, as calibrateCamera's arguments).
    StatusOr<std::string> k_key = OneKey(fs, {"camera_matrix", "K", "cameraMatrix"}, source);
    StatusOr<std::string> d_key = OneKey(fs, {"distortion_coefficients", "D", "distCoeffs", "dist_coeffs"}, source);
    if (!k_key.ok()) return k_key.status();
    if (!d_key.ok()) return d_key.status();
    if (k_key->empty()) return Error(source, "camera_matrix", "missing (nor K or cameraMatrix)");
    for (const char* key : {"image_width", "image_height"}) {
      if (fs[key].empty()) return Error(source, key, "missing (a camera file gives the image size it was calibrated at)");
    }
    cv::Mat k, d;
    if (Status s = ReadMatrix(fs, *k_key, 9, source, &k); !s.ok()) return s;
    if (k.rows != 3 || k.cols != 3) return Error(source, *k_key, "must be 3x3");
    k.convertTo(k, CV_64F);
    if (Status s = FromMatrix(k.ptr<double>(), source, *k_key, &camera); !s.ok()) return s;
    if (!d_key->empty()) {
      if (Status s = ReadMatrix(fs, *d_key, 14, source, &d); !s.ok()) return s;
      d.convertTo(d, CV_64F);
      std::vector<double> c(d.begin<double>(), d.end<double>());
      std::string model = fs["model"].isString() ? fs["model"].string() : "";
      if (model == "fisheye") model = "kb4";  // cv::fisheye's name
      // Four coefficients under cv2.fisheye's name D are its k1..k4 or OpenCV's k1 k2 p1 p2: not a guess.
      if (*d_key == "D" && c.size() == 4 && model.empty()) {
        return Error(source, "D", "4 coefficients are cv::fisheye's k1 k2 k3 k4 or OpenCV's k1 k2 p1 p2: add model: kb4 "
                                  "or model: opencv4");
      }
      if (Status s = model == "kb4" || model == "ds" ? FromKb4Coefficients(c, source, *d_key, &camera, model == "ds")
                                                     : FromCoefficients(c, source, *d_key, &camera.distortion);
          !s.ok()) {
        return s;
      }
    }
    if (!fs["image_width"].isInt() || !fs["image_height"].isInt()) {
      return Error(source, "image_width", "image_width and image_height must be integers");
    }
    camera.width_px = static_cast<int>(fs["image_width"]);
    camera.height_px = static_cast<int>(fs["image_height"]);
    if (fs["model"].isString() && fs["model"].string() == "splined") {
      if (Status s = ReadSplined(fs, source, &camera); !s.ok()) return s;
    }
    if (Status s = ReadCalibrationInfo(fs, source, &file.calibration); !s.ok()) return s;
    if (Status s = ReadKnotsCovariance(fs, source, camera, &file.calibration); !s.ok()) return s;
  } catch (const cv::Exception& e) {
    return Status::Error(source + ": " + e.err);
  } catch (const std::exception& e) {
    return Status::Error(source + ": not a readable OpenCV FileStorage file (" + e.what() + ")");
  }
  if (Status s = camera.Validate(); !s.ok()) return Status::Error(source + ": " + s.message());
  return file;
}

StatusOr<Intrinsics> ParseYaml(const std::string& text, const std::string& source) {
  const internal::Reader r(source);
  Intrinsics camera;
  try {
    StatusOr<YAML::Node> document = internal::LoadSingleDocument(text, source);
    if (!document.ok()) return document.status();
    const YAML::Node root = *document;
    if (!root.IsMap()) return Status::Error(source + ": not a camera file (expected a YAML map)");
    if (root["camera"].IsDefined()) {  // p4pcal
      if (Status s = internal::ParseCamera(r, root["camera"], &camera); !s.ok()) return s;
    } else if (root["camera_matrix"].IsDefined()) {  // ROS camera_info
      if (Status s = internal::ParseRosCameraInfo(r, root, source, &camera); !s.ok()) return s;
    } else if (internal::IsKalibrCamchain(root)) {
      if (Status s = internal::ParseKalibrCamera(r, root, &camera); !s.ok()) return s;
    } else if (internal::IsBasaltCalibration(root)) {
      if (Status s = internal::ParseBasaltCamera(r, root, &camera); !s.ok()) return s;
    } else {
      return Status::Error(source + ": not a camera file (no camera_matrix, camera, Kalibr cam0, Basalt value0 or mrcal lensmodel key)");
    }
  } catch (const YAML::Exception& e) {
    return internal::YamlError(source, e);
  } catch (const std::exception& e) {
    return Status::Error(source + ": not a readable camera file (" + e.what() + ")");
  }
  if (Status s = camera.Validate(); !s.ok()) return Status::Error(source + ": " + s.message());
  return camera;
}

}  // namespace

StatusOr<CameraFile> ParseCameraFileWithCalibration(const std::string& text, const std::string& source) {
  const bool opencv = text.rfind("%YAML:1.", 0) == 0 || text.find("!!opencv-matrix") != std::string::npos;
  if (opencv) return ParseOpenCv(text, source);
  if (internal::IsMrcalCameramodel(text)) return internal::ParseMrcalCameramodel(text, source);
  StatusOr<Intrinsics> camera = ParseYaml(text, source);
  if (!camera.ok()) return camera.status();
  return CameraFile{*camera, std::nullopt, std::nullopt};
}

StatusOr<CameraFile> LoadCameraFileWithCalibration(const std::string& path) {
  // FILE:NAME, with no file of that name: camera NAME of a rig file (rig_file.h).
  const size_t colon = path.rfind(':');
  std::error_code ec;
  if (colon != std::string::npos && colon > 0 && !std::filesystem::exists(path, ec) &&
      std::filesystem::is_regular_file(path.substr(0, colon), ec)) {
    StatusOr<std::string> rig = ReadFile(path.substr(0, colon));
    if (!rig.ok()) return rig.status();
    StatusOr<std::string> camera = internal::MapAsFileText(*rig, path.substr(0, colon), path.substr(colon + 1));
    if (!camera.ok()) return camera.status();
    return ParseCameraFileWithCalibration(*camera, path);
  }
  StatusOr<std::string> text = ReadFile(path);
  if (!text.ok()) return text.status();
  return ParseCameraFileWithCalibration(*text, path);
}

StatusOr<Intrinsics> ParseCameraFile(const std::string& text, const std::string& source) {
  StatusOr<CameraFile> file = ParseCameraFileWithCalibration(text, source);
  if (!file.ok()) return file.status();
  return file->camera;
}

StatusOr<Intrinsics> LoadCameraFile(const std::string& path) {
  StatusOr<CameraFile> file = LoadCameraFileWithCalibration(path);
  if (!file.ok()) return file.status();
  return file->camera;
}

namespace internal {

std::vector<double> Coefficients(const Intrinsics& c, bool eight) {
  const Distortion& d = c.distortion;
  if (c.lens == LensModel::kKannalaBrandt) return {d.k1, d.k2, d.k3, d.k4};  // cv::fisheye's D
  if (c.lens == LensModel::kDoubleSphere) return {d.xi, d.alpha};
  std::vector<double> v = {d.k1, d.k2, d.p1, d.p2, d.k3};
  if (eight) v.insert(v.end(), {d.k4, d.k5, d.k6});
  return v;
}

}  // namespace internal

namespace {

using internal::Coefficients;

bool WantsEight(const Intrinsics& c, const CameraCalibrationInfo* info) {
  if (c.distortion.IsRational()) return true;
  if (info == nullptr) return false;
  for (const std::string& n : info->intrinsics_names) {
    if (n == "k4" || n == "k5" || n == "k6") return true;
  }
  return false;
}

}  // namespace

void internal::WriteOpenCvCamera(const Intrinsics& c, const CameraCalibrationInfo* info, const Verdict* verdict,
                                 cv::FileStorage& fs) {
  fs << "image_width" << c.width_px << "image_height" << c.height_px;
  fs << "camera_matrix" << cv::Mat(cv::Matx33d(c.fx_px, 0, c.cx_px, 0, c.fy_px, c.cy_px, 0, 0, 1));
  // A fisheye lens says so: four coefficients alone would read as OpenCV's k1 k2 p1 p2. A splined
  // lens has no distortion coefficients (an OpenCV reader finds none rather than a wrong zero).
  if (c.lens == LensModel::kSplined) {
    fs << "model" << "splined" << "splined_model" << c.spline->model.Name();
    fs << "splined_knots" << cv::Mat(c.spline->knots, true).reshape(1, 1);
  } else {
    fs << "distortion_coefficients" << cv::Mat(Coefficients(c, WantsEight(c, info)), true).reshape(1, 1);
  }
  if (c.lens == LensModel::kKannalaBrandt) fs << "model" << "kb4";
  if (c.lens == LensModel::kDoubleSphere) fs << "model" << "ds";
  if (info != nullptr) {
    if (c.lens == LensModel::kBrownConrady) fs << "model" << info->model;
    fs << "avg_reprojection_error" << info->avg_reprojection_error_px;
    fs << "pixel_sigma" << info->pixel_sigma_px;
    fs << "n_views" << info->n_views << "n_points" << info->n_points;
    fs << "intrinsics_names" << "[";
    for (const std::string& n : info->intrinsics_names) fs << n;
    fs << "]";
    const int n = static_cast<int>(info->intrinsics_names.size());
    cv::Mat sd(1, n, CV_64F), cov(n, n, CV_64F);
    const Eigen::VectorXd s = info->StdDev();
    for (int i = 0; i < n; ++i) {
      sd.at<double>(i) = s(i);
      for (int j = 0; j < n; ++j) {  // symmetric as written, whatever rounding the caller's matrix carries
        cov.at<double>(i, j) = 0.5 * (info->intrinsics_covariance(i, j) + info->intrinsics_covariance(j, i));
      }
    }
    fs << "intrinsics_std_dev" << sd << "intrinsics_covariance" << cov;
    const Eigen::MatrixXd& knots = info->knots_covariance;
    if (c.lens == LensModel::kSplined && knots.rows() > 0 && knots.rows() == static_cast<int>(c.spline->knots.size())) {
      cv::Mat kc(static_cast<int>(knots.rows()), static_cast<int>(knots.cols()), CV_64F);
      for (int i = 0; i < kc.rows; ++i) {
        for (int j = 0; j < kc.cols; ++j) kc.at<double>(i, j) = 0.5 * (knots(i, j) + knots(j, i));
      }
      fs << "splined_knots_covariance" << kc;
    }
  }
  if (verdict != nullptr) {
    fs << "verdict" << "{" << "headline" << verdict->headline << "severity" << SeverityName(verdict->severity());
    fs << "findings" << "[";
    for (const Finding& f : verdict->findings) {
      fs << "{" << "check" << f.name() << "severity" << SeverityName(f.severity) << "figure" << f.figure << "threshold"
         << f.threshold << "unit" << f.unit << "}";
    }
    fs << "]" << "}";
  }
}

std::string OpenCvCameraYaml(const Intrinsics& c, const CameraCalibrationInfo* info, const Verdict* verdict) {
  cv::FileStorage fs(".yaml", cv::FileStorage::WRITE | cv::FileStorage::MEMORY | cv::FileStorage::FORMAT_YAML);
  internal::WriteOpenCvCamera(c, info, verdict, fs);
  return fs.releaseAndGetString();
}

Status SaveCameraFile(const std::string& path, const Intrinsics& camera, const CameraCalibrationInfo* info) {
  if (Status s = camera.Validate(); !s.ok()) return s.WithContext(path);
  return WriteFileAtomically(path, OpenCvCameraYaml(camera, info));
}

}  // namespace p4pcal
