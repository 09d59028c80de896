// Coded targets (ChArUco, AprilGrid): detect.h says what is done; coded_target.h the layouts.
#include <algorithm>
#include <array>
#include <cmath>
#include <map>
#include <numeric>

#include <opencv2/aruco.hpp>
#include <opencv2/calib3d.hpp>
#include <opencv2/imgproc.hpp>

#include "p4pcal/base/coded_target.h"
#include "vision/detect_internal.h"
#include "vision/marker_decode.h"

namespace p4pcal::internal {
namespace {

using Quad = std::array<cv::Point2f, 4>;

struct BoardMarkers {
  std::vector<bool> found;  // per target marker
  std::vector<Quad> quads;  // its corners in the search image (valid where found)
  std::vector<bool> predicted;
};

cv::Point2f ToCv(const Eigen::Vector2d& p) { return cv::Point2f(static_cast<float>(p(0)), static_cast<float>(p(1))); }

cv::Point2f Apply(const cv::Matx33d& h, const cv::Point2f& p) {
  const cv::Vec3d q = h * cv::Vec3d(p.x, p.y, 1.0);
  return cv::Point2f(static_cast<float>(q[0] / q[2]), static_cast<float>(q[1] / q[2]));
}

// The homography taking the board corners of `markers` to their image corners (least squares
// over all of them); false when it cannot be fitted.
bool FitMarkers(const PlanarTarget& t, const BoardMarkers& b, const std::vector<int>& markers, cv::Matx33d* h) {
  std::vector<cv::Point2f> from, to;
  for (int m : markers) {
    for (int k = 0; k < 4; ++k) {
      from.push_back(ToCv(t.markers[m].corners_mm[k]));
      to.push_back(b.quads[m][k]);
    }
  }
  if (from.size() < 4) return false;
  const cv::Mat fitted = cv::findHomography(from, to, 0);
  if (fitted.empty()) return false;
  *h = cv::Matx33d(fitted);
  return std::isfinite((*h)(2, 2)) && std::abs((*h)(2, 2)) > 1e-12;
}

// The largest corner distance (px) between marker m's image corners and their prediction by h.
double PredictionError(const PlanarTarget& t, const BoardMarkers& b, int m, const cv::Matx33d& h) {
  double worst = 0;
  for (int k = 0; k < 4; ++k) worst = std::max(worst, static_cast<double>(cv::norm(Apply(h, ToCv(t.markers[m].corners_mm[k])) - b.quads[m][k])));
  return worst;
}

cv::Point2f Centre(const Quad& q) { return (q[0] + q[1] + q[2] + q[3]) * 0.25f; }

// Markers within two squares or tags of each other (Chebyshev distance on the grid).
std::vector<std::vector<int>> Neighbours(const PlanarTarget& t) {
  std::vector<std::pair<int, int>> at(t.markers.size());
  for (size_t m = 0; m < at.size(); ++m) at[m] = MarkerGridPosition(t, static_cast<int>(m));
  std::map<std::pair<int, int>, int> index;
  for (size_t m = 0; m < at.size(); ++m) index[at[m]] = static_cast<int>(m);
  std::vector<std::vector<int>> near(at.size());
  for (size_t m = 0; m < at.size(); ++m) {
    for (int dy = -2; dy <= 2; ++dy) {
      for (int dx = -2; dx <= 2; ++dx) {
        const auto it = index.find({at[m].first + dx, at[m].second + dy});
        if (it != index.end() && it->second != static_cast<int>(m)) near[m].push_back(it->second);
      }
    }
  }
  return near;
}

// Keeps the markers that agree with the board's geometry: two neighbours agree when each one's
// homography puts the other's corners within a quarter of their distance (a mis-decoded marker
// is at least a square or tag pitch from where its id belongs); the largest group of markers
// linked by agreement is kept. Returns the number dropped.
int KeepConsistent(const PlanarTarget& t, const std::vector<std::vector<int>>& near, BoardMarkers* b) {
  const int n = static_cast<int>(t.markers.size());
  std::vector<cv::Matx33d> own(n);
  std::vector<bool> fitted(n, false);
  for (int m = 0; m < n; ++m) fitted[m] = b->found[m] && FitMarkers(t, *b, {m}, &own[m]);
  std::vector<int> group(n, -1);
  std::vector<int> size;
  for (int m = 0; m < n; ++m) {
    if (!fitted[m] || group[m] >= 0) continue;
    const int g = static_cast<int>(size.size());
    size.push_back(0);
    std::vector<int> stack = {m};
    group[m] = g;
    while (!stack.empty()) {
      const int i = stack.back();
      stack.pop_back();
      ++size[g];
      for (int j : near[i]) {
        if (!fitted[j] || group[j] >= 0) continue;
        const double tol = 0.25 * cv::norm(Centre(b->quads[i]) - Centre(b->quads[j]));
        if (PredictionError(t, *b, j, own[i]) < tol && PredictionError(t, *b, i, own[j]) < tol) {
          group[j] = g;
          stack.push_back(j);
        }
      }
    }
  }
  const int best = size.empty() ? -1 : static_cast<int>(std::max_element(size.begin(), size.end()) - size.begin());
  int dropped = 0;
  for (int m = 0; m < n; ++m) {
    if (!b->found[m]) continue;
    if (group[m] != best || best < 0 || size[best] < 2) {
      b->found[m] = false;
      ++dropped;
    }
  }
  return dropped;
}

// A corner's half-window: `fraction` of the distance (px) to its neighbour on the board, at
// least options.min_window_px.
int HalfWindow(double distance_px, double fraction, const DetectOptions& options) {
  return std::max(options.min_window_px, static_cast<int>(fraction * distance_px));
}

// Refines `p` by cornerSubPix with half-window `half`; false when refinement left the window
// (it was drawn to another edge or corner) or the window the image.
bool Refine(const cv::Mat& gray, int half, cv::Point2f* p) {
  const cv::Point2f start = *p;
  if (start.x < half + 1 || start.y < half + 1 || start.x > gray.cols - half - 2 || start.y > gray.rows - half - 2) return false;
  std::vector<cv::Point2f> one = {start};
  cv::cornerSubPix(gray, one, cv::Size(half, half), cv::Size(-1, -1),
                   cv::TermCriteria(cv::TermCriteria::EPS + cv::TermCriteria::COUNT, 50, 1e-4));
  if (!(cv::norm(one[0] - start) <= half)) return false;
  *p = one[0];
  return true;
}

// The fraction of a marker's side that a corner's half-window may take: inside its black
// border and its light surround (ChArUco's margin, AprilGrid's gap with its corner square).
double QuadWindowFraction(const PlanarTarget& t, const MarkerCodebook& codes) {
  const double border = static_cast<double>(codes.border_bits) / codes.cells();
  const double surround = (t.type == TargetType::kAprilGrid ? t.tag_spacing_ratio * t.marker_mm
                                                            : (t.spacing_mm - t.marker_mm) / 2) / t.marker_mm;
  return 0.8 * std::min(border, surround);
}

double ShortestSide(const Quad& q) {
  double side = 1e30;
  for (int k = 0; k < 4; ++k) side = std::min(side, static_cast<double>(cv::norm(q[k] - q[(k + 1) % 4])));
  return side;
}

// The marker's corners refined in `image` (OpenCV's marker corners are the vertices of a
// polygon fitted to a thresholded contour, a pixel or two inside the corner); *refined counts
// the corners refined (the others are left as they were).
Quad RefineQuad(const cv::Mat& image, const Quad& q, double fraction, const DetectOptions& options, int* refined) {
  Quad out = q;
  *refined = 0;
  const int half = HalfWindow(ShortestSide(q), fraction, options);
  for (int k = 0; k < 4; ++k) {
    cv::Point2f p = q[k];
    if (Refine(image, half, &p)) {
      out[k] = p;
      ++*refined;
    }
  }
  return out;
}

// Missing markers predicted from at least two decoded neighbours and decoded there; repeated
// while markers are added (each pass reaches further). Returns the number added.
int PredictMissing(const cv::Mat& search, const PlanarTarget& t, const std::vector<std::vector<int>>& near,
                   const MarkerCodebook& codes, const DetectOptions& options, BoardMarkers* b) {
  const double fraction = QuadWindowFraction(t, codes);
  int added = 0;
  for (int pass = 0; pass < 4; ++pass) {
    int this_pass = 0;
    for (size_t m = 0; m < t.markers.size(); ++m) {
      if (b->found[m]) continue;
      std::vector<int> known;
      for (int j : near[m]) {
        if (b->found[j]) known.push_back(j);
      }
      cv::Matx33d h;
      if (known.size() < 2 || !FitMarkers(t, *b, known, &h)) continue;
      Quad q;
      for (int k = 0; k < 4; ++k) q[k] = Apply(h, ToCv(t.markers[m].corners_mm[k]));
      int refined = 0;
      q = RefineQuad(search, q, fraction, options, &refined);
      if (!DecodesAs(search, q, codes, static_cast<int>(m), &q)) continue;
      b->found[m] = true;
      b->predicted[m] = true;
      b->quads[m] = q;
      ++this_pass;
    }
    added += this_pass;
    if (this_pass == 0) break;
  }
  return added;
}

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
      const double side_px = std::min(cv::norm(AtFullResolution(Apply(h, board + cv::Point2f(s, 0)), scale) - p),
                                      cv::norm(AtFullResolution(Apply(h, board + cv::Point2f(0, s)), scale) - p));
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
    Quad q;
    for (int k = 0; k < 4; ++k) q[k] = AtFullResolution(b.quads[m][k], scale);
    const int half = HalfWindow(ShortestSide(q), fraction, options);
    for (int k = 0; k < 4; ++k) {
      cv::Point2f refined = q[k];
      if (!Refine(gray, half, &refined)) {
        ++out.dropped;
        continue;
      }
      found.push_back({point[k], refined});
    }
  }
  std::sort(found.begin(), found.end(), [](const auto& a, const auto& c) { return a.first < c.first; });
  for (const auto& [id, p] : found) {
    out.ids.push_back(id);
    out.pixels.push_back(p);
  }
  return out;
}

// Markers of the board as OpenCV's detector finds them, or the duplicated id when one is found
// twice among the markers that agree with the board (two boards in view).
int DetectBoardMarkers(const cv::Mat& search, const PlanarTarget& t, const MarkerCodebook& codes, BoardMarkers* b) {
  cv::Ptr<cv::aruco::DetectorParameters> params = cv::aruco::DetectorParameters::create();
  params->markerBorderBits = t.marker_border_bits;
  params->cornerRefinementMethod = cv::aruco::CORNER_REFINE_NONE;
  std::vector<std::vector<cv::Point2f>> corners, rejected;
  std::vector<int> ids;
  cv::aruco::detectMarkers(search, codes.dictionary, corners, ids, params, rejected);
  const int n = static_cast<int>(t.markers.size());
  b->found.assign(n, false);
  b->predicted.assign(n, false);
  b->quads.assign(n, Quad{});
  std::vector<int> seen(n, 0);
  for (size_t k = 0; k < ids.size(); ++k) {
    if (ids[k] < 0 || ids[k] >= n || corners[k].size() != 4) continue;  // markers ids 0..n-1 (coded_target.h)
    if (seen[ids[k]]++ > 0) continue;
    b->found[ids[k]] = true;
    for (int c = 0; c < 4; ++c) b->quads[ids[k]][c] = corners[k][c];
  }
  for (int m = 0; m < n; ++m) {
    if (seen[m] > 1) return m;
  }
  return -1;
}

}  // namespace

Detection DetectCodedTarget(const cv::Mat& gray, const PlanarTarget& t, const DetectOptions& options) {
  Detection d;
  d.method = t.type == TargetType::kCharuco ? "charuco" : "aprilgrid";
  StatusOr<MarkerCodebook> codes = LoadCodebook(t);
  if (!codes.ok()) {
    d.status = DetectionStatus::kUnsupported;
    d.message = codes.status().message();
    return d;
  }
  double scale = 1.0;
  const cv::Mat search = SearchImage(gray, &scale);
  BoardMarkers b;
  const int duplicate = DetectBoardMarkers(search, t, *codes, &b);
  if (duplicate >= 0) {
    d.status = DetectionStatus::kDuplicateIds;
    d.message = "marker " + std::to_string(t.markers[duplicate].id) +
                " is in the image twice: two copies of the board? (no points taken from either)";
    return d;
  }
  const std::vector<std::vector<int>> near = Neighbours(t);
  d.dropped = KeepConsistent(t, near, &b);
  const double fraction = QuadWindowFraction(t, *codes);
  for (size_t m = 0; m < t.markers.size(); ++m) {
    int refined = 0;
    if (b.found[m]) b.quads[m] = RefineQuad(search, b.quads[m], fraction, options, &refined);
  }
  d.markers_predicted = PredictMissing(search, t, near, *codes, options, &b);
  d.markers_found = static_cast<int>(std::count(b.found.begin(), b.found.end(), true));
  if (d.markers_found == 0) {
    d.status = DetectionStatus::kNotFound;
    d.message = "no marker of the board found (" + t.dictionary + ")";
    return d;
  }
  Points points = t.type == TargetType::kCharuco ? CharucoCorners(gray, scale, t, b, options)
                                                 : AprilGridCorners(gray, scale, t, b, fraction, options);
  d.dropped += points.dropped;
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
  if (scale < 1.0) d.method += " on a " + std::to_string(search.cols) + "x" + std::to_string(search.rows) + " reduction";
  return d;
}

}  // namespace p4pcal::internal
