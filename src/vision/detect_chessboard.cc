// SPDX-License-Identifier: Apache-2.0
#include <algorithm>
#include <cmath>

#include <opencv2/calib3d.hpp>
#include <opencv2/imgproc.hpp>

#include "vision/detect_internal.h"

namespace p4pcal::internal {

namespace {

// The half-window of each corner: options.window_fraction of the distance to its nearest grid
// neighbour, at least options.min_window_px.
std::vector<int> HalfWindows(const std::vector<cv::Point2f>& corners, int cols, int rows, const DetectOptions& options) {
  std::vector<int> half(corners.size());
  for (int i = 0; i < rows; ++i) {
    for (int j = 0; j < cols; ++j) {
      double nearest = 1e30;
      const cv::Point2f p = corners[i * cols + j];
      const int di[4] = {-1, 1, 0, 0}, dj[4] = {0, 0, -1, 1};
      for (int k = 0; k < 4; ++k) {
        const int ii = i + di[k], jj = j + dj[k];
        if (ii < 0 || jj < 0 || ii >= rows || jj >= cols) continue;
        nearest = std::min(nearest, cv::norm(corners[ii * cols + jj] - p));
      }
      half[i * cols + j] = std::max(options.min_window_px, static_cast<int>(options.window_fraction * nearest));
    }
  }
  return half;
}

}  // namespace

// Two passes: windows from the coarse corners, then, for the corners whose window the refined
// grid changes, once more with that window. The result then does not depend on which coarse
// detection it started from (they differ by a pixel or so, enough to change an integer window).
void RefineChessboardCorners(const cv::Mat& gray, int cols, int rows, const DetectOptions& options,
                             std::vector<cv::Point2f>* corners) {
  const cv::TermCriteria stop(cv::TermCriteria::EPS + cv::TermCriteria::COUNT, 50, 1e-4);
  std::vector<int> used(corners->size(), -1);
  for (int pass = 0; pass < 2; ++pass) {
    const std::vector<int> half = HalfWindows(*corners, cols, rows, options);
    for (size_t i = 0; i < corners->size(); ++i) {
      if (half[i] == used[i]) continue;
      std::vector<cv::Point2f> one = {(*corners)[i]};
      cv::cornerSubPix(gray, one, cv::Size(half[i], half[i]), cv::Size(-1, -1), stop);
      (*corners)[i] = one[0];
      used[i] = half[i];
    }
  }
}

namespace {

// OpenCV's classic detector, cheapest binarisation first. Flags 0 (its histogram binarisation,
// then one global threshold near the image mean) finds a well-lit board in about half the time of
// its default flags on the real set's harder views; the default flags (adaptive thresholds on the
// equalised image) follow for uneven lighting. Both coarse results converge to the same corners
// in RefineChessboardCorners, so the order changes the time, not the answer (detect_real_test).
// The adaptive pass runs with CALIB_CB_FAST_CHECK, which first looks for chessboard corners at
// all and returns at once when there are none: without it that pass links quads whose count
// grows with the image's texture, and its time with a power of it (measured on uniform noise:
// 3.4 s at 640 x 480, 39 s at 1024 x 768; with it 0.05 s and 0.26 s). The flags-0 pass needs no
// check (6 ms on 1024 x 768 noise), and there the check would cost more than the detection it
// guards (left01: 4.2 ms a call with it on both passes against 1.45 ms).
bool FindClassicChessboard(const cv::Mat& gray, cv::Size size, std::vector<cv::Point2f>* corners) {
  for (const int flags : {0, cv::CALIB_CB_ADAPTIVE_THRESH | cv::CALIB_CB_NORMALIZE_IMAGE | cv::CALIB_CB_FAST_CHECK}) {
    corners->clear();
    if (cv::findChessboardCorners(gray, size, *corners, flags)) return true;
  }
  return false;
}

}  // namespace

Detection DetectChessboard(const cv::Mat& gray, const PlanarTarget& target, const DetectOptions& options) {
  Detection d;
  const cv::Size size(target.cols, target.rows);
  std::vector<cv::Point2f> corners;
  double scale = 1.0;
  const cv::Mat search = SearchImage(gray, &scale);
  bool found = false;
  // kAuto: classic first (more accurate where it finds the board, see detect.h), then SB.
  if (options.detector != ChessboardDetector::kSectorBased) {
    found = FindClassicChessboard(search, size, &corners);
    if (found) d.method = DetectionMethod::kClassic;
  }
  if (!found && options.detector != ChessboardDetector::kClassic) {
    corners.clear();
    found = cv::findChessboardCornersSB(
        search, size, corners, cv::CALIB_CB_NORMALIZE_IMAGE | cv::CALIB_CB_EXHAUSTIVE | cv::CALIB_CB_ACCURACY);
    if (found) d.method = DetectionMethod::kSectorBased;
  }
  if (!found) {
    d.status = DetectionStatus::kNotFound;
    d.message = "no " + std::to_string(target.cols) + "x" + std::to_string(target.rows) +
                " checkerboard found";
    return d;
  }
  if (static_cast<int>(corners.size()) != target.size()) {
    d.status = DetectionStatus::kTooFewPoints;
    d.message = "found " + std::to_string(corners.size()) + " of " + std::to_string(target.size()) + " corners";
    return d;
  }
  if (scale < 1.0) {
    // Refined at full resolution, whichever detector found the board.
    for (cv::Point2f& c : corners) c = AtFullResolution(c, scale);
    d.searched_cols = search.cols;
    d.searched_rows = search.rows;
  }
  if (d.method == DetectionMethod::kClassic || scale < 1.0) {
    RefineChessboardCorners(gray, target.cols, target.rows, options, &corners);
  }
  CanonicalOrder(target.cols, target.rows, &corners);
  for (const cv::Point2f& c : corners) d.pixels.emplace_back(c.x, c.y);
  d.status = DetectionStatus::kOk;
  d.message = "checkerboard corners by " + d.MethodText();
  return d;
}

// Consistent numbering (detect.h): right-handed axes for square boards, point 1 nearer the
// image's top-left.
void CanonicalOrder(int cols, int rows, std::vector<cv::Point2f>* corners) {
  auto at = [&](int i, int j) { return (*corners)[i * cols + j]; };
  if (cols == rows) {
    const cv::Point2f x = at(0, 1) - at(0, 0), y = at(1, 0) - at(0, 0);
    if (x.x * y.y - x.y * y.x < 0) {  // transpose: run along the other axis
      std::vector<cv::Point2f> t(corners->size());
      for (int i = 0; i < rows; ++i) {
        for (int j = 0; j < cols; ++j) t[i * cols + j] = at(j, i);
      }
      *corners = t;
    }
  }
  const cv::Point2f first = corners->front(), last = corners->back();
  if (first.x + first.y > last.x + last.y) std::reverse(corners->begin(), corners->end());
}

}  // namespace p4pcal::internal
