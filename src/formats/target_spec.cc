// SPDX-License-Identifier: Apache-2.0
#include "p4pcal/formats/target_spec.h"

#include <cmath>
#include <cstdlib>
#include <sstream>
#include <string>
#include <vector>

#include <yaml-cpp/yaml.h>

#include "p4pcal/base/coded_target.h"
#include "p4pcal/base/io.h"
#include "p4pcal/base/target.h"
#include "formats/yaml_sections.h"

namespace p4pcal {
namespace {

// A finite positive number from the whole of `text`.
bool PositiveNumber(const std::string& text, double* value) {
  char* end = nullptr;
  *value = std::strtod(text.c_str(), &end);
  return !text.empty() && *end == '\0' && std::isfinite(*value) && *value > 0;
}

std::vector<std::string> Split(const std::string& text, char separator) {
  std::vector<std::string> parts;
  std::stringstream stream(text);
  std::string part;
  while (std::getline(stream, part, separator)) parts.push_back(part);
  return parts;
}

// A grid spec, KIND:COLSxROWS:PITCH_MM, split at ':' into `parts`; the error says why not.
StatusOr<PlanarTarget> ParseGridSpec(const std::string& kind, const std::vector<std::string>& parts) {
  double pitch = 0;
  const std::vector<std::string> size = parts.size() == 3 ? Split(parts[1], 'x') : std::vector<std::string>();
  if (size.size() != 2 || !PositiveNumber(parts[2], &pitch)) return Status::Error("expected " + kind + ":COLSxROWS:PITCH_MM");
  double cols = 0, rows = 0;
  if (!PositiveNumber(size[0], &cols) || !PositiveNumber(size[1], &rows) || cols != std::floor(cols) ||
      rows != std::floor(rows)) {
    return Status::Error("COLS and ROWS must be positive integers");
  }
  if (cols * rows > static_cast<double>(kMaxTargetPoints)) {
    return Status::Error(size[0] + " x " + size[1] + " points is more than the largest supported target (" +
                         std::to_string(kMaxTargetPoints) + " points)");
  }
  // OpenCV's chessboard detectors need at least 3 inner corners each way.
  if (kind == "checkerboard" && (cols < 3 || rows < 3)) {
    return Status::Error("a checkerboard needs at least 3 x 3 inner corners to be detected");
  }
  return kind == "checkerboard" ? MakeCheckerboardTarget(int(cols), int(rows), pitch, false)
         : kind == "circles"    ? MakeCirclesTarget(int(cols), int(rows), pitch, false)
                                : MakeAsymmetricCirclesTarget(int(cols), int(rows), pitch, false);
}

// COLSxROWS as two positive integers.
bool GridSize(const std::string& text, int* cols, int* rows) {
  const std::vector<std::string> size = Split(text, 'x');
  double c = 0, r = 0;
  if (size.size() != 2 || !PositiveNumber(size[0], &c) || !PositiveNumber(size[1], &r) || c != std::floor(c) ||
      r != std::floor(r) || c > 1e6 || r > 1e6) {
    return false;
  }
  *cols = static_cast<int>(c);
  *rows = static_cast<int>(r);
  return true;
}

// charuco:COLSxROWS:SQUARE_MM:MARKER_MM:DICT[:LAYOUT] (squares across and down).
StatusOr<PlanarTarget> ParseCharucoSpec(const std::vector<std::string>& parts) {
  const char* form = "expected charuco:COLSxROWS:SQUARE_MM:MARKER_MM:DICT[:legacy] (squares across and down)";
  int cols = 0, rows = 0;
  double square = 0, marker = 0;
  if (parts.size() < 5 || parts.size() > 6 || !GridSize(parts[1], &cols, &rows)) return Status::Error(form);
  if (!PositiveNumber(parts[2], &square)) return Status::Error("SQUARE_MM '" + parts[2] + "' must be a positive number");
  if (!PositiveNumber(parts[3], &marker)) return Status::Error("MARKER_MM '" + parts[3] + "' must be a positive number");
  CharucoLayout layout = CharucoLayout::kOpenCv;
  if (parts.size() == 6) {
    StatusOr<CharucoLayout> l = ParseCharucoLayout(parts[5]);
    if (!l.ok()) return l.status();
    layout = *l;
  }
  return MakeCharucoTarget(cols, rows, square, marker, parts[4], layout);
}

// aprilgrid:COLSxROWS:TAG_MM:SPACING_RATIO (tags across and down, Kalibr's tagSpacing).
StatusOr<PlanarTarget> ParseAprilGridSpec(const std::vector<std::string>& parts) {
  int cols = 0, rows = 0;
  double tag = 0, ratio = 0;
  if (parts.size() != 4 || !GridSize(parts[1], &cols, &rows)) {
    return Status::Error("expected aprilgrid:COLSxROWS:TAG_MM:SPACING_RATIO (tags across and down)");
  }
  if (!PositiveNumber(parts[2], &tag)) return Status::Error("TAG_MM '" + parts[2] + "' must be a positive number");
  if (!PositiveNumber(parts[3], &ratio)) return Status::Error("SPACING_RATIO '" + parts[3] + "' must be a positive number");
  return MakeAprilGridTarget(cols, rows, tag, ratio);
}

// square:SIDE_MM[:MARKER_DIAMETER_MM], split at ':' into `parts`.
StatusOr<PlanarTarget> ParseSquareSpec(const std::vector<std::string>& parts) {
  double side = 0, marker = 0;
  if (parts.size() < 2 || parts.size() > 3 || !PositiveNumber(parts[1], &side)) {
    return Status::Error("expected square:SIDE_MM[:MARKER_DIAMETER_MM]");
  }
  if (parts.size() == 3 && !PositiveNumber(parts[2], &marker)) return Status::Error("bad marker diameter");
  return MakeSquareTarget(side, marker);
}

// A YAML file with a `target:` map.
StatusOr<PlanarTarget> LoadTargetFile(const std::string& spec) {
  StatusOr<std::string> text = ReadFile(spec);
  if (!text.ok()) {
    return Status::Error("target spec '" + spec +
                         "' is neither a spec string (checkerboard:, circles:, acircles:, square:, charuco:, aprilgrid:) nor a readable file: " +
                         text.status().message());
  }
  return ParseTargetFile(*text, spec);
}

}  // namespace

StatusOr<PlanarTarget> ParseTargetFile(const std::string& text, const std::string& source) {
  try {
    StatusOr<YAML::Node> document = internal::LoadSingleDocument(text, source);
    if (!document.ok()) return document.status();
    const YAML::Node root = *document;
    if (root.IsMap() && root["target_type"].IsDefined()) return internal::ParseKalibrTarget(internal::Reader(source), root);
    if (!root.IsMap() || !root["target"].IsDefined()) {
      return Status::Error(source + ": target: missing (nor is it a Kalibr target file: target_type: missing)");
    }
    PlanarTarget target;
    if (Status s = internal::ParseTarget(internal::Reader(source), root["target"], &target); !s.ok()) return s;
    return target;
  } catch (const YAML::Exception& e) {
    return internal::YamlError(source, e);
  }
}

bool NamesTargetFile(const std::string& spec) {
  const std::vector<std::string> parts = Split(spec, ':');
  const std::string kind = parts.empty() ? "" : parts[0];
  for (const char* known : {"checkerboard", "circles", "acircles", "square", "charuco", "aprilgrid"}) {
    if (kind == known) return false;
  }
  return true;
}

StatusOr<PlanarTarget> ParseTargetSpec(const std::string& spec) {
  const std::vector<std::string> parts = Split(spec, ':');
  const std::string kind = parts.empty() ? "" : parts[0];
  const bool grid = kind == "checkerboard" || kind == "circles" || kind == "acircles";
  StatusOr<PlanarTarget> t = Status::Error("unset");
  if (grid) {
    t = ParseGridSpec(kind, parts);
  } else if (kind == "square") {
    t = ParseSquareSpec(parts);
  } else if (kind == "charuco") {
    t = ParseCharucoSpec(parts);
  } else if (kind == "aprilgrid") {
    t = ParseAprilGridSpec(parts);
  } else {
    return LoadTargetFile(spec);  // NamesTargetFile
  }
  return t.ok() ? t : t.status().WithContext("target spec '" + spec + "'");
}

}  // namespace p4pcal
