// SPDX-License-Identifier: Apache-2.0
// Coded targets: boards whose markers name their points, so that a view showing part of the board
// still gives identified points (partial views).
//
// ChArUco (OpenCV's aruco module): a chessboard of squares_x x squares_y squares of square_mm
// whose light squares hold markers of marker_mm from `dictionary`. The target frame is OpenCV's
// (4.6 and later): origin at the board's outer top-left corner as drawn, x to the right, y down;
// the points are the inner corners ((x + 1) square_mm, (y + 1) square_mm), x in 0..squares_x - 2,
// y in 0..squares_y - 2, row by row: point id k is OpenCV's ChArUco corner id k. Markers take the
// dictionary's ids 0, 1, ... row by row over the light squares. Which squares are dark:
//   kOpenCv (default): the top-left square is dark, as OpenCV 4.6 and later draw every board;
//   kLegacy: OpenCV before 4.6 (and CharucoBoard::setLegacyPattern(true) in 4.7 and later):
//     the bottom-left square is dark. The two differ only for an even number of rows.
//
// AprilGrid (Kalibr): tag_cols x tag_rows tags of tag36h11 (OpenCV's DICT_APRILTAG_36h11) with a
// 2-bit black border, tag_mm the side of the black square, spacing_ratio the gap between tags over
// tag_mm (Kalibr's tagSpacing); a small black square fills every gap crossing, so that each tag
// corner is a chessboard-like crossing. Kalibr's frame: origin at tag 0's lower-left corner, x
// along a row of tags, y up the printed sheet; each tag is OpenCV's DICT_APRILTAG_36h11 image
// turned 180 degrees (its drawn top-left corner is the tag's lower-right). Tag t sits at column t mod tag_cols, row
// t / tag_cols; the points are the 2 tag_cols x 2 tag_rows tag corners, row by row from the
// origin, so that tag t's corners (lower-left, lower-right, upper-right, upper-left) are points
// b, b + 1, b + 2 tag_cols + 1, b + 2 tag_cols with b = 4 tag_cols (t / tag_cols) + 2 (t mod tag_cols),
// as Kalibr numbers them.
#pragma once

#include <string>
#include <utility>
#include <vector>

#include "p4pcal/base/error.h"
#include "p4pcal/base/target.h"

namespace p4pcal {

// One of OpenCV 4.6's predefined marker dictionaries.
struct MarkerDictionary {
  const char* name;  // e.g. DICT_6X6_250 (OpenCV's enum name)
  int opencv_id;     // cv::aruco::PREDEFINED_DICTIONARY_NAME
  int bits;          // data bits per side
  int size;          // markers in the dictionary
};
const std::vector<MarkerDictionary>& MarkerDictionaries();
// By name (case-insensitive, "DICT_" optional); an error lists the known names.
StatusOr<MarkerDictionary> FindMarkerDictionary(const std::string& name);

enum class CharucoLayout { kOpenCv, kLegacy };
StatusOr<CharucoLayout> ParseCharucoLayout(const std::string& name);

StatusOr<PlanarTarget> MakeCharucoTarget(int squares_x, int squares_y, double square_mm, double marker_mm,
                                         const std::string& dictionary, CharucoLayout layout = CharucoLayout::kOpenCv);
StatusOr<PlanarTarget> MakeAprilGridTarget(int tag_cols, int tag_rows, double tag_mm, double spacing_ratio);

// The grid position (column, row) of marker `index` of a coded target: its square (ChArUco) or
// tag (AprilGrid). Neighbouring markers are those whose positions differ by little.
std::pair<int, int> MarkerGridPosition(const PlanarTarget& target, int index);

}  // namespace p4pcal
