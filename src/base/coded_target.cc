// SPDX-License-Identifier: Apache-2.0
#include "p4pcal/base/coded_target.h"

#include <algorithm>
#include <cctype>
#include <cmath>

#include "p4pcal/base/io.h"
#include "p4pcal/base/names.h"

namespace p4pcal {
namespace {

std::string Upper(std::string s) {
  for (char& c : s) c = static_cast<char>(std::toupper(static_cast<unsigned char>(c)));
  return s;
}

Status CheckLength(double value, const char* what) {
  if (!std::isfinite(value) || value <= 0) return Status::Error(std::string(what) + " must be positive and finite");
  return Status::Ok();
}

Status CheckPointCount(long long points, const std::string& what) {
  if (points > kMaxTargetPoints) {
    return Status::Error(what + " has " + std::to_string(points) + " points, more than the largest supported target (" +
                         std::to_string(kMaxTargetPoints) + ")");
  }
  return Status::Ok();
}

// A square marker of side `side` with its top-left corner (as drawn) at `top_left`. Its image's
// rows run along +y; its columns along +x (`right` = +1: ChArUco, whose frame has y down the
// sheet) or -x (-1: AprilGrid, y up the sheet, the image turned 180 degrees).
TargetMarker SquareMarker(int id, const Eigen::Vector2d& top_left, double side, double right) {
  TargetMarker m;
  m.id = id;
  const Eigen::Vector2d x(right * side, 0), y(0, side);
  m.corners_mm = {top_left, top_left + x, top_left + x + y, top_left + y};
  return m;
}

}  // namespace

const std::vector<MarkerDictionary>& MarkerDictionaries() {
  // OpenCV 4.6's cv::aruco::PREDEFINED_DICTIONARY_NAME, in its order (tests compare every entry
  // with cv::aruco::getPredefinedDictionary).
  static const std::vector<MarkerDictionary> kAll = {
      {"DICT_4X4_50", 0, 4, 50},           {"DICT_4X4_100", 1, 4, 100},       {"DICT_4X4_250", 2, 4, 250},
      {"DICT_4X4_1000", 3, 4, 1000},       {"DICT_5X5_50", 4, 5, 50},         {"DICT_5X5_100", 5, 5, 100},
      {"DICT_5X5_250", 6, 5, 250},         {"DICT_5X5_1000", 7, 5, 1000},     {"DICT_6X6_50", 8, 6, 50},
      {"DICT_6X6_100", 9, 6, 100},         {"DICT_6X6_250", 10, 6, 250},      {"DICT_6X6_1000", 11, 6, 1000},
      {"DICT_7X7_50", 12, 7, 50},          {"DICT_7X7_100", 13, 7, 100},      {"DICT_7X7_250", 14, 7, 250},
      {"DICT_7X7_1000", 15, 7, 1000},      {"DICT_ARUCO_ORIGINAL", 16, 5, 1024}, {"DICT_APRILTAG_16h5", 17, 4, 30},
      {"DICT_APRILTAG_25h9", 18, 5, 35},   {"DICT_APRILTAG_36h10", 19, 6, 2320}, {"DICT_APRILTAG_36h11", 20, 6, 587},
  };
  return kAll;
}

StatusOr<MarkerDictionary> FindMarkerDictionary(const std::string& name) {
  std::string wanted = Upper(name);
  if (wanted.rfind("DICT_", 0) != 0) wanted = "DICT_" + wanted;
  std::string known;
  for (const MarkerDictionary& d : MarkerDictionaries()) {
    if (Upper(d.name) == wanted) return d;
    known += (known.empty() ? "" : ", ") + std::string(d.name);
  }
  return Status::Error("unknown marker dictionary '" + name + "' (known: " + known + ")");
}

constexpr NamedValue<CharucoLayout> kCharucoLayoutNames[] = {
    {CharucoLayout::kOpenCv, "opencv"},
    {CharucoLayout::kLegacy, "legacy"},
};

StatusOr<CharucoLayout> ParseCharucoLayout(const std::string& name) {
  return ParseName(kCharucoLayoutNames, name, "ChArUco layout");
}

StatusOr<PlanarTarget> MakeCharucoTarget(int squares_x, int squares_y, double square_mm, double marker_mm,
                                         const std::string& dictionary, CharucoLayout layout) {
  if (squares_x < 2 || squares_y < 2) return Status::Error("a ChArUco board needs at least 2 x 2 squares");
  if (squares_x > 1000 || squares_y > 1000) return Status::Error("a ChArUco board has at most 1000 squares a side");
  if (Status s = CheckLength(square_mm, "the square side"); !s.ok()) return s;
  if (Status s = CheckLength(marker_mm, "the marker side"); !s.ok()) return s;
  if (!(marker_mm < square_mm)) {
    return Status::Error("ChArUco markers (" + FormatNumber(marker_mm) + " mm) must be smaller than its squares (" +
                         FormatNumber(square_mm) + " mm)");
  }
  StatusOr<MarkerDictionary> dict = FindMarkerDictionary(dictionary);
  if (!dict.ok()) return dict.status();
  const long long corners = static_cast<long long>(squares_x - 1) * (squares_y - 1);
  if (Status s = CheckPointCount(corners, "the board"); !s.ok()) return s;
  const long long markers = static_cast<long long>(squares_x) * squares_y / 2;
  if (markers > dict->size) {
    return Status::Error("a " + std::to_string(squares_x) + "x" + std::to_string(squares_y) + " ChArUco board has " +
                         std::to_string(markers) + " markers, " + dict->name + " only " + std::to_string(dict->size));
  }
  PlanarTarget t;
  t.type = TargetType::kCharuco;
  t.board_cols = squares_x;
  t.board_rows = squares_y;
  t.cols = squares_x - 1;
  t.rows = squares_y - 1;
  t.spacing_mm = square_mm;
  t.marker_mm = marker_mm;
  t.dictionary = dict->name;
  t.legacy_layout = layout == CharucoLayout::kLegacy;
  const bool flip = t.legacy_layout && squares_y % 2 == 0;  // the legacy colouring counts rows from the bottom
  const double margin = (square_mm - marker_mm) / 2;
  for (int y = 0; y < squares_y; ++y) {
    for (int x = 0; x < squares_x; ++x) {
      const int row = flip ? squares_y - 1 - y : y;
      if (row % 2 == x % 2) continue;  // a dark square
      const int id = static_cast<int>(t.markers.size());
      t.markers.push_back(SquareMarker(id, Eigen::Vector2d(x * square_mm + margin, y * square_mm + margin), marker_mm, 1.0));
    }
  }
  for (int y = 0; y < t.rows; ++y) {
    for (int x = 0; x < t.cols; ++x) t.points_mm.emplace_back((x + 1) * square_mm, (y + 1) * square_mm);
  }
  return t;
}

StatusOr<PlanarTarget> MakeAprilGridTarget(int tag_cols, int tag_rows, double tag_mm, double spacing_ratio) {
  if (tag_cols < 1 || tag_rows < 1 || tag_cols * static_cast<long long>(tag_rows) < 2) {
    return Status::Error("an AprilGrid needs at least 2 tags");
  }
  if (tag_cols > 1000 || tag_rows > 1000) return Status::Error("an AprilGrid has at most 1000 tags a side");
  if (Status s = CheckLength(tag_mm, "the tag size"); !s.ok()) return s;
  if (!std::isfinite(spacing_ratio) || spacing_ratio <= 0 || spacing_ratio > 10) {
    return Status::Error("the tag spacing ratio (gap over tag size) must be in (0, 10], got " + FormatNumber(spacing_ratio));
  }
  StatusOr<MarkerDictionary> dict = FindMarkerDictionary("DICT_APRILTAG_36h11");
  const long long tags = static_cast<long long>(tag_cols) * tag_rows;
  if (Status s = CheckPointCount(4 * tags, "the grid"); !s.ok()) return s;
  if (tags > dict->size) {
    return Status::Error("a " + std::to_string(tag_cols) + "x" + std::to_string(tag_rows) + " AprilGrid has " +
                         std::to_string(tags) + " tags, tag36h11 only " + std::to_string(dict->size));
  }
  PlanarTarget t;
  t.type = TargetType::kAprilGrid;
  t.board_cols = tag_cols;
  t.board_rows = tag_rows;
  t.cols = 2 * tag_cols;
  t.rows = 2 * tag_rows;
  t.marker_mm = tag_mm;
  t.spacing_mm = tag_mm * (1 + spacing_ratio);  // the tag pitch
  t.tag_spacing_ratio = spacing_ratio;
  t.dictionary = dict->name;
  t.marker_border_bits = 2;
  for (int id = 0; id < tags; ++id) {
    const Eigen::Vector2d lower_left((id % tag_cols) * t.spacing_mm, (id / tag_cols) * t.spacing_mm);
    // Kalibr's tags are OpenCV's tag36h11 images turned 180 degrees in its frame (x right, y up
    // the sheet): the image's top-left corner is the tag's lower-right one (the real frames in
    // data/aprilgrid-6x6-frames decode so, tests/vision/coded_target_test.cc).
    t.markers.push_back(SquareMarker(id, lower_left + Eigen::Vector2d(tag_mm, 0), tag_mm, -1.0));
  }
  for (int r = 0; r < t.rows; ++r) {
    for (int c = 0; c < t.cols; ++c) {
      t.points_mm.emplace_back((c / 2) * t.spacing_mm + (c % 2) * tag_mm, (r / 2) * t.spacing_mm + (r % 2) * tag_mm);
    }
  }
  return t;
}

std::pair<int, int> MarkerGridPosition(const PlanarTarget& target, int index) {
  const Eigen::Vector2d& c = target.markers[index].corners_mm[0];
  const double pitch = target.spacing_mm;
  return {static_cast<int>(std::floor(c(0) / pitch)), static_cast<int>(std::floor(c(1) / pitch))};
}

}  // namespace p4pcal
