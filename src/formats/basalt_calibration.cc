// SPDX-License-Identifier: Apache-2.0
// Basalt's calibration JSON (camera_file.h): its first camera read, one camera written.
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

#include "p4pcal/base/camera.h"
#include "p4pcal/base/option_fields.h"
#include "p4pcal/calibration/calibration.h"
#include "p4pcal/formats/camera_file.h"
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

StatusOr<std::string> BasaltCalibrationJson(const Intrinsics& c) {
  if (c.lens == LensModel::kSplined) return Status::Error("Basalt's calibration has no splined model (write p4pcal's camera file or mrcal's)");
  if (Status s = c.Validate(); !s.ok()) return s;
  std::vector<std::string> names = {"fx", "fy", "cx", "cy"};
  std::string type = "pinhole";
  if (c.lens == LensModel::kKannalaBrandt) {
    type = "kb4";
    names.insert(names.end(), {"k1", "k2", "k3", "k4"});
  } else if (c.lens == LensModel::kDoubleSphere) {
    type = "ds";
    names.insert(names.end(), {"xi", "alpha"});
  } else if (!c.distortion.IsZero()) {
    return Status::Error("Basalt has no Brown-Conrady model: calibrate with " +
                         OptionFlag(CalibrateOptionFields(), "model", "kb4") + " or ds (or pinhole)");
  }
  const IntrinsicParameters p = c.Parameters();
  std::ostringstream out;
  out << std::setprecision(17);
  out << "{\n  \"value0\": {\n    \"T_imu_cam\": [{\"px\": 0.0, \"py\": 0.0, \"pz\": 0.0, \"qx\": 0.0, \"qy\": 0.0, \"qz\": 0.0, "
         "\"qw\": 1.0}],\n    \"intrinsics\": [{\"camera_type\": \"" << type << "\", \"intrinsics\": {";
  for (size_t i = 0; i < names.size(); ++i) {
    out << (i == 0 ? "" : ", ") << "\"" << names[i] << "\": " << p[IntrinsicParameterIndex(names[i])];
  }
  out << "}}],\n    \"resolution\": [[" << c.width_px << ", " << c.height_px << "]]\n  }\n}\n";
  return out.str();
}

}  // namespace p4pcal
