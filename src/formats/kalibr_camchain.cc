// SPDX-License-Identifier: Apache-2.0
// Kalibr's camchain YAML (camera_file.h, rig_file.h): one camera of it read, a camera or a rig's
// chain written.
//   cam0:
//     camera_model: pinhole | ds          intrinsics: [fu, fv, pu, pv] | [xi, alpha, fu, fv, pu, pv]
//     distortion_model: radtan | equidistant | none
//     distortion_coeffs: [k1, k2, r1, r2] | [k1, k2, k3, k4] | []
//     resolution: [width, height]
// (Kalibr's radtan is OpenCV's k1 k2 p1 p2; its equidistant is cv::fisheye's kb4.) Other keys
// (T_cam_imu, cam_overlaps, rostopic, ...) are Kalibr's own and are left alone.
#include <string>
#include <vector>

#include <yaml-cpp/yaml.h>

#include "p4pcal/base/camera.h"
#include "p4pcal/base/option_fields.h"
#include "p4pcal/calibration/calibration.h"
#include "p4pcal/base/io.h"
#include "p4pcal/formats/camera_file.h"
#include "formats/chain_files.h"
#include "formats/yaml_sections.h"

namespace p4pcal {
namespace internal {

bool IsKalibrCamchain(const YAML::Node& root) {
  if (!root.IsMap()) return false;
  for (const auto& entry : root) {
    if (entry.second.IsMap() && entry.second["camera_model"].IsDefined()) return true;
  }
  return false;
}

namespace {

Status KalibrDistortion(const Reader& r, const YAML::Node& cam, const std::string& key, Intrinsics* camera) {
  std::string model = "none";
  if (cam["distortion_model"].IsDefined()) {
    if (!cam["distortion_model"].IsScalar()) return r.Error(key + ".distortion_model", "must be a name");
    model = cam["distortion_model"].as<std::string>();
  }
  const size_t count = model == "none" ? 0 : model == "radtan" || model == "equidistant" || model == "equi" ? 4 : 99;
  if (count == 99) {
    return r.Error(key + ".distortion_model", "'" + model + "' is not supported (radtan, equidistant, none)");
  }
  std::vector<double> d;
  if (count > 0 || cam["distortion_coeffs"].IsDefined()) {
    if (Status s = r.Numbers(cam["distortion_coeffs"], key + ".distortion_coeffs", count, &d); !s.ok()) return s;
  }
  if (model == "radtan") {
    camera->distortion.k1 = d[0];
    camera->distortion.k2 = d[1];
    camera->distortion.p1 = d[2];
    camera->distortion.p2 = d[3];
  } else if (count == 4) {
    if (camera->lens == LensModel::kDoubleSphere) {
      return r.Error(key + ".distortion_model", "a ds camera has no distortion model (none)");
    }
    camera->lens = LensModel::kKannalaBrandt;
    camera->distortion.k1 = d[0];
    camera->distortion.k2 = d[1];
    camera->distortion.k3 = d[2];
    camera->distortion.k4 = d[3];
  }
  if (camera->lens == LensModel::kDoubleSphere && model == "radtan") {
    return r.Error(key + ".distortion_model", "a ds camera has no distortion model (none)");
  }
  return Status::Ok();
}

}  // namespace

// The reference camera, cam0. A camchain whose cameras do not include cam0 (cam3 and cam7) is an
// error naming them: which one is meant is the user's to say, not the file order's.
Status ParseKalibrCamera(const Reader& r, const YAML::Node& root, Intrinsics* camera) {
  std::string key, names;
  for (const auto& entry : root) {
    const std::string name = entry.first.as<std::string>();
    if (!entry.second.IsMap() || !entry.second["camera_model"].IsDefined()) continue;
    names += (names.empty() ? "" : ", ") + name;
    if (name == "cam0") key = name;
  }
  if (key.empty()) {
    return r.Error("cam0", "missing (the camchain holds " + names + "): p4pcal reads one camera, cam0");
  }
  const YAML::Node cam = root[key];
  if (!cam["camera_model"].IsScalar()) return r.Error(key + ".camera_model", "must be a name");
  if (!cam["intrinsics"].IsDefined()) return r.Error(key + ".intrinsics", "missing");
  const std::string model = cam["camera_model"].as<std::string>();
  std::vector<double> in;
  if (model == "pinhole") {
    if (Status s = r.Numbers(cam["intrinsics"], key + ".intrinsics", 4, &in); !s.ok()) return s;
    in.insert(in.begin(), {0.0, 0.0});
  } else if (model == "ds") {
    if (Status s = r.Numbers(cam["intrinsics"], key + ".intrinsics", 6, &in); !s.ok()) return s;
    camera->lens = LensModel::kDoubleSphere;
    camera->distortion.xi = in[0];
    camera->distortion.alpha = in[1];
  } else {
    return r.Error(key + ".camera_model", "'" + model + "' is not supported (pinhole, ds)");
  }
  camera->fx_px = in[2];
  camera->fy_px = in[3];
  camera->cx_px = in[4];
  camera->cy_px = in[5];
  if (Status s = KalibrDistortion(r, cam, key, camera); !s.ok()) return s;
  std::vector<double> size;
  if (Status s = r.Numbers(cam["resolution"], key + ".resolution", 2, &size); !s.ok()) return s;
  if (size[0] != static_cast<int>(size[0]) || size[1] != static_cast<int>(size[1])) {
    return r.Error(key + ".resolution", "must be two integers (width, height px)");
  }
  camera->width_px = static_cast<int>(size[0]);
  camera->height_px = static_cast<int>(size[1]);
  return Status::Ok();
}

}  // namespace internal

namespace internal {

StatusOr<std::string> KalibrCamchainText(const std::vector<ChainCamera>& chain) {
  YAML::Emitter out;
  out.SetDoublePrecision(17);
  out << YAML::BeginMap;
  for (size_t n = 0; n < chain.size(); ++n) {
    const Intrinsics& c = chain[n].camera;
    const std::string key = "cam" + std::to_string(n);
    const std::string who = chain[n].name.empty() ? "" : "camera " + chain[n].name + ": ";
    if (c.lens == LensModel::kSplined) {
      return Status::Error(who + "Kalibr's camchain has no splined model (write p4pcal's camera file or mrcal's)");
    }
    if (Status s = c.Validate(); !s.ok()) return chain[n].name.empty() ? s : s.WithContext("camera " + chain[n].name);
    const Distortion& d = c.distortion;
    std::vector<double> intrinsics = {c.fx_px, c.fy_px, c.cx_px, c.cy_px}, coefficients;
    std::string model = "pinhole", distortion = "none";
    if (c.lens == LensModel::kDoubleSphere) {
      model = "ds";
      intrinsics.insert(intrinsics.begin(), {d.xi, d.alpha});
    } else if (c.lens == LensModel::kKannalaBrandt) {
      distortion = "equidistant";
      coefficients = {d.k1, d.k2, d.k3, d.k4};
    } else if (!d.IsZero()) {
      if (d.k3 != 0 || d.IsRational()) {
        return Status::Error(who + "Kalibr's radtan model has k1 k2 p1 p2 only: this camera's k3..k6 (" +
                             FormatNumber(d.k3, 6) + ", ...) cannot be written (calibrate with " +
                             OptionFlag(CalibrateOptionFields(), "model", "opencv4") + ")");
      }
      distortion = "radtan";
      coefficients = {d.k1, d.k2, d.p1, d.p2};
    }
    out << YAML::Key << key << YAML::Value << YAML::BeginMap;
    if (n > 0) {
      // Kalibr's T_cn_cnm1: x_cam(n) = T x_cam(n-1), 4 x 4, metres.
      const Pose& a = chain[n].camera_from_reference;
      const Pose& b = chain[n - 1].camera_from_reference;
      const Pose t = {a.rotation * b.rotation.transpose(), a.translation_mm - a.rotation * b.rotation.transpose() * b.translation_mm};
      out << YAML::Key << "T_cn_cnm1" << YAML::Value << YAML::BeginSeq;
      for (int row = 0; row < 4; ++row) {
        std::vector<double> r = {0.0, 0.0, 0.0, 1.0};
        if (row < 3) r = {t.rotation(row, 0), t.rotation(row, 1), t.rotation(row, 2), t.translation_mm(row) / 1000.0};
        out << YAML::Flow << r;
      }
      out << YAML::EndSeq;
    }
    if (!chain[n].overlaps.empty()) out << YAML::Key << "cam_overlaps" << YAML::Value << YAML::Flow << chain[n].overlaps;
    out << YAML::Key << "camera_model" << YAML::Value << model;
    out << YAML::Key << "intrinsics" << YAML::Value << YAML::Flow << intrinsics;
    out << YAML::Key << "distortion_model" << YAML::Value << distortion;
    out << YAML::Key << "distortion_coeffs" << YAML::Value << YAML::Flow << coefficients;
    out << YAML::Key << "resolution" << YAML::Value << YAML::Flow << std::vector<int>{c.width_px, c.height_px};
    // Kalibr's IMU-camera tool reads rostopic.
    if (!chain[n].rostopic.empty()) out << YAML::Key << "rostopic" << YAML::Value << chain[n].rostopic;
    out << YAML::EndMap;
  }
  out << YAML::EndMap;
  return std::string(out.c_str()) + "\n";
}

}  // namespace internal

StatusOr<std::string> KalibrCamchainYaml(const Intrinsics& camera, const std::string& rostopic) {
  return internal::KalibrCamchainText({{"", camera, Pose{}, {}, rostopic}});
}

}  // namespace p4pcal
