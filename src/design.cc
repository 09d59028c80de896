#include "p4pcal/design.h"

#include <cmath>
#include <set>
#include <string>
#include <vector>

#include <yaml-cpp/yaml.h>

#include "p4pcal/io.h"

namespace p4pcal {
namespace {

// Reads typed values out of a YAML tree; every error names the key's full path.
class Reader {
 public:
  explicit Reader(std::string source) : source_(std::move(source)) {}

  Status Error(const std::string& key, const std::string& what) const {
    return Status::Error(source_ + ": " + key + ": " + what);
  }

  // The map at `node`, with every key among `allowed` (typos are errors, not ignored).
  Status CheckMap(const YAML::Node& node, const std::string& key,
                  const std::set<std::string>& allowed) const {
    if (!node.IsMap()) return Error(key.empty() ? "(top level)" : key, "must be a map");
    for (const auto& entry : node) {
      const std::string name = entry.first.as<std::string>();
      if (!allowed.count(name)) return Error(Join(key, name), "unknown key");
    }
    return Status::Ok();
  }

  Status Number(const YAML::Node& node, const std::string& key, double* value) const {
    if (!node.IsDefined() || node.IsNull()) return Error(key, "missing");
    if (!node.IsScalar()) return Error(key, "must be a number");
    try {
      *value = node.as<double>();
    } catch (const YAML::Exception&) {
      return Error(key, "must be a number, got '" + node.Scalar() + "'");
    }
    if (!std::isfinite(*value)) return Error(key, "must be finite");
    return Status::Ok();
  }

  Status PositiveNumber(const YAML::Node& node, const std::string& key, double* value) const {
    if (Status s = Number(node, key, value); !s.ok()) return s;
    if (!(*value > 0)) return Error(key, "must be positive");
    return Status::Ok();
  }

  Status Integer(const YAML::Node& node, const std::string& key, int* value) const {
    double v = 0;
    if (Status s = Number(node, key, &v); !s.ok()) return s;
    if (v != std::floor(v) || std::abs(v) > 1e9) return Error(key, "must be an integer");
    *value = static_cast<int>(v);
    return Status::Ok();
  }

  // A list of exactly `size` numbers.
  Status Numbers(const YAML::Node& node, const std::string& key, size_t size,
                 std::vector<double>* values) const {
    if (!node.IsDefined() || node.IsNull()) return Error(key, "missing");
    if (!node.IsSequence() || node.size() != size) {
      return Error(key, "must be a list of " + std::to_string(size) + " numbers");
    }
    values->assign(size, 0.0);
    for (size_t i = 0; i < size; ++i) {
      if (Status s = Number(node[i], key + "[" + std::to_string(i) + "]", &(*values)[i]); !s.ok()) {
        return s;
      }
    }
    return Status::Ok();
  }

  // A number x meaning [x, x], or a list [x, y].
  Status Pair(const YAML::Node& node, const std::string& key, Eigen::Vector2d* value) const {
    if (node.IsScalar()) {
      double v = 0;
      if (Status s = Number(node, key, &v); !s.ok()) return s;
      *value = Eigen::Vector2d(v, v);
      return Status::Ok();
    }
    std::vector<double> v;
    if (Status s = Numbers(node, key, 2, &v); !s.ok()) return s;
    *value = Eigen::Vector2d(v[0], v[1]);
    return Status::Ok();
  }

  static std::string Join(const std::string& parent, const std::string& key) {
    return parent.empty() ? key : parent + "." + key;
  }

 private:
  std::string source_;
};

Status ParseCamera(const Reader& r, const YAML::Node& node, Intrinsics* camera) {
  if (Status s = r.CheckMap(node, "camera",
                            {"focal_length_mm", "pixel_size_um", "fx_px", "fy_px",
                             "principal_point_px", "resolution_px", "distortion"});
      !s.ok()) {
    return s;
  }
  const bool has_mm = node["focal_length_mm"].IsDefined();
  const bool has_px = node["fx_px"].IsDefined() || node["fy_px"].IsDefined();
  if (has_mm == has_px) {
    return r.Error("camera", "give either focal_length_mm with pixel_size_um, or fx_px and fy_px");
  }
  if (has_mm) {
    double focal_mm = 0;
    Eigen::Vector2d pixel_um;
    if (Status s = r.PositiveNumber(node["focal_length_mm"], "camera.focal_length_mm", &focal_mm);
        !s.ok()) {
      return s;
    }
    if (Status s = r.Pair(node["pixel_size_um"], "camera.pixel_size_um", &pixel_um); !s.ok()) {
      return s;
    }
    if (!(pixel_um.minCoeff() > 0)) return r.Error("camera.pixel_size_um", "must be positive");
    camera->fx_px = focal_mm * 1000.0 / pixel_um(0);
    camera->fy_px = focal_mm * 1000.0 / pixel_um(1);
  } else {
    if (Status s = r.PositiveNumber(node["fx_px"], "camera.fx_px", &camera->fx_px); !s.ok()) return s;
    if (Status s = r.PositiveNumber(node["fy_px"], "camera.fy_px", &camera->fy_px); !s.ok()) return s;
  }
  std::vector<double> v;
  if (Status s = r.Numbers(node["principal_point_px"], "camera.principal_point_px", 2, &v); !s.ok()) {
    return s;
  }
  camera->cx_px = v[0];
  camera->cy_px = v[1];
  if (Status s = r.Numbers(node["resolution_px"], "camera.resolution_px", 2, &v); !s.ok()) return s;
  if (v[0] != std::floor(v[0]) || v[1] != std::floor(v[1]) || v[0] < 1 || v[1] < 1 ||
      v[0] > 1e6 || v[1] > 1e6) {
    return r.Error("camera.resolution_px", "must be two positive integers");
  }
  camera->width_px = static_cast<int>(v[0]);
  camera->height_px = static_cast<int>(v[1]);
  if (node["distortion"].IsDefined()) {
    if (Status s = r.Numbers(node["distortion"], "camera.distortion", 5, &v); !s.ok()) return s;
    camera->distortion = {v[0], v[1], v[2], v[3], v[4]};
  }
  return Status::Ok();
}

// `key` is the node's path ("target", "alternative_targets[2]"); `extra` keys are allowed too.
Status ParseTarget(const Reader& r, const YAML::Node& node, PlanarTarget* target,
                   const std::string& key = "target", const std::set<std::string>& extra = {}) {
  std::set<std::string> allowed = {"type", "side_mm", "cols", "rows", "pitch_mm", "points_mm",
                                   "marker_diameter_mm", "centered"};
  allowed.insert(extra.begin(), extra.end());
  if (Status s = r.CheckMap(node, key, allowed); !s.ok()) return s;
  const YAML::Node type_node = node["type"];
  if (!type_node.IsDefined() || !type_node.IsScalar()) return r.Error(key + ".type", "missing");
  const std::string type = type_node.Scalar();
  double marker_mm = 0;
  if (node["marker_diameter_mm"].IsDefined()) {
    if (Status s = r.Number(node["marker_diameter_mm"], key + ".marker_diameter_mm", &marker_mm);
        !s.ok()) {
      return s;
    }
  }
  StatusOr<PlanarTarget> made = Status::Error("unset");
  if (type == "square") {
    double side = 0;
    if (Status s = r.PositiveNumber(node["side_mm"], key + ".side_mm", &side); !s.ok()) return s;
    made = MakeSquareTarget(side, marker_mm);
  } else if (type == "checkerboard" || type == "circles" || type == "acircles") {
    int cols = 0, rows = 0;
    double pitch = 0;
    bool centered = true;
    if (Status s = r.Integer(node["cols"], key + ".cols", &cols); !s.ok()) return s;
    if (Status s = r.Integer(node["rows"], key + ".rows", &rows); !s.ok()) return s;
    if (Status s = r.PositiveNumber(node["pitch_mm"], key + ".pitch_mm", &pitch); !s.ok()) return s;
    if (node["centered"].IsDefined()) {
      try {
        centered = node["centered"].as<bool>();
      } catch (const YAML::Exception&) {
        return r.Error(key + ".centered", "must be true or false");
      }
    }
    made = type == "checkerboard" ? MakeCheckerboardTarget(cols, rows, pitch, centered)
           : type == "circles"    ? MakeCirclesTarget(cols, rows, pitch, centered)
                                  : MakeAsymmetricCirclesTarget(cols, rows, pitch, centered);
    if (made.ok()) made->marker_diameter_mm = marker_mm;
  } else if (type == "points") {
    const YAML::Node points = node["points_mm"];
    if (!points.IsDefined()) return r.Error(key + ".points_mm", "missing");
    if (!points.IsSequence()) return r.Error(key + ".points_mm", "must be a list of [x, y]");
    std::vector<Eigen::Vector2d> list;
    for (size_t i = 0; i < points.size(); ++i) {
      std::vector<double> xy;
      if (Status s = r.Numbers(points[i], key + ".points_mm[" + std::to_string(i) + "]", 2, &xy);
          !s.ok()) {
        return s;
      }
      list.emplace_back(xy[0], xy[1]);
    }
    made = MakePointsTarget(std::move(list));
    if (made.ok()) made->marker_diameter_mm = marker_mm;
  } else {
    return r.Error(key + ".type",
                   "unknown type '" + type + "' (square, checkerboard, circles, acircles, points)");
  }
  if (!made.ok()) return r.Error(key, made.status().message());
  *target = std::move(*made);
  return Status::Ok();
}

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
    design->attitudes.push_back(Attitude::FromDegrees(v[0], v[1], v[2]));
  }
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
  return Status::Ok();
}

Status ParseAlternativeTargets(const Reader& r, const YAML::Node& node,
                               std::vector<TargetVariant>* variants) {
  if (!node.IsDefined()) return Status::Ok();
  if (!node.IsSequence()) return r.Error("alternative_targets", "must be a list of targets");
  for (size_t i = 0; i < node.size(); ++i) {
    const std::string key = "alternative_targets[" + std::to_string(i) + "]";
    TargetVariant variant;
    if (Status s = ParseTarget(r, node[i], &variant.target, key, {"group"}); !s.ok()) return s;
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

}  // namespace

StatusOr<SystemDesign> ParseSystemDesign(const std::string& yaml_text, const std::string& source) {
  const Reader r(source);
  try {
    const YAML::Node root = YAML::Load(yaml_text);
    if (Status s = r.CheckMap(root, "",
                              {"description", "camera", "target", "nominal", "errors", "estimators",
                               "alternative_targets"});
        !s.ok()) {
      return s;
    }
    SystemDesign design;
    for (const char* section : {"camera", "target", "nominal"}) {
      if (!root[section].IsDefined()) return r.Error(section, "missing");
    }
    if (Status s = ParseCamera(r, root["camera"], &design.camera); !s.ok()) return s;
    if (Status s = design.camera.Validate(); !s.ok()) return r.Error("camera", s.message());
    if (Status s = ParseTarget(r, root["target"], &design.target); !s.ok()) return s;
    if (Status s = ParseNominal(r, root["nominal"], &design); !s.ok()) return s;
    if (Status s = ParseErrors(r, root["errors"], &design.errors); !s.ok()) return s;
    if (Status s = ParseEstimators(r, root["estimators"], &design.estimators); !s.ok()) return s;
    if (Status s = ParseAlternativeTargets(r, root["alternative_targets"], &design.alternative_targets);
        !s.ok()) {
      return s;
    }
    return design;
  } catch (const YAML::Exception& e) {
    // Syntax errors carry their own line and column.
    return Status::Error(source + ": line " + std::to_string(e.mark.line + 1) + ": " + e.msg);
  }
}

StatusOr<SystemDesign> LoadSystemDesign(const std::string& path) {
  StatusOr<std::string> text = ReadFile(path);
  if (!text.ok()) return text.status();
  return ParseSystemDesign(*text, path);
}

SystemDesign SeedDesign() {
  // The built-in text is parsed by a test at build time; it cannot fail at run time.
  StatusOr<SystemDesign> design = ParseSystemDesign(SeedDesignYaml(), "built-in seed design");
  assert(design.ok());
  return std::move(design).value();
}

}  // namespace p4pcal
