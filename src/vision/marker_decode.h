// SPDX-License-Identifier: Apache-2.0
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
  int fewest_light_bits = 0;  // over the target's markers: the fewest light data cells of one

  int cells() const { return bits + 2 * border_bits; }
  // Whether the cell (row, col) of the whole marker (border included) is light.
  bool Light(int marker, int row, int col) const;
};

StatusOr<MarkerCodebook> LoadCodebook(const PlanarTarget& target);

// The bilinear grey level of an 8-bit image at (x, y); false outside it.
bool SampleBilinear(const cv::Mat& gray, double x, double y, double* value);

// Whether the image at `quad` (the marker's corners in the order of TargetMarker) shows marker
// `marker` of the target upright: every border cell dark, at most bits^2 / 10 data cells wrong
// (1 of 16, 3 of 36), a light surround, and contrast of at least 10 DN between the two. `out`
// receives the quad.
bool DecodesAs(const cv::Mat& gray, const std::array<cv::Point2f, 4>& quad, const MarkerCodebook& codes, int marker,
               std::array<cv::Point2f, 4>* out);

// A cheap test before refining a candidate: at least three quarters of the border cells read
// darker than the threshold halfway between the border's mean and the light surround's, with
// 10 DN between them, and at least as many light data cells as the fewest of any marker, less
// the tolerance (an AprilGrid's crossing squares are dark throughout). A marker whose corners are
// a pixel or two off passes; most quads that are no marker do not.
bool MayBeAMarker(const cv::Mat& gray, const std::array<cv::Point2f, 4>& quad, const MarkerCodebook& codes);

// Which of the target's markers (its index in codes.marker_bits) the image at `quad` shows, in
// any of the quad's four rotations (its winding kept: OpenCV's quads run as a marker's corners
// do): the one reading that DecodesAs accepts, with every other marker and rotation beyond its
// tolerance; -1 when none or more than one.
// `out` receives the quad in the marker's corner order.
int IdentifyMarker(const cv::Mat& gray, const std::array<cv::Point2f, 4>& quad, const MarkerCodebook& codes,
                   std::array<cv::Point2f, 4>* out);

// The marker's outer corners as the intersections of its edges, each a line fitted to sub-pixel
// edge points (where the grey level across the side, within +-reach_px of it, is halfway between
// dark and light) along the middle 70 % of the side: a symmetric blur keeps a step edge's
// halfway point at the step, and a whole side's points average the noise that a corner window's
// few pixels keep (marker_edges.cc). `quad` must be within reach_px of the corners. A corner is
// replaced (and marked in `refined`) where both its sides were found (at least 5 edge points on
// a line within 0.3 px RMS) and it moves by at most reach_px; returns how many were.
int RefineMarkerEdges(const cv::Mat& gray, double reach_px, std::array<cv::Point2f, 4>* quad,
                      std::array<bool, 4>* refined);

}  // namespace p4pcal::internal
