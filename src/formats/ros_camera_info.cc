// SPDX-License-Identifier: Apache-2.0
// ROS camera_info (camera_file.h): read and written.
#include <string>
#include <vector>

#include <yaml-cpp/yaml.h>

#include "p4pcal/base/camera.h"
#include "p4pcal/formats/camera_file.h"
#include "formats/camera_file_internal.h"
#include "formats/yaml_sections.h"

namespace p4pcal {
namespace internal {

// ROS camera_info: camera_matrix, distortion_model (plumb_bob, rational_polynomial, or equidistant:
// cv::fisheye's kb4), distortion_coefficients, image_width and image_height.
Status ParseRosCameraInfo(const Reader& r, const YAML::Node& root, const std::string& source,
                          Intrinsics* out) {
  Intrinsics& camera = *out;
  std::vector<double> k, d;
  bool equidistant = false;  // ROS's name for cv::fisheye's model (kb4)
  if (!root["camera_matrix"].IsMap()) return Error(source, "camera_matrix", "must be a map with data: [...]");
  if (Status s = r.Numbers(root["camera_matrix"]["data"], "camera_matrix.data", 9, &k); !s.ok()) {
    return s;
  }
  if (Status s = FromMatrix(k.data(), source, "camera_matrix", &camera); !s.ok()) return s;
  if (root["distortion_model"].IsDefined() && root["distortion_model"].IsScalar()) {
    const std::string model = root["distortion_model"].as<std::string>();
    if (model != "plumb_bob" && model != "rational_polynomial" && model != "equidistant") {
      return Error(source, "distortion_model",
                   "'" + model + "' is not supported (plumb_bob, rational_polynomial, equidistant)");
    }
    equidistant = model == "equidistant";
  }
  const YAML::Node block = root["distortion_coefficients"];
  if (block.IsDefined()) {
    if (!block.IsMap() || !block["data"].IsDefined() || !block["data"].IsSequence()) {
      return Error(source, "distortion_coefficients", "must be a map with data: [...]");
    }
    const YAML::Node coefficients = block["data"];
    for (size_t i = 0; i < coefficients.size(); ++i) {
      double v = 0;
      if (Status s = r.Number(coefficients[i], "distortion_coefficients.data[" + std::to_string(i) + "]", &v);
          !s.ok()) {
        return s;
      }
      d.push_back(v);
    }
  }
  if (Status s = equidistant ? FromKb4Coefficients(d, source, "distortion_coefficients", &camera)
                             : FromCoefficients(d, source, "distortion_coefficients", &camera.distortion);
      !s.ok()) {
    return s;
  }
  int width = 0, height = 0;
  if (Status s = r.Integer(root["image_width"], "image_width", &width); !s.ok()) return s;
  if (Status s = r.Integer(root["image_height"], "image_height", &height); !s.ok()) return s;
  camera.width_px = width;
  camera.height_px = height;
  return Status::Ok();
}

}  // namespace internal

StatusOr<std::string> RosCameraInfoYaml(const Intrinsics& c, const std::string& camera_name) {
  if (c.lens == LensModel::kSplined) return Status::Error("ROS camera_info has no splined model (write p4pcal's camera file or mrcal's)");
  if (c.lens == LensModel::kDoubleSphere) {
    return Status::Error("ROS camera_info has no double sphere model (write OpenCV's YAML or Kalibr's camchain)");
  }
  const bool eight = c.distortion.IsRational();
  const std::vector<double> d = internal::Coefficients(c, eight);
  auto matrix = [](YAML::Emitter& out, const char* key, int rows, int cols, const std::vector<double>& data) {
    out << YAML::Key << key << YAML::Value << YAML::BeginMap << YAML::Key << "rows" << YAML::Value << rows
        << YAML::Key << "cols" << YAML::Value << cols << YAML::Key << "data" << YAML::Value << YAML::Flow
        << YAML::BeginSeq;
    for (double v : data) out << v;
    out << YAML::EndSeq << YAML::EndMap;
  };
  YAML::Emitter out;
  out.SetDoublePrecision(17);
  out << YAML::BeginMap;
  out << YAML::Key << "image_width" << YAML::Value << c.width_px;
  out << YAML::Key << "image_height" << YAML::Value << c.height_px;
  out << YAML::Key << "camera_name" << YAML::Value << camera_name;
  matrix(out, "camera_matrix", 3, 3, {c.fx_px, 0, c.cx_px, 0, c.fy_px, c.cy_px, 0, 0, 1});
  out << YAML::Key << "distortion_model" << YAML::Value
      << (c.lens == LensModel::kKannalaBrandt ? "equidistant" : eight ? "rational_polynomial" : "plumb_bob");
  matrix(out, "distortion_coefficients", 1, static_cast<int>(d.size()), d);
  matrix(out, "rectification_matrix", 3, 3, {1, 0, 0, 0, 1, 0, 0, 0, 1});
  matrix(out, "projection_matrix", 3, 4, {c.fx_px, 0, c.cx_px, 0, 0, c.fy_px, c.cy_px, 0, 0, 0, 1, 0});
  out << YAML::EndMap;
  return std::string(out.c_str()) + "\n";
}

}  // namespace p4pcal
