// Private: the bit patterns of a coded target's markers, and reading one marker at a place where
// the board's geometry says it must be (detect_coded.cc), or drawing it (render.cc).
#pragma once

#include <array>
#include <vector>

#include <opencv2/aruco.hpp>
#include <opencv2/core.hpp>

#include "p4pcal/base/error.h"
#include "p4pcal/base/target.h"

namespace p4pcal::internal {

struct MarkerCodebook {
  cv::Ptr<cv::aruco::Dictionary> dictionary;
  int bits = 0;         // data bits per side
  int border_bits = 1;  // black border, bits
  // How far outside the marker (in cells) its light surround is sampled: half the margin
  // (ChArUco) or the gap (AprilGrid), at most half a cell.
  double surround_cells = 0.5;
  // Per target marker (target.markers order): bits x bits, 1 = light, row 0 at the top as drawn.
  std::vector<cv::Mat> marker_bits;

  int cells() const { return bits + 2 * border_bits; }
  // Whether the cell (row, col) of the whole marker (border included) is light.
  bool Light(int marker, int row, int col) const;
};

StatusOr<MarkerCodebook> LoadCodebook(const PlanarTarget& target);

// Whether the image at `quad` (the marker's corners in the order of TargetMarker) shows marker
// `marker` of the target upright: every border cell dark, at most bits^2 / 10 data cells wrong
// (1 of 16, 3 of 36), a light surround, and contrast of at least 10 DN between the two. `out`
// receives the quad.
bool DecodesAs(const cv::Mat& gray, const std::array<cv::Point2f, 4>& quad, const MarkerCodebook& codes, int marker,
               std::array<cv::Point2f, 4>* out);

}  // namespace p4pcal::internal
