// SPDX-License-Identifier: Apache-2.0
// Private: a coded target's markers in an image (detect_coded.cc): OpenCV's marker detector,
// each marker's corners refined, checked against its neighbours, and the missing ones predicted
// and decoded; with the geometry helpers the points' refinement shares.
#pragma once

#include <array>
#include <vector>

#include <Eigen/Core>
#include <opencv2/core.hpp>

#include "p4pcal/base/target.h"
#include "p4pcal/vision/detect.h"
#include "vision/marker_decode.h"

namespace p4pcal::internal {

using Quad = std::array<cv::Point2f, 4>;

struct BoardMarkers {
  std::vector<bool> found;  // per target marker
  std::vector<Quad> quads;  // its corners in the search image (valid where found)
  std::vector<bool> predicted;
  std::vector<std::array<bool, 4>> refined;  // per corner: refined in the search image
  int dropped = 0;    // decoded, but disagreeing with the board's geometry
  int predicted_count = 0;
  int duplicate = -1;  // a marker found twice (two boards in view), or -1
};

// The board's markers in `search` (detect.h says how).
BoardMarkers FindBoardMarkers(const cv::Mat& search, const PlanarTarget& t, const MarkerCodebook& codes,
                              const DetectOptions& options);

cv::Point2f ToCv(const Eigen::Vector2d& p);
// The homography taking `from` to `to` (least squares, at least 4 pairs): the DLT on
// Hartley-normalised points, its null vector by a 9 x 9 eigen-decomposition (the hot loops' few
// points; cv::findHomography costs several times as much there). False when degenerate.
bool FitHomography(const std::vector<cv::Point2f>& from, const std::vector<cv::Point2f>& to, cv::Matx33d* h);
cv::Point2f Apply(const cv::Matx33d& h, const cv::Point2f& p);
// The homography taking the board corners of `markers` to their image corners (least squares
// over all of them); false when it cannot be fitted.
bool FitMarkers(const PlanarTarget& t, const BoardMarkers& b, const std::vector<int>& markers, cv::Matx33d* h);
// A corner's half-window: `fraction` of the distance (px) to its neighbour on the board, at
// least options.min_window_px.
int HalfWindow(double distance_px, double fraction, const DetectOptions& options);
// Refines `p` by cornerSubPix with half-window `half`; false when refinement left the window
// (it was drawn to another edge or corner), did not move the point, or the window left the image.
bool Refine(const cv::Mat& gray, int half, cv::Point2f* p);
// The smaller height (px) of the parallelogram spanned by the image vectors u and v of one
// board unit each along the two edges meeting at a corner: how far, across the image, a board
// unit reaches from the corner in the narrower direction. A foreshortened and sheared cell is
// narrower than its shorter side; a window sized from the side would reach its far edges.
double CellHeight(const cv::Point2f& u, const cv::Point2f& v);
// The fraction of a marker's side that a corner's half-window may take: inside its black
// border and its light surround (ChArUco's margin, AprilGrid's gap with its corner square).
double QuadWindowFraction(const PlanarTarget& t, const MarkerCodebook& codes);
// The marker's corners refined in `image` (OpenCV's marker corners are the vertices of a
// polygon fitted to a thresholded contour, a pixel or two inside the corner): by cornerSubPix,
// then as the intersections of its edges where both are found (RefineMarkerEdges); *refined
// says which corners were refined (the others are left as they were).
Quad RefineQuad(const cv::Mat& image, const Quad& q, double fraction, const DetectOptions& options,
                std::array<bool, 4>* refined);

}  // namespace p4pcal::internal
