// SPDX-License-Identifier: Apache-2.0
// Coded targets (ChArUco, AprilGrid): detect.h says what is done; coded_target.h the layouts.
#include <algorithm>
#include <array>
#include <cmath>
#include <map>
#include <numeric>

#include <Eigen/Dense>

#include <opencv2/calib3d.hpp>
#include <opencv2/imgproc.hpp>

#include "p4pcal/base/coded_target.h"
#include "vision/detect_internal.h"
#include "vision/coded_markers.h"
#include "vision/marker_decode.h"

namespace p4pcal::internal {
namespace {

struct Points {
  std::vector<int> ids;
  std::vector<cv::Point2f> pixels;  // full resolution
  int dropped = 0;
};

// ChArUco corners: each from the homography of its two adjacent markers (both decoded),
// refined with a window inside the marker's margin.
Points CharucoCorners(const cv::Mat& gray, double scale, const PlanarTarget& t, const BoardMarkers& b,
                      const DetectOptions& options) {
  std::map<std::pair<int, int>, int> at;
  for (size_t m = 0; m < t.markers.size(); ++m) at[MarkerGridPosition(t, static_cast<int>(m))] = static_cast<int>(m);
  const double s = t.spacing_mm;
  // The window stays inside the light squares' margin around the markers.
  const double fraction = std::min(options.window_fraction, 0.8 * (t.spacing_mm - t.marker_mm) / 2 / t.spacing_mm);
  Points out;
  for (int y = 0; y < t.rows; ++y) {
    for (int x = 0; x < t.cols; ++x) {
      std::vector<int> adjacent;
      for (const auto& square : {std::pair{x, y}, std::pair{x + 1, y}, std::pair{x, y + 1}, std::pair{x + 1, y + 1}}) {
        const auto it = at.find(square);
        if (it != at.end()) adjacent.push_back(it->second);
      }
      const bool both = adjacent.size() == 2 && b.found[adjacent[0]] && b.found[adjacent[1]];
      cv::Matx33d h;
      if (!both || !FitMarkers(t, b, adjacent, &h)) continue;
      const cv::Point2f board((x + 1) * s, (y + 1) * s);
      const cv::Point2f p = AtFullResolution(Apply(h, board), scale);
      const double side_px = CellHeight(AtFullResolution(Apply(h, board + cv::Point2f(s, 0)), scale) - p,
                                        AtFullResolution(Apply(h, board + cv::Point2f(0, s)), scale) - p);
      cv::Point2f refined = p;
      if (!Refine(gray, HalfWindow(side_px, fraction, options), &refined)) {
        ++out.dropped;
        continue;
      }
      out.ids.push_back(y * t.cols + x);
      out.pixels.push_back(refined);
    }
  }
  return out;
}

// AprilGrid points: every decoded tag's corners (Kalibr's numbering, coded_target.h), refined
// with a window inside the tag's border and the gap's corner square.
Points AprilGridCorners(const cv::Mat& gray, double scale, const PlanarTarget& t, const BoardMarkers& b,
                        double fraction, const DetectOptions& options) {
  const int c2 = t.cols;  // points per row: 2 x tag columns
  Points out;
  std::vector<std::pair<int, cv::Point2f>> found;
  for (size_t m = 0; m < t.markers.size(); ++m) {
    if (!b.found[m]) continue;
    const int id = t.markers[m].id, tc = id % t.board_cols, tr = id / t.board_cols;
    const int base = 2 * c2 * tr + 2 * tc;
    // Marker corners as drawn (top-left, top-right, bottom-right, bottom-left) are the tag's
    // lower-right, lower-left, upper-left and upper-right corners (coded_target.h).
    const std::array<int, 4> point = {base + 1, base, base + c2, base + c2 + 1};
    // Refined in the search image when that is the image itself; else once more at full resolution.
    Quad q;
    for (int k = 0; k < 4; ++k) q[k] = AtFullResolution(b.quads[m][k], scale);
    std::array<bool, 4> refined = b.refined[m];
    if (scale < 1.0) q = RefineQuad(gray, q, fraction, options, &refined);
    for (int k = 0; k < 4; ++k) {
      if (refined[k]) {
        found.push_back({point[k], q[k]});
      } else {
        ++out.dropped;
      }
    }
  }
  std::sort(found.begin(), found.end(), [](const auto& a, const auto& c) { return a.first < c.first; });
  for (const auto& [id, p] : found) {
    out.ids.push_back(id);
    out.pixels.push_back(p);
  }
  return out;
}

// Where the neighbours (board mm -> image px) put the board point `p`, and the image length of
// one `pitch_mm` along the board's x there: a quadratic in the board's coordinates when at least
// 8 neighbours determine it, else their homography (at least 5). A homography is exact for a
// plane under perspective; a lens bends it, and through a fisheye near the image circle's edge by
// more than a pixel across 1.5 pitches, which a quadratic follows (perspective, to its second
// order, too). False when neither can be fitted.
bool PredictFromNeighbours(const std::vector<cv::Point2f>& from_mm, const std::vector<cv::Point2f>& to_px,
                           const cv::Point2f& p, double pitch_mm, cv::Point2f* predicted, double* pitch_px) {
  if (from_mm.size() >= 8) {
    Eigen::MatrixXd a(from_mm.size(), 6);
    Eigen::MatrixXd b(from_mm.size(), 2);
    for (size_t j = 0; j < from_mm.size(); ++j) {
      const double x = (from_mm[j].x - p.x) / pitch_mm, y = (from_mm[j].y - p.y) / pitch_mm;
      a.row(j) << 1, x, y, x * x, x * y, y * y;
      b.row(j) << to_px[j].x, to_px[j].y;
    }
    const Eigen::ColPivHouseholderQR<Eigen::MatrixXd> qr(a);
    if (qr.rank() == 6) {
      const Eigen::MatrixXd c = qr.solve(b);
      *predicted = cv::Point2f(static_cast<float>(c(0, 0)), static_cast<float>(c(0, 1)));
      *pitch_px = std::hypot(c(1, 0), c(1, 1));
      return true;
    }
  }
  cv::Matx33d h;
  if (from_mm.size() < 5 || !FitHomography(from_mm, to_px, &h)) return false;
  *predicted = Apply(h, p);
  *pitch_px = cv::norm(Apply(h, p + cv::Point2f(static_cast<float>(pitch_mm), 0)) - *predicted);
  return true;
}

// The points that agree with their neighbours on the board: each point's pixel against where
// the points within 1.5 pitches of it on the board (itself left out) put it
// (PredictFromNeighbours), within 0.5 px plus 5 % of the local pitch in px (3 % dropped a good
// outer corner of the real EuRoC frame, whose neighbours are all on one side). The worst point
// beyond that is dropped and the rest tested again, so that one bad corner does not drag its
// neighbours' fits. Returns the number dropped.
int DropInconsistent(const PlanarTarget& t, double pitch_mm, Points* points) {
  const size_t n = points->ids.size();
  std::vector<bool> kept(n, true);
  // Each point's excess over its tolerance (<= 0: consistent), recomputed after a drop only for
  // the points whose neighbourhood held the dropped one.
  auto excess = [&](size_t i) {
    const Eigen::Vector2d& p = t.points_mm[points->ids[i]];
    std::vector<cv::Point2f> from, to;
    for (size_t j = 0; j < n; ++j) {
      if (j == i || !kept[j] || (t.points_mm[points->ids[j]] - p).norm() > 1.5 * pitch_mm) continue;
      from.push_back(ToCv(t.points_mm[points->ids[j]]));
      to.push_back(points->pixels[j]);
    }
    cv::Point2f predicted;
    double pitch_px = 0;
    if (!PredictFromNeighbours(from, to, ToCv(p), pitch_mm, &predicted, &pitch_px)) return 0.0;
    return cv::norm(predicted - points->pixels[i]) - (0.5 + 0.05 * pitch_px);
  };
  std::vector<double> over(n);
  for (size_t i = 0; i < n; ++i) over[i] = excess(i);
  int dropped = 0;
  for (;;) {
    size_t worst = n;
    for (size_t i = 0; i < n; ++i) {
      if (kept[i] && over[i] > 0 && (worst == n || over[i] > over[worst])) worst = i;
    }
    if (worst == n) break;
    kept[worst] = false;
    ++dropped;
    const Eigen::Vector2d& w = t.points_mm[points->ids[worst]];
    for (size_t i = 0; i < n; ++i) {
      if (kept[i] && (t.points_mm[points->ids[i]] - w).norm() <= 1.5 * pitch_mm) over[i] = excess(i);
    }
  }
  Points out;
  for (size_t i = 0; i < n; ++i) {
    if (!kept[i]) continue;
    out.ids.push_back(points->ids[i]);
    out.pixels.push_back(points->pixels[i]);
  }
  out.dropped = points->dropped;
  *points = std::move(out);
  return dropped;
}

}  // namespace

Detection DetectCodedTarget(const cv::Mat& gray, const PlanarTarget& t, const DetectOptions& options) {
  Detection d;
  d.method = t.type == TargetType::kCharuco ? DetectionMethod::kCharuco : DetectionMethod::kAprilGrid;
  StatusOr<MarkerCodebook> codes = LoadCodebook(t);
  if (!codes.ok()) {
    d.status = DetectionStatus::kUnsupported;
    d.message = codes.status().message();
    return d;
  }
  double scale = 1.0;
  const cv::Mat search = SearchImage(gray, &scale);
  const BoardMarkers b = FindBoardMarkers(search, t, *codes, options);
  if (b.duplicate >= 0) {
    d.status = DetectionStatus::kDuplicateIds;
    d.message = "marker " + std::to_string(t.markers[b.duplicate].id) +
                " is in the image twice: two copies of the board? (no points taken from either)";
    return d;
  }
  d.dropped = b.dropped;
  d.markers_predicted = b.predicted_count;
  const double fraction = QuadWindowFraction(t, *codes);
  d.markers_found = static_cast<int>(std::count(b.found.begin(), b.found.end(), true));
  if (d.markers_found == 0) {
    d.status = DetectionStatus::kNotFound;
    d.message = "no marker of the board found (" + t.dictionary + ")";
    return d;
  }
  Points points = t.type == TargetType::kCharuco ? CharucoCorners(gray, scale, t, b, options)
                                                 : AprilGridCorners(gray, scale, t, b, fraction, options);
  d.dropped += points.dropped + DropInconsistent(t, t.spacing_mm, &points);
  d.ids = points.ids;
  for (const cv::Point2f& p : points.pixels) d.pixels.emplace_back(p.x, p.y);
  const std::string counts = std::to_string(d.ids.size()) + " of " + std::to_string(t.size()) + " points from " +
                             std::to_string(d.markers_found) + " markers (" + std::to_string(d.markers_predicted) +
                             " by prediction), " + std::to_string(d.dropped) + " dropped";
  if (d.ids.size() < 4) {
    d.status = DetectionStatus::kTooFewPoints;
    d.message = counts + ": fewer than 4 points";
    return d;
  }
  d.status = DetectionStatus::kOk;
  d.message = counts;
  if (scale < 1.0) {
    d.searched_cols = search.cols;
    d.searched_rows = search.rows;
  }
  return d;
}

}  // namespace p4pcal::internal