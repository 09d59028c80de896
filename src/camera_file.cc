#include "p4pcal/camera_file.h"

#include <sstream>
#include <vector>

#include <opencv2/core.hpp>

#include "p4pcal/io.h"
#include "yaml_sections.h"

namespace p4pcal {
namespace {

Status Error(const std::string& source, const std::string& key, const std::string& what) {
  return Status::Error(source + ": " + key + ": " + what);
}

// The first five coefficients of an OpenCV/ROS distortion vector; the rest must be zero.
Status FromCoefficients(const std::vector<double>& c, const std::string& source,
                        const std::string& key, Distortion* d) {
  if (!(c.empty() || c.size() == 4 || c.size() == 5 || c.size() == 8 || c.size() == 12 ||
        c.size() == 14)) {
    return Error(source, key, "expected 4, 5, 8, 12 or 14 coefficients, got " + std::to_string(c.size()));
  }
  for (size_t i = 5; i < c.size(); ++i) {
    if (c[i] != 0.0) {
      return Error(source, key, "coefficient " + std::to_string(i + 1) +
                                    " is not zero: only k1 k2 p1 p2 k3 are supported");
    }
  }
  std::vector<double> five(5, 0.0);
  for (size_t i = 0; i < std::min<size_t>(5, c.size()); ++i) five[i] = c[i];
  *d = {five[0], five[1], five[2], five[3], five[4]};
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

StatusOr<Intrinsics> ParseOpenCv(const std::string& text, const std::string& source) {
  Intrinsics camera;
  try {
    cv::FileStorage fs(text, cv::FileStorage::READ | cv::FileStorage::MEMORY | cv::FileStorage::FORMAT_YAML);
    if (!fs.isOpened()) return Status::Error(source + ": not a readable OpenCV FileStorage file");
    for (const char* key : {"camera_matrix", "image_width", "image_height"}) {
      if (fs[key].empty()) return Error(source, key, "missing");
    }
    cv::Mat k, d;
    fs["camera_matrix"] >> k;
    if (k.rows != 3 || k.cols != 3) return Error(source, "camera_matrix", "must be 3x3");
    k.convertTo(k, CV_64F);
    if (Status s = FromMatrix(k.ptr<double>(), source, "camera_matrix", &camera); !s.ok()) return s;
    if (!fs["distortion_coefficients"].empty()) {
      fs["distortion_coefficients"] >> d;
      d.convertTo(d, CV_64F);
      std::vector<double> c(d.begin<double>(), d.end<double>());
      if (Status s = FromCoefficients(c, source, "distortion_coefficients", &camera.distortion); !s.ok()) {
        return s;
      }
    }
    if (!fs["image_width"].isInt() || !fs["image_height"].isInt()) {
      return Error(source, "image_width", "image_width and image_height must be integers");
    }
    camera.width_px = static_cast<int>(fs["image_width"]);
    camera.height_px = static_cast<int>(fs["image_height"]);
  } catch (const cv::Exception& e) {
    return Status::Error(source + ": " + e.err);
  }
  if (Status s = camera.Validate(); !s.ok()) return Status::Error(source + ": " + s.message());
  return camera;
}

StatusOr<Intrinsics> ParseYaml(const std::string& text, const std::string& source) {
  const internal::Reader r(source);
  Intrinsics camera;
  try {
    const YAML::Node root = YAML::Load(text);
    if (!root.IsMap()) return Status::Error(source + ": not a camera file (expected a YAML map)");
    if (root["camera"].IsDefined()) {  // p4pcal
      if (Status s = internal::ParseCamera(r, root["camera"], &camera); !s.ok()) return s;
    } else if (root["camera_matrix"].IsDefined()) {  // ROS camera_info
      std::vector<double> k, d;
      if (!root["camera_matrix"].IsMap()) return Error(source, "camera_matrix", "must be a map with data: [...]");
      if (Status s = r.Numbers(root["camera_matrix"]["data"], "camera_matrix.data", 9, &k); !s.ok()) {
        return s;
      }
      if (Status s = FromMatrix(k.data(), source, "camera_matrix", &camera); !s.ok()) return s;
      if (root["distortion_model"].IsDefined() && root["distortion_model"].IsScalar()) {
        const std::string model = root["distortion_model"].as<std::string>();
        if (model != "plumb_bob" && model != "rational_polynomial") {
          return Error(source, "distortion_model", "'" + model + "' is not supported (plumb_bob)");
        }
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
      if (Status s = FromCoefficients(d, source, "distortion_coefficients", &camera.distortion); !s.ok()) {
        return s;
      }
      int width = 0, height = 0;
      if (Status s = r.Integer(root["image_width"], "image_width", &width); !s.ok()) return s;
      if (Status s = r.Integer(root["image_height"], "image_height", &height); !s.ok()) return s;
      camera.width_px = width;
      camera.height_px = height;
    } else {
      return Status::Error(source + ": not a camera file (no camera_matrix or camera key)");
    }
  } catch (const YAML::Exception& e) {
    return internal::YamlError(source, e);
  }
  if (Status s = camera.Validate(); !s.ok()) return Status::Error(source + ": " + s.message());
  return camera;
}

}  // namespace

StatusOr<Intrinsics> ParseCameraFile(const std::string& text, const std::string& source) {
  const bool opencv = text.rfind("%YAML:1.", 0) == 0 || text.find("!!opencv-matrix") != std::string::npos;
  return opencv ? ParseOpenCv(text, source) : ParseYaml(text, source);
}

StatusOr<Intrinsics> LoadCameraFile(const std::string& path) {
  StatusOr<std::string> text = ReadFile(path);
  if (!text.ok()) return text.status();
  return ParseCameraFile(*text, path);
}

std::string OpenCvCameraYaml(const Intrinsics& c) {
  std::ostringstream out;
  auto n = [](double v) { return FormatNumber(v); };
  out << "%YAML:1.0\n---\n"
      << "image_width: " << c.width_px << "\n"
      << "image_height: " << c.height_px << "\n"
      << "camera_matrix: !!opencv-matrix\n   rows: 3\n   cols: 3\n   dt: d\n   data: [ "
      << n(c.fx_px) << ", 0., " << n(c.cx_px) << ", 0., " << n(c.fy_px) << ", " << n(c.cy_px)
      << ", 0., 0., 1. ]\n"
      << "distortion_coefficients: !!opencv-matrix\n   rows: 1\n   cols: 5\n   dt: d\n   data: [ "
      << n(c.distortion.k1) << ", " << n(c.distortion.k2) << ", " << n(c.distortion.p1) << ", "
      << n(c.distortion.p2) << ", " << n(c.distortion.k3) << " ]\n";
  return out.str();
}

Status SaveCameraFile(const std::string& path, const Intrinsics& camera) {
  if (Status s = camera.Validate(); !s.ok()) return s.WithContext(path);
  return WriteFileAtomically(path, OpenCvCameraYaml(camera));
}

}  // namespace p4pcal
