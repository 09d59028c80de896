// SPDX-License-Identifier: Apache-2.0
#include "p4pcal/formats/design_file.h"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <set>
#include <string>
#include <utility>
#include <vector>

#include <Eigen/Geometry>
#include <yaml-cpp/yaml.h>

#include "p4pcal/analysis/design.h"
#include "p4pcal/base/attitude.h"
#include "p4pcal/base/io.h"
#include "p4pcal/formats/camera_file.h"
#include "formats/yaml_sections.h"

namespace p4pcal {
namespace {

using internal::ParseCamera;
using internal::ParseTarget;
using internal::Reader;


Status ParseNominal(const Reader& r, const YAML::Node& node, SystemDesign* design) {
  if (Status s = r.CheckMap(node, "nominal", {"translation_mm", "attitudes_deg"}); !s.ok()) return s;
  std::vector<double> v;
  if (Status s = r.Numbers(node["translation_mm"], "nominal.translation_mm", 3, &v); !s.ok()) {
    return s;
  }
  design->translation_mm = Eigen::Vector3d(v[0], v[1], v[2]);
  if (!(v[2] > 0)) return r.Error("nominal.translation_mm[2]", "Tz must be positive");
  const YAML::Node attitudes = node["attitudes_deg"];
  if (!attitudes.IsDefined()) return r.Error("nominal.attitudes_deg", "missing");
  if (!attitudes.IsSequence() || attitudes.size() == 0) {
    return r.Error("nominal.attitudes_deg", "must be a non-empty list of [azimuth, pitch, roll]");
  }
  for (size_t i = 0; i < attitudes.size(); ++i) {
    const std::string key = "nominal.attitudes_deg[" + std::to_string(i) + "]";
    if (Status s = r.Numbers(attitudes[i], key, 3, &v); !s.ok()) return s;
    if (std::abs(v[1]) >= 90) return r.Error(key, "pitch must be within (-90, 90) deg");
    if (std::abs(v[0]) > 360 || std::abs(v[2]) > 360) return r.Error(key, "azimuth and roll must be within [-360, 360] deg");
    design->attitudes.push_back(Attitude::FromDegrees(v[0], v[1], v[2]));
  }
  return Status::Ok();
}

// `visibility: SPEC` (visibility.h), default all.
Status ParseVisibility(const Reader& r, const YAML::Node& node, const PlanarTarget& target, Visibility* visibility) {
  if (!node.IsDefined()) return Status::Ok();
  if (!node.IsScalar()) return r.Error("visibility", "must be all, in_image, in_image:MARGIN_PX or points:IDS");
  StatusOr<Visibility> parsed = Visibility::Parse(node.Scalar());
  if (!parsed.ok()) return r.Error("visibility", parsed.status().message());
  if (Status s = parsed->Validate(target); !s.ok()) return r.Error("visibility", s.message());
  *visibility = std::move(*parsed);
  return Status::Ok();
}

Status ParseErrors(const Reader& r, const YAML::Node& node, ErrorSources* errors) {
  if (!node.IsDefined()) return Status::Ok();  // every source defaults to zero
  if (Status s = r.CheckMap(node, "errors",
                            {"image_noise_px", "distortion_percent", "principal_point_px",
                             "focal_length_percent", "target_points_mm"});
      !s.ok()) {
    return s;
  }
  const std::pair<const char*, double*> scalars[] = {
      {"image_noise_px", &errors->image_noise_px},
      {"distortion_percent", &errors->distortion_percent},
      {"focal_length_percent", &errors->focal_length_percent},
      {"target_points_mm", &errors->target_points_mm}};
  for (const auto& [key, value] : scalars) {
    if (!node[key].IsDefined()) continue;
    const std::string path = std::string("errors.") + key;
    if (Status s = r.Number(node[key], path, value); !s.ok()) return s;
    if (*value < 0) return r.Error(path, "must not be negative");
  }
  if (node["principal_point_px"].IsDefined()) {
    if (Status s = r.Pair(node["principal_point_px"], "errors.principal_point_px",
                          &errors->principal_point_px);
        !s.ok()) {
      return s;
    }
  }
  // The limits of physical sense (budget.h), named by the file and the section's key.
  if (Status s = errors->Validate(); !s.ok()) return r.Error("errors", s.message());
  return Status::Ok();
}

// rig.cameras: each other camera's name and camera_from_reference (rotation_deg its rotation vector).
Status ParseRigCameras(const Reader& r, const YAML::Node& node, RigDesign* out) {
  RigDesign& rig = *out;
  std::vector<double> v;
  if (node["toe_in_deg"].IsDefined()) return r.Error("rig.toe_in_deg", "goes with baseline_mm (a camera of the list has its rotation_deg)");
  const YAML::Node cameras = node["cameras"];
  if (!cameras.IsSequence() || cameras.size() == 0) return r.Error("rig.cameras", "must be a non-empty list of cameras");
  for (size_t i = 0; i < cameras.size(); ++i) {
    const std::string key = "rig.cameras[" + std::to_string(i) + "]";
    if (Status s = r.CheckMap(cameras[i], key, {"name", "rotation_deg", "translation_mm"}); !s.ok()) return s;
    if (!cameras[i]["name"].IsScalar() || cameras[i]["name"].Scalar().empty()) return r.Error(key + ".name", "missing");
    const std::string name = cameras[i]["name"].Scalar();
    if (name == "reference" || std::find(rig.names.begin(), rig.names.end(), name) != rig.names.end()) {
      return r.Error(key + ".name", "'" + name + "' names another camera (the design's own is 'reference')");
    }
    Pose pose;
    if (Status s = r.Numbers(cameras[i]["translation_mm"], key + ".translation_mm", 3, &v); !s.ok()) return s;
    pose.translation_mm = Eigen::Vector3d(v[0], v[1], v[2]);
    if (cameras[i]["rotation_deg"].IsDefined()) {
      if (Status s = r.Numbers(cameras[i]["rotation_deg"], key + ".rotation_deg", 3, &v); !s.ok()) return s;
      pose.rotation = RotationFromRvec(Eigen::Vector3d(v[0], v[1], v[2]) * M_PI / 180);
    }
    rig.names.push_back(name);
    rig.camera_from_reference.push_back(pose);
  }
  return Status::Ok();
}

// `rig:` (docs/config.md): the other cameras as a list (name, rotation_deg: the rotation vector of
// camera_from_reference, translation_mm) or as baseline_mm and toe_in_deg (one camera, "right",
// baseline_mm along the reference's x and turned toe_in_deg about its y axis towards it); points_mm,
// the working points (default the nominal translation); calibration: each pose component's sigma.
Status ParseRig(const Reader& r, const YAML::Node& node, SystemDesign* design) {
  if (!node.IsDefined()) return Status::Ok();
  if (Status s = r.CheckMap(node, "rig", {"cameras", "baseline_mm", "toe_in_deg", "points_mm", "calibration"}); !s.ok()) return s;
  RigDesign rig;
  if (node["cameras"].IsDefined() == node["baseline_mm"].IsDefined()) {
    return r.Error("rig", "give the other cameras as cameras (a list) or as baseline_mm, one of them");
  }
  std::vector<double> v;
  if (node["baseline_mm"].IsDefined()) {
    double baseline = 0, toe_in = 0;
    if (Status s = r.Number(node["baseline_mm"], "rig.baseline_mm", &baseline); !s.ok()) return s;
    if (!(baseline > 0)) return r.Error("rig.baseline_mm", "must be positive");
    if (node["toe_in_deg"].IsDefined()) {
      if (Status s = r.Number(node["toe_in_deg"], "rig.toe_in_deg", &toe_in); !s.ok()) return s;
      if (std::abs(toe_in) >= 90) return r.Error("rig.toe_in_deg", "must be within (-90, 90) deg");
    }
    const Eigen::Matrix3d turn = Eigen::AngleAxisd(-toe_in * M_PI / 180, Eigen::Vector3d::UnitY()).toRotationMatrix();
    rig.names.push_back("right");
    rig.camera_from_reference.push_back({turn, -turn * Eigen::Vector3d(baseline, 0, 0)});
  } else if (Status s = ParseRigCameras(r, node, &rig); !s.ok()) {
    return s;
  }
  const YAML::Node points = node["points_mm"];
  if (!points.IsDefined()) {
    rig.points_mm.push_back(design->translation_mm);
  } else {
    if (!points.IsSequence() || points.size() == 0) return r.Error("rig.points_mm", "must be a non-empty list of [x, y, z]");
    for (size_t i = 0; i < points.size(); ++i) {
      if (Status s = r.Numbers(points[i], "rig.points_mm[" + std::to_string(i) + "]", 3, &v); !s.ok()) return s;
      rig.points_mm.emplace_back(v[0], v[1], v[2]);
    }
  }
  const YAML::Node calibration = node["calibration"];
  if (calibration.IsDefined()) {
    if (Status s = r.CheckMap(calibration, "rig.calibration", {"rotation_deg", "translation_mm"}); !s.ok()) return s;
    for (const auto& [key, value] : {std::pair<const char*, double*>{"rotation_deg", &rig.rotation_sigma_deg},
                                     {"translation_mm", &rig.translation_sigma_mm}}) {
      if (!calibration[key].IsDefined()) continue;
      const std::string path = std::string("rig.calibration.") + key;
      if (Status s = r.Number(calibration[key], path, value); !s.ok()) return s;
      if (*value < 0) return r.Error(path, "must not be negative");
    }
  }
  design->rig = std::move(rig);
  return Status::Ok();
}

// `points` counts the design's target points so far (the main target's on entry).
Status ParseAlternativeTargets(const Reader& r, const YAML::Node& node, long long points,
                               std::vector<TargetVariant>* variants) {
  if (!node.IsDefined()) return Status::Ok();
  if (!node.IsSequence()) return r.Error("alternative_targets", "must be a list of targets");
  for (size_t i = 0; i < node.size(); ++i) {
    const std::string key = "alternative_targets[" + std::to_string(i) + "]";
    TargetVariant variant;
    if (Status s = ParseTarget(r, node[i], &variant.target, key, {"group"}); !s.ok()) return s;
    points += variant.target.size();
    if (points > kMaxDesignTargetPoints) {
      return r.Error(key, "the design's targets hold more than " + std::to_string(kMaxDesignTargetPoints) +
                              " points together, the most one design supports");
    }
    if (node[i]["group"].IsDefined()) {
      if (!node[i]["group"].IsScalar()) return r.Error(key + ".group", "must be a name");
      variant.group = node[i]["group"].Scalar();
    }
    variants->push_back(std::move(variant));
  }
  return Status::Ok();
}

Status ParseEstimators(const Reader& r, const YAML::Node& node, std::vector<Estimator>* list) {
  if (!node.IsDefined()) {
    *list = {Estimator::kPaper, Estimator::kClosedForm};
    return Status::Ok();
  }
  if (!node.IsSequence() || node.size() == 0) {
    return r.Error("estimators", "must be a non-empty list such as [paper, closed_form]");
  }
  for (size_t i = 0; i < node.size(); ++i) {
    const std::string key = "estimators[" + std::to_string(i) + "]";
    if (!node[i].IsScalar()) return r.Error(key, "must be an estimator name");
    StatusOr<Estimator> e = ParseEstimator(node[i].Scalar());
    if (!e.ok()) return r.Error(key, e.status().message());
    list->push_back(*e);
  }
  return Status::Ok();
}

// Sets `key` (a.b[i].c) in `root` to `value`; false with *error when its parent is not there.
bool SetKey(YAML::Node root, const std::string& key, const std::string& value, std::string* error) {
  YAML::Node node;
  node.reset(root);  // rebinds: `node = root` would assign into the tree
  size_t at = 0;
  while (at < key.size()) {
    const size_t end = std::min(key.find('.', at), key.size());
    std::string segment = key.substr(at, end - at);
    const bool last = end == key.size();
    std::vector<long> indices;
    for (size_t open = segment.find('['); open != std::string::npos; open = segment.find('[')) {
      const size_t close = segment.find(']', open);
      char* stop = nullptr;
      const long index = std::strtol(segment.c_str() + open + 1, &stop, 10);
      if (close == std::string::npos || stop != segment.c_str() + close || index < 0) {
        *error = "'" + segment + "' is not NAME or NAME[INDEX]";
        return false;
      }
      indices.push_back(index);
      segment.erase(open, close - open + 1);
    }
    if (!segment.empty()) {
      if (!node.IsMap()) {
        *error = "'" + segment + "' is inside something that is not a map";
        return false;
      }
      if (last && indices.empty()) {
        node[segment] = value;
        return true;
      }
      if (!node[segment].IsDefined()) {
        *error = "'" + segment + "' is not in the file";
        return false;
      }
      node.reset(node[segment]);
    }
    for (size_t i = 0; i < indices.size(); ++i) {
      if (!node.IsSequence() || indices[i] >= static_cast<long>(node.size())) {
        *error = "the file has no entry [" + std::to_string(indices[i]) + "] there";
        return false;
      }
      if (last && i + 1 == indices.size()) {
        node[indices[i]] = value;
        return true;
      }
      node.reset(node[indices[i]]);
    }
    at = end + 1;
  }
  *error = "empty key";
  return false;
}

std::string ValueText(double value) {
  return value == std::round(value) && std::abs(value) < 1e15 ? std::to_string(static_cast<long long>(value))
                                                              : FormatNumber(value, 12);
}

// The design's camera: its section (yaml_sections.h), or `camera: {file: CAMERA}`, a camera file of
// any lens p4pcal has (camera_file.h: a splined or fisheye calibration, mrcal's .cameramodel), its
// path as given (relative to the current directory, as the command line's paths).
Status ParseDesignCamera(const Reader& r, const YAML::Node& node, Intrinsics* camera) {
  if (!node.IsMap() || !node["file"].IsDefined()) return ParseCamera(r, node, camera);
  if (node.size() != 1) return r.Error("camera", "file: a camera file replaces the section's other keys");
  if (!node["file"].IsScalar() || node["file"].Scalar().empty()) return r.Error("camera.file", "must be a path");
  StatusOr<Intrinsics> loaded = LoadCameraFile(node["file"].Scalar());
  if (!loaded.ok()) return r.Error("camera.file", loaded.status().message());
  *camera = *std::move(loaded);
  return Status::Ok();
}

}  // namespace

StatusOr<SystemDesign> ParseSystemDesign(const std::string& yaml_text, const std::string& source) {
  const Reader r(source);
  try {
    StatusOr<YAML::Node> document = internal::LoadSingleDocument(yaml_text, source);
    if (!document.ok()) return document.status();
    const YAML::Node root = *document;
    if (Status s = r.CheckMap(root, "",
                              {"description", "camera", "target", "nominal", "visibility", "errors", "estimators",
                               "alternative_targets", "rig"});
        !s.ok()) {
      return s;
    }
    SystemDesign design;
    for (const char* section : {"camera", "target", "nominal"}) {
      if (!root[section].IsDefined()) return r.Error(section, "missing");
    }
    if (Status s = ParseDesignCamera(r, root["camera"], &design.camera); !s.ok()) return s;
    if (Status s = design.camera.Validate(); !s.ok()) return r.Error("camera", s.message());
    if (Status s = ParseTarget(r, root["target"], &design.target); !s.ok()) return s;
    if (Status s = ParseNominal(r, root["nominal"], &design); !s.ok()) return s;
    if (Status s = ParseVisibility(r, root["visibility"], design.target, &design.visibility); !s.ok()) return s;
    if (Status s = ParseErrors(r, root["errors"], &design.errors); !s.ok()) return s;
    if (Status s = ParseEstimators(r, root["estimators"], &design.estimators); !s.ok()) return s;
    if (Status s = ParseAlternativeTargets(r, root["alternative_targets"], design.target.size(),
                                           &design.alternative_targets);
        !s.ok()) {
      return s;
    }
    if (Status s = ParseRig(r, root["rig"], &design); !s.ok()) return s;
    return design;
  } catch (const YAML::Exception& e) {
    // Syntax errors carry their own line and column.
    return internal::YamlError(source, e);
  }
}

StatusOr<SystemDesign> LoadSystemDesign(const std::string& path) {
  StatusOr<std::string> text = ReadFile(path);
  if (!text.ok()) return text.status();
  return ParseSystemDesign(*text, path);
}

StatusOr<std::string> SetDesignValues(const std::string& yaml_text, const std::string& source,
                                      const std::vector<std::string>& keys, const std::vector<double>& values) {
  if (keys.size() != values.size()) return Status::Error(source + ": vary: " + std::to_string(keys.size()) + " keys, " + std::to_string(values.size()) + " values");
  try {
    StatusOr<YAML::Node> document = internal::LoadSingleDocument(yaml_text, source);
    if (!document.ok()) return document.status();
    for (size_t i = 0; i < keys.size(); ++i) {
      std::string error;
      if (!SetKey(*document, keys[i], ValueText(values[i]), &error)) {
        return Status::Error(source + ": vary: " + keys[i] + ": " + error);
      }
    }
    YAML::Emitter out;
    out << *document;
    return std::string(out.c_str()) + "\n";
  } catch (const YAML::Exception& e) {
    return internal::YamlError(source, e);
  }
}

DesignBuilder DesignTextBuilder(std::string yaml_text, std::string source, std::vector<std::string> keys) {
  return [text = std::move(yaml_text), source = std::move(source),
          keys = std::move(keys)](const std::vector<double>& values) -> StatusOr<SystemDesign> {
    StatusOr<std::string> varied = SetDesignValues(text, source, keys, values);
    if (!varied.ok()) return varied.status();
    std::string named = source + " with";
    for (size_t i = 0; i < keys.size(); ++i) named += (i ? ", " : " ") + keys[i] + " = " + ValueText(values[i]);
    return ParseSystemDesign(*varied, named);
  };
}

SystemDesign SeedDesign() {
  // The built-in text is parsed by a test; should it ever fail, value() aborts naming why.
  StatusOr<SystemDesign> design = ParseSystemDesign(SeedDesignYaml(), "built-in seed design");
  return std::move(design).value();
}

}  // namespace p4pcal
