// SPDX-License-Identifier: Apache-2.0
// Basalt's calibration JSON (camera_file.h, rig_file.h): its first camera read, a camera or a rig
// written.
//   {"value0": {"T_imu_cam": [...], "intrinsics": [{"camera_type": "kb4" | "ds" | "pinhole",
//     "intrinsics": {"fx": .., "fy": .., "cx": .., "cy": .., "k1".."k4" | "xi", "alpha"}}],
//     "resolution": [[width, height]], ...}}
// JSON is read by yaml-cpp (a JSON document is YAML). Basalt's own IMU keys are left alone.
#include <algorithm>
#include <iomanip>
#include <sstream>
#include <string>
#include <vector>

#include <yaml-cpp/yaml.h>

#include "p4pcal/base/attitude.h"
#include "p4pcal/base/camera.h"
#include "p4pcal/base/option_fields.h"
#include "p4pcal/calibration/calibration.h"
#include "p4pcal/formats/camera_file.h"
#include "formats/chain_files.h"
#include "formats/yaml_sections.h"

namespace p4pcal {
namespace internal {

bool IsBasaltCalibration(const YAML::Node& root) {
  if (!root.IsMap()) return false;
  const YAML::Node value = root["value0"];  // an absent key's node must not be indexed (yaml-cpp throws)
  return value.IsDefined() && value.IsMap() && value["intrinsics"].IsDefined() && value["intrinsics"].IsSequence();
}

Status ParseBasaltCamera(const Reader& r, const YAML::Node& root, Intrinsics* camera) {
  const YAML::Node value = root["value0"];
  const std::string key = "value0.intrinsics[0]";
  if (value["intrinsics"].size() < 1) return r.Error("value0.intrinsics", "holds no camera");
  const YAML::Node first = value["intrinsics"][0];
  if (!first.IsMap() || !first["camera_type"].IsDefined() || !first["camera_type"].IsScalar()) {
    return r.Error(key + ".camera_type", "missing");
  }
  if (!first["intrinsics"].IsDefined() || !first["intrinsics"].IsMap()) return r.Error(key + ".intrinsics", "must be a map");
  const std::string type = first["camera_type"].Scalar();
  std::vector<std::string> names = {"fx", "fy", "cx", "cy"};
  if (type == "kb4") {
    camera->lens = LensModel::kKannalaBrandt;
    names.insert(names.end(), {"k1", "k2", "k3", "k4"});
  } else if (type == "ds") {
    camera->lens = LensModel::kDoubleSphere;
    names.insert(names.end(), {"xi", "alpha"});
  } else if (type != "pinhole") {
    return r.Error(key + ".camera_type", "'" + type + "' is not supported (pinhole, kb4, ds)");
  }
  // A key the camera type does not have (a pinhole's k1..k4) is an error, not dropped.
  std::string known;
  for (const std::string& n : names) known += (known.empty() ? "" : " ") + n;
  for (const auto& entry : first["intrinsics"]) {
    const std::string name = entry.first.as<std::string>();
    if (std::find(names.begin(), names.end(), name) == names.end()) {
      return r.Error(key + ".intrinsics." + name, "a " + type + " camera has no such parameter (it has " + known + ")");
    }
  }
  IntrinsicParameters p{};
  for (const std::string& name : names) {
    double v = 0;
    if (Status s = r.Number(first["intrinsics"][name], key + ".intrinsics." + name, &v); !s.ok()) return s;
    p[IntrinsicParameterIndex(name)] = v;
  }
  camera->SetParameters(p);
  const YAML::Node resolution = value["resolution"];
  if (!resolution.IsDefined() || !resolution.IsSequence() || resolution.size() < 1) {
    return r.Error("value0.resolution", "missing");
  }
  std::vector<double> size;
  if (Status s = r.Numbers(resolution[0], "value0.resolution[0]", 2, &size); !s.ok()) return s;
  if (size[0] != static_cast<int>(size[0]) || size[1] != static_cast<int>(size[1])) {
    return r.Error("value0.resolution[0]", "must be two integers (width, height px)");
  }
  camera->width_px = static_cast<int>(size[0]);
  camera->height_px = static_cast<int>(size[1]);
  return Status::Ok();
}

}  // namespace internal

namespace internal {

StatusOr<std::string> BasaltCalibrationText(const std::vector<ChainCamera>& chain) {
  std::ostringstream poses, intrinsics, resolutions;
  for (std::ostringstream* o : {&poses, &intrinsics, &resolutions}) *o << std::setprecision(17);
  for (size_t n = 0; n < chain.size(); ++n) {
    const Intrinsics& c = chain[n].camera;
    const std::string who = chain[n].name.empty() ? "" : "camera " + chain[n].name + ": ";
    if (c.lens == LensModel::kSplined) {
      return Status::Error(who + "Basalt's calibration has no splined model (write p4pcal's camera file or mrcal's)");
    }
    if (Status s = c.Validate(); !s.ok()) return chain[n].name.empty() ? s : s.WithContext("camera " + chain[n].name);
    std::vector<std::string> names = {"fx", "fy", "cx", "cy"};
    std::string type = "pinhole";
    if (c.lens == LensModel::kKannalaBrandt) {
      type = "kb4";
      names.insert(names.end(), {"k1", "k2", "k3", "k4"});
    } else if (c.lens == LensModel::kDoubleSphere) {
      type = "ds";
      names.insert(names.end(), {"xi", "alpha"});
    } else if (!c.distortion.IsZero()) {
      return Status::Error(who + "Basalt has no Brown-Conrady model: calibrate with " +
                           OptionFlag(CalibrateOptionFields(), "model", "kb4") + " or ds (or pinhole)");
    }
    // Basalt's T_imu_cam: x_imu = T x_cam, metres, the quaternion (x, y, z, w); the reference is the IMU.
    const Pose& camera_from_reference = chain[n].camera_from_reference;
    const Eigen::Matrix3d r = camera_from_reference.rotation.transpose();
    const Eigen::Vector3d p = -r * camera_from_reference.translation_mm / 1000.0;
    const Eigen::Quaterniond q = QuaternionFromRotation(r);
    const char* sep = n == 0 ? "" : ", ";
    poses << sep << "{\"px\": " << p(0) << ", \"py\": " << p(1) << ", \"pz\": " << p(2) << ", \"qx\": " << q.x()
          << ", \"qy\": " << q.y() << ", \"qz\": " << q.z() << ", \"qw\": " << q.w() << "}";
    const IntrinsicParameters k = c.Parameters();
    intrinsics << sep << "{\"camera_type\": \"" << type << "\", \"intrinsics\": {";
    for (size_t i = 0; i < names.size(); ++i) {
      intrinsics << (i == 0 ? "" : ", ") << "\"" << names[i] << "\": " << k[IntrinsicParameterIndex(names[i])];
    }
    intrinsics << "}}";
    resolutions << sep << "[" << c.width_px << ", " << c.height_px << "]";
  }
  return "{\n  \"value0\": {\n    \"T_imu_cam\": [" + poses.str() + "],\n    \"intrinsics\": [" + intrinsics.str() +
         "],\n    \"resolution\": [" + resolutions.str() + "]\n  }\n}\n";
}

}  // namespace internal

StatusOr<std::string> BasaltCalibrationJson(const Intrinsics& camera) {
  return internal::BasaltCalibrationText({{"", camera, Pose{}, {}, ""}});
}

}  // namespace p4pcal
