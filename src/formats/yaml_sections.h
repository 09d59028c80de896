// SPDX-License-Identifier: Apache-2.0
// Private: typed, key-naming readers for the YAML sections that several files share (the
// camera and target maps of designs, camera files and target files).
#pragma once

#include <cmath>
#include <set>
#include <string>
#include <vector>

#include <yaml-cpp/yaml.h>

#include "p4pcal/base/camera.h"
#include "p4pcal/base/error.h"
#include "p4pcal/base/target.h"

namespace p4pcal::internal {

// "SOURCE: KEY: WHAT" (no "SOURCE: " when source is empty): the one shape of a file's key error.
inline Status Error(const std::string& source, const std::string& key, const std::string& what) {
  return Status::Error((source.empty() ? "" : source + ": ") + key + ": " + what);
}

// Reads typed values out of a YAML tree; every error names the key's full path.
class Reader {
 public:
  explicit Reader(std::string source) : source_(std::move(source)) {}

  Status Error(const std::string& key, const std::string& what) const {
    return internal::Error(source_, key, what);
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

// A yaml-cpp exception as one line naming the source (and the line, when known).
inline Status YamlError(const std::string& source, const YAML::Exception& e) {
  if (e.mark.is_null()) return Status::Error(source + ": " + e.msg);
  return Status::Error(source + ": line " + std::to_string(e.mark.line + 1) + ": " + e.msg);
}

// The one YAML document of `text`. Duplicate keys in any map (yaml-cpp keeps the first
// silently), a second document, nesting past yaml-cpp's limit (500 levels) or more than
// 200 000 nodes are errors naming the line. Throws YAML::Exception on a syntax error, as
// YAML::Load does.
StatusOr<YAML::Node> LoadSingleDocument(const std::string& text, const std::string& source);

// Whether `text`, read as YAML, nests at most `max_depth` levels (flow brackets, block
// indentation and block sequence dashes; brackets in quotes counted too): an error naming the
// line where it goes deeper. For parsers that recurse without a limit: OpenCV's FileStorage
// overflowed its stack on a camera matrix in 100 000 brackets.
Status CheckNestingDepth(const std::string& text, const std::string& source, int max_depth);

// The camera map (keys of docs/config.md `camera.*`) at `key`.
Status ParseCamera(const Reader& r, const YAML::Node& node, Intrinsics* camera,
                   const std::string& key = "camera");

// A Kalibr camchain file (a map of cam0, cam1, ... each with a camera_model), and its first
// camera (cam0): kalibr_camchain.cc.
bool IsKalibrCamchain(const YAML::Node& root);
Status ParseKalibrCamera(const Reader& r, const YAML::Node& root, Intrinsics* camera);
// Basalt's calibration JSON ({"value0": {"intrinsics": [...], "resolution": [...]}}) and its first
// camera: basalt_calibration.cc.
bool IsBasaltCalibration(const YAML::Node& root);
Status ParseBasaltCamera(const Reader& r, const YAML::Node& root, Intrinsics* camera);

// A Kalibr target file (target_type: aprilgrid | checkerboard | circlegrid, lengths in metres) at
// its top level; an error names the missing or unknown key.
StatusOr<PlanarTarget> ParseKalibrTarget(const Reader& r, const YAML::Node& root);

// The target map at `key` ("target", "alternative_targets[2]"); `extra` keys are allowed too.
Status ParseTarget(const Reader& r, const YAML::Node& node, PlanarTarget* target,
                   const std::string& key = "target", const std::set<std::string>& extra = {});

}  // namespace p4pcal::internal
