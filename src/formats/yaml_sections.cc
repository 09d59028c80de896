// SPDX-License-Identifier: Apache-2.0
#include "formats/yaml_sections.h"

#include <sstream>
#include <vector>

#include <yaml-cpp/depthguard.h>
#include <yaml-cpp/eventhandler.h>
#include <yaml-cpp/parser.h>

#include "p4pcal/base/coded_target.h"
#include "p4pcal/base/io.h"

namespace p4pcal::internal {

namespace {

// The camera map's `lens` and `distortion` (the lens's coefficients in its own order).
Status ParseLens(const Reader& r, const YAML::Node& node, const std::string& key, Intrinsics* camera) {
  std::vector<double> v;
  if (node["lens"].IsDefined()) {
    const std::string lens = node["lens"].IsScalar() ? node["lens"].Scalar() : "";
    if (lens == "kb4" || lens == "kannala_brandt") {
      camera->lens = LensModel::kKannalaBrandt;
    } else if (lens == "ds" || lens == "double_sphere") {
      camera->lens = LensModel::kDoubleSphere;
    } else if (lens != "brown_conrady") {
      return r.Error(key + ".lens", "must be brown_conrady, kb4 (Kannala-Brandt, cv::fisheye's) or ds (double sphere)");
    }
  }
  if (node["distortion"].IsDefined()) {
    // Brown-Conrady: k1 k2 p1 p2 k3; kb4: k1 k2 k3 k4; ds: xi alpha.
    const size_t count = camera->lens == LensModel::kBrownConrady ? 5 : camera->lens == LensModel::kKannalaBrandt ? 4 : 2;
    if (Status s = r.Numbers(node["distortion"], key + ".distortion", count, &v); !s.ok()) return s;
    Distortion& d = camera->distortion;
    d = {};
    if (count == 5) {
      d = {v[0], v[1], v[2], v[3], v[4]};
    } else if (count == 4) {
      d.k1 = v[0];
      d.k2 = v[1];
      d.k3 = v[2];
      d.k4 = v[3];
    } else {
      d.xi = v[0];
      d.alpha = v[1];
    }
  } else if (camera->lens == LensModel::kDoubleSphere) {
    return r.Error(key + ".distortion", "missing: a ds lens needs [xi, alpha]");
  }
  return Status::Ok();
}

}  // namespace

Status ParseCamera(const Reader& r, const YAML::Node& node, Intrinsics* camera,
                   const std::string& key) {
  if (Status s = r.CheckMap(node, key,
                            {"focal_length_mm", "pixel_size_um", "fx_px", "fy_px",
                             "principal_point_px", "resolution_px", "lens", "distortion"});
      !s.ok()) {
    return s;
  }
  const bool has_mm = node["focal_length_mm"].IsDefined();
  const bool has_px = node["fx_px"].IsDefined() || node["fy_px"].IsDefined();
  if (has_mm == has_px) {
    return r.Error(key, "give either focal_length_mm with pixel_size_um, or fx_px and fy_px");
  }
  if (has_mm) {
    double focal_mm = 0;
    Eigen::Vector2d pixel_um;
    if (Status s = r.PositiveNumber(node["focal_length_mm"], key + ".focal_length_mm", &focal_mm);
        !s.ok()) {
      return s;
    }
    if (Status s = r.Pair(node["pixel_size_um"], key + ".pixel_size_um", &pixel_um); !s.ok()) {
      return s;
    }
    if (!(pixel_um.minCoeff() > 0)) return r.Error(key + ".pixel_size_um", "must be positive");
    camera->fx_px = focal_mm * 1000.0 / pixel_um(0);
    camera->fy_px = focal_mm * 1000.0 / pixel_um(1);
  } else {
    if (Status s = r.PositiveNumber(node["fx_px"], key + ".fx_px", &camera->fx_px); !s.ok()) return s;
    if (Status s = r.PositiveNumber(node["fy_px"], key + ".fy_px", &camera->fy_px); !s.ok()) return s;
  }
  std::vector<double> v;
  if (Status s = r.Numbers(node["principal_point_px"], key + ".principal_point_px", 2, &v); !s.ok()) {
    return s;
  }
  camera->cx_px = v[0];
  camera->cy_px = v[1];
  if (Status s = r.Numbers(node["resolution_px"], key + ".resolution_px", 2, &v); !s.ok()) return s;
  if (v[0] != std::floor(v[0]) || v[1] != std::floor(v[1]) || v[0] < 1 || v[1] < 1 ||
      v[0] > 1e6 || v[1] > 1e6) {
    return r.Error(key + ".resolution_px", "must be two positive integers");
  }
  camera->width_px = static_cast<int>(v[0]);
  camera->height_px = static_cast<int>(v[1]);
  if (Status s = ParseLens(r, node, key, camera); !s.ok()) return s;
  if (camera->lens != LensModel::kBrownConrady) {  // the fisheye coefficients' ranges
    if (Status s = camera->Validate(); !s.ok()) return r.Error(key, s.message());
  }
  return Status::Ok();
}

namespace {

StatusOr<PlanarTarget> ParseGridSection(const Reader& r, const YAML::Node& node, const std::string& key, TargetType type) {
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
  StatusOr<PlanarTarget> made = type == TargetType::kCheckerboard ? MakeCheckerboardTarget(cols, rows, pitch, centered)
                                : type == TargetType::kCircles    ? MakeCirclesTarget(cols, rows, pitch, centered)
                                                                  : MakeAsymmetricCirclesTarget(cols, rows, pitch, centered);
  if (!made.ok()) return r.Error(key, made.status().message());
  return made;
}

// type: charuco (cols, rows: squares; square_mm, marker_mm, dictionary, layout) or aprilgrid
// (cols, rows: tags; tag_mm, spacing_ratio).
StatusOr<PlanarTarget> ParseCodedSection(const Reader& r, const YAML::Node& node, const std::string& key, TargetType type) {
  int cols = 0, rows = 0;
  if (Status s = r.Integer(node["cols"], key + ".cols", &cols); !s.ok()) return s;
  if (Status s = r.Integer(node["rows"], key + ".rows", &rows); !s.ok()) return s;
  StatusOr<PlanarTarget> made = Status::Error("unset");
  if (type == TargetType::kCharuco) {
    double square = 0, marker = 0;
    if (Status s = r.PositiveNumber(node["square_mm"], key + ".square_mm", &square); !s.ok()) return s;
    if (Status s = r.PositiveNumber(node["marker_mm"], key + ".marker_mm", &marker); !s.ok()) return s;
    if (!node["dictionary"].IsDefined() || !node["dictionary"].IsScalar()) return r.Error(key + ".dictionary", "missing");
    CharucoLayout layout = CharucoLayout::kOpenCv;
    if (node["layout"].IsDefined()) {
      StatusOr<CharucoLayout> l = ParseCharucoLayout(node["layout"].Scalar());
      if (!l.ok()) return r.Error(key + ".layout", l.status().message());
      layout = *l;
    }
    made = MakeCharucoTarget(cols, rows, square, marker, node["dictionary"].Scalar(), layout);
  } else {
    double tag = 0, ratio = 0;
    if (Status s = r.PositiveNumber(node["tag_mm"], key + ".tag_mm", &tag); !s.ok()) return s;
    if (Status s = r.PositiveNumber(node["spacing_ratio"], key + ".spacing_ratio", &ratio); !s.ok()) return s;
    made = MakeAprilGridTarget(cols, rows, tag, ratio);
  }
  if (!made.ok()) return r.Error(key, made.status().message());
  return made;
}

StatusOr<PlanarTarget> ParsePointsSection(const Reader& r, const YAML::Node& node, const std::string& key) {
  const YAML::Node points = node["points_mm"];
  if (!points.IsDefined()) return r.Error(key + ".points_mm", "missing");
  if (!points.IsSequence()) return r.Error(key + ".points_mm", "must be a list of [x, y]");
  if (static_cast<long long>(points.size()) > kMaxTargetPoints) {
    return r.Error(key + ".points_mm", std::to_string(points.size()) + " points is more than the largest supported target (" +
                                           std::to_string(kMaxTargetPoints) + " points)");
  }
  std::vector<Eigen::Vector2d> list;
  for (size_t i = 0; i < points.size(); ++i) {
    std::vector<double> xy;
    if (Status s = r.Numbers(points[i], key + ".points_mm[" + std::to_string(i) + "]", 2, &xy); !s.ok()) return s;
    list.emplace_back(xy[0], xy[1]);
  }
  StatusOr<PlanarTarget> made = MakePointsTarget(std::move(list));
  if (!made.ok()) return r.Error(key, made.status().message());
  return made;
}

}  // namespace

Status ParseTarget(const Reader& r, const YAML::Node& node, PlanarTarget* target,
                   const std::string& key, const std::set<std::string>& extra) {
  std::set<std::string> allowed = {"type", "side_mm", "cols", "rows", "pitch_mm", "points_mm",
                                   "marker_diameter_mm", "centered", "square_mm", "marker_mm",
                                   "dictionary", "layout", "tag_mm", "spacing_ratio"};
  allowed.insert(extra.begin(), extra.end());
  if (Status s = r.CheckMap(node, key, allowed); !s.ok()) return s;
  const YAML::Node type_node = node["type"];
  if (!type_node.IsDefined() || !type_node.IsScalar()) return r.Error(key + ".type", "missing");
  const StatusOr<TargetType> type = ParseTargetType(type_node.Scalar());
  if (!type.ok()) return r.Error(key + ".type", type.status().message());
  double marker_mm = 0;
  if (node["marker_diameter_mm"].IsDefined()) {
    if (Status s = r.Number(node["marker_diameter_mm"], key + ".marker_diameter_mm", &marker_mm); !s.ok()) return s;
  }
  StatusOr<PlanarTarget> made = Status::Error("unset");
  if (*type == TargetType::kSquare) {
    double side = 0;
    if (Status s = r.PositiveNumber(node["side_mm"], key + ".side_mm", &side); !s.ok()) return s;
    made = MakeSquareTarget(side, marker_mm);
    if (!made.ok()) return r.Error(key, made.status().message());
  } else if (*type == TargetType::kCharuco || *type == TargetType::kAprilGrid) {
    made = ParseCodedSection(r, node, key, *type);
    if (!made.ok()) return made.status();
  } else {
    made = *type == TargetType::kPoints ? ParsePointsSection(r, node, key) : ParseGridSection(r, node, key, *type);
    if (!made.ok()) return made.status();
    made->marker_diameter_mm = marker_mm;
  }
  *target = std::move(*made);
  return Status::Ok();
}

StatusOr<PlanarTarget> ParseKalibrTarget(const Reader& r, const YAML::Node& root) {
  const YAML::Node type = root["target_type"];
  if (!type.IsScalar()) return r.Error("target_type", "must be aprilgrid, checkerboard or circlegrid");
  const std::string kind = type.Scalar();
  // Kalibr's lengths are in metres, up to 1 km (1e308 m is infinite in mm: not a board).
  auto metres = [&](const char* name, double* mm) -> Status {
    if (Status s = r.PositiveNumber(root[name], name, mm); !s.ok()) return s;
    if (*mm > 1000.0) return r.Error(name, "must be at most 1000 m, got " + FormatNumber(*mm) + " m");
    *mm *= 1000.0;
    return Status::Ok();
  };
  int cols = 0, rows = 0;
  StatusOr<PlanarTarget> made = Status::Error("unset");
  if (kind == "aprilgrid") {
    double tag = 0, ratio = 0;
    if (Status s = r.CheckMap(root, "", {"target_type", "tagCols", "tagRows", "tagSize", "tagSpacing"}); !s.ok()) return s;
    if (Status s = r.Integer(root["tagCols"], "tagCols", &cols); !s.ok()) return s;
    if (Status s = r.Integer(root["tagRows"], "tagRows", &rows); !s.ok()) return s;
    if (Status s = metres("tagSize", &tag); !s.ok()) return s;
    if (Status s = r.PositiveNumber(root["tagSpacing"], "tagSpacing", &ratio); !s.ok()) return s;
    made = MakeAprilGridTarget(cols, rows, tag, ratio);
  } else if (kind == "checkerboard") {
    double row_mm = 0, col_mm = 0;
    if (Status s = r.CheckMap(root, "", {"target_type", "targetCols", "targetRows", "rowSpacingMeters", "colSpacingMeters"});
        !s.ok()) {
      return s;
    }
    if (Status s = r.Integer(root["targetCols"], "targetCols", &cols); !s.ok()) return s;
    if (Status s = r.Integer(root["targetRows"], "targetRows", &rows); !s.ok()) return s;
    if (Status s = metres("rowSpacingMeters", &row_mm); !s.ok()) return s;
    if (Status s = metres("colSpacingMeters", &col_mm); !s.ok()) return s;
    if (std::abs(row_mm - col_mm) > 1e-9 * std::max(row_mm, col_mm)) {
      return r.Error("colSpacingMeters", "differs from rowSpacingMeters: p4pcal's checkerboards have square cells");
    }
    made = MakeCheckerboardTarget(cols, rows, row_mm, false);
  } else if (kind == "circlegrid") {
    double pitch = 0;
    bool asymmetric = false;
    if (Status s = r.CheckMap(root, "", {"target_type", "targetCols", "targetRows", "spacingMeters", "asymmetricGrid"}); !s.ok()) {
      return s;
    }
    if (Status s = r.Integer(root["targetCols"], "targetCols", &cols); !s.ok()) return s;
    if (Status s = r.Integer(root["targetRows"], "targetRows", &rows); !s.ok()) return s;
    if (Status s = metres("spacingMeters", &pitch); !s.ok()) return s;
    if (root["asymmetricGrid"].IsDefined()) {
      try {
        asymmetric = root["asymmetricGrid"].as<bool>();
      } catch (const YAML::Exception&) {
        return r.Error("asymmetricGrid", "must be true or false");
      }
    }
    made = asymmetric ? MakeAsymmetricCirclesTarget(cols, rows, pitch, false) : MakeCirclesTarget(cols, rows, pitch, false);
  } else {
    return r.Error("target_type", "'" + kind + "' is not a Kalibr target type (aprilgrid, checkerboard, circlegrid)");
  }
  if (!made.ok()) return r.Error("target_type", made.status().message());
  return made;
}

namespace {

// Aliases let a short file name a tree of any size, and yaml-cpp's nodes grow its memory with
// every visit: the walk stops after a fixed number of nodes (a 10 000-point target is ~30 000).
constexpr long kMaxVisitedNodes = 200000;

Status CheckDuplicateKeys(const YAML::Node& node, const std::string& source, int depth, long* visited) {
  if (depth > 256) return Status::Error(source + ": nested more than 256 levels deep");
  if (++*visited > kMaxVisitedNodes) {
    return Status::Error(source + ": more than " + std::to_string(kMaxVisitedNodes) +
                         " YAML nodes (aliases included): larger than any file p4pcal reads");
  }
  if (node.IsMap()) {
    std::set<std::string> seen;
    for (const auto& entry : node) {
      const std::string key = entry.first.IsScalar() ? entry.first.Scalar() : "(a non-scalar key)";
      if (!seen.insert(key).second) {
        return Status::Error(source + ": line " + std::to_string(entry.first.Mark().line + 1) + ": key '" + key +
                             "' appears twice in the same map");
      }
      if (Status s = CheckDuplicateKeys(entry.second, source, depth + 1, visited); !s.ok()) return s;
    }
  } else if (node.IsSequence()) {
    for (const auto& item : node) {
      if (Status s = CheckDuplicateKeys(item, source, depth + 1, visited); !s.ok()) return s;
    }
  }
  return Status::Ok();
}

// Only where each document starts: enough to tell whether a file holds a second one.
class DocumentStarts : public YAML::EventHandler {
 public:
  void OnDocumentStart(const YAML::Mark& mark) override { starts.push_back(mark); }
  void OnDocumentEnd() override {}
  void OnNull(const YAML::Mark&, YAML::anchor_t) override {}
  void OnAlias(const YAML::Mark&, YAML::anchor_t) override {}
  void OnScalar(const YAML::Mark&, const std::string&, YAML::anchor_t, const std::string&) override {}
  void OnSequenceStart(const YAML::Mark&, const std::string&, YAML::anchor_t, YAML::EmitterStyle::value) override {}
  void OnSequenceEnd() override {}
  void OnMapStart(const YAML::Mark&, const std::string&, YAML::anchor_t, YAML::EmitterStyle::value) override {}
  void OnMapEnd() override {}

  std::vector<YAML::Mark> starts;
};

}  // namespace

namespace {

StatusOr<YAML::Node> LoadSingleDocumentOrThrow(const std::string& text, const std::string& source) {
  // Not YAML::LoadAll: in yaml-cpp 0.7 it loops forever, allocating, on some malformed input
  // (yaml-cpp PR 1319: a document with an error that consumes no token is returned again and
  // again; a 913-byte design took 22 GB). Parsing stops after the second document's start.
  std::istringstream stream(text);
  YAML::Parser parser(stream);
  DocumentStarts documents;
  if (parser.HandleNextDocument(documents) && parser.HandleNextDocument(documents)) {
    // yaml-cpp's phantom second document, where the first consumed nothing it could parse.
    if (documents.starts.size() < 2 || documents.starts[1].pos <= documents.starts[0].pos) {
      return Status::Error(source + ": line " + std::to_string(documents.starts.front().line + 1) + ": not valid YAML");
    }
    return Status::Error(source + ": line " + std::to_string(documents.starts.back().line + 1) +
                         ": a second YAML document (one file holds one)");
  }
  const YAML::Node root = YAML::Load(text);
  long visited = 0;
  if (Status s = CheckDuplicateKeys(root, source, 0, &visited); !s.ok()) return s;
  return root;
}

}  // namespace

StatusOr<YAML::Node> LoadSingleDocument(const std::string& text, const std::string& source) {
  // yaml-cpp stops at 500 levels of nesting with its message for an unreadable file ("bad file").
  try {
    return LoadSingleDocumentOrThrow(text, source);
  } catch (const YAML::DeepRecursion& e) {
    return Status::Error(source + ": line " + std::to_string(e.mark.line + 1) + ": nested " + std::to_string(e.depth()) +
                         " or more levels deep: deeper than any file p4pcal reads");
  }
}

Status CheckNestingDepth(const std::string& text, const std::string& source, int max_depth) {
  std::vector<size_t> blocks;  // the columns of the block levels open
  int flow = 0, line = 1;
  size_t column = 0;
  bool indenting = true, comment = false;
  for (size_t i = 0; i < text.size(); ++i) {
    const char c = text[i];
    if (c == '\n') {
      ++line;
      column = 0;
      indenting = true;
      comment = false;
      continue;
    }
    if (indenting) {
      if (c == ' ') {
        ++column;
        continue;
      }
      if (flow == 0 && c != '#') {  // a block level at this column, closing those at or right of it
        while (!blocks.empty() && blocks.back() >= column) blocks.pop_back();
        blocks.push_back(column);
      }
      const bool dash = c == '-' && i + 1 < text.size() && text[i + 1] == ' ';
      indenting = dash;  // a dash's item begins further in
      ++column;
    }
    comment = comment || c == '#';
    if (!comment && (c == '[' || c == '{')) ++flow;
    if (!comment && (c == ']' || c == '}') && flow > 0) --flow;
    if (flow + static_cast<int>(blocks.size()) > max_depth) {
      return Status::Error(source + ": line " + std::to_string(line) + ": nested more than " + std::to_string(max_depth) +
                           " levels deep: deeper than any file p4pcal reads");
    }
  }
  return Status::Ok();
}

}  // namespace p4pcal::internal
