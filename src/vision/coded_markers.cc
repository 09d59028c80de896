// SPDX-License-Identifier: Apache-2.0
// The markers of a coded target in an image (coded_markers.h).
#include "vision/coded_markers.h"

#include <algorithm>
#include <limits>
#include <cmath>
#include <map>
#include <tuple>

#include <Eigen/Dense>

#include <opencv2/aruco.hpp>
#include <opencv2/calib3d.hpp>
#include <opencv2/imgproc.hpp>

#include "p4pcal/base/coded_target.h"
#include "vision/detect_internal.h"

namespace p4pcal::internal {

bool FitMarkers(const PlanarTarget& t, const BoardMarkers& b, const std::vector<int>& markers, cv::Matx33d* h) {
  std::vector<cv::Point2f> from, to;
  for (int m : markers) {
    for (int k = 0; k < 4; ++k) {
      from.push_back(ToCv(t.markers[m].corners_mm[k]));
      to.push_back(b.quads[m][k]);
    }
  }
  return FitHomography(from, to, h);
}

namespace {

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

// The groups (other than `best`, each of at least two markers) that the largest group's geometry
// connects: its homography puts each of their markers within half the distance to that marker's
// nearest neighbour in its own group. A board split by an occluder leaves two groups that no
// neighbour links, both the board's; a mis-decoded marker is a pitch or more from its place, and
// a second board anywhere else.
std::vector<bool> ConnectedGroups(const PlanarTarget& t, const BoardMarkers& b, const std::vector<int>& group,
                                  const std::vector<int>& size, int best) {
  std::vector<bool> keep(size.size(), false);
  if (best < 0) return keep;
  keep[best] = true;
  std::vector<int> members;
  for (size_t m = 0; m < group.size(); ++m) {
    if (group[m] == best) members.push_back(static_cast<int>(m));
  }
  cv::Matx33d h;
  if (members.size() < 2 || !FitMarkers(t, b, members, &h)) return keep;
  for (size_t g = 0; g < size.size(); ++g) {
    if (static_cast<int>(g) == best || size[g] < 2) continue;
    bool agrees = true;
    for (size_t m = 0; m < group.size() && agrees; ++m) {
      if (group[m] != static_cast<int>(g)) continue;
      double nearest = std::numeric_limits<double>::infinity();
      for (size_t o = 0; o < group.size(); ++o) {
        if (o != m && group[o] == static_cast<int>(g)) nearest = std::min(nearest, cv::norm(Centre(b.quads[m]) - Centre(b.quads[o])));
      }
      agrees = PredictionError(t, b, static_cast<int>(m), h) < 0.5 * nearest;
    }
    keep[g] = agrees;
  }
  return keep;
}

// Keeps the markers that agree with the board's geometry: two neighbours agree when each one's
// homography puts the other's corners within a quarter of their distance (a mis-decoded marker
// is at least a square or tag pitch from where its id belongs); the largest group of markers
// linked by agreement is kept, with every other group it connects (ConnectedGroups). Returns the
// number dropped.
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
  const std::vector<bool> keep = ConnectedGroups(t, *b, group, size, best);
  int dropped = 0;
  for (int m = 0; m < n; ++m) {
    if (!b->found[m]) continue;
    if (best < 0 || size[best] < 2 || group[m] < 0 || !keep[group[m]]) {
      b->found[m] = false;
      ++dropped;
    }
  }
  return dropped;
}

// Missing markers predicted from at least two decoded neighbours and decoded there; repeated
// while markers are added (each pass reaches further). Returns the number added.
int PredictMissing(const cv::Mat& search, const PlanarTarget& t, const std::vector<std::vector<int>>& near,
                   const MarkerCodebook& codes, const DetectOptions& options, BoardMarkers* b,
                   std::vector<bool>* tried) {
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
      bool finite = true;
      for (int k = 0; k < 4; ++k) {
        q[k] = Apply(h, ToCv(t.markers[m].corners_mm[k]));
        finite = finite && std::isfinite(q[k].x) && std::isfinite(q[k].y) && std::abs(q[k].x) < 1e6 && std::abs(q[k].y) < 1e6;
      }
      if (!finite) continue;  // beyond the horizon of the neighbours' plane
      tried->at(m) = true;
      std::array<bool, 4> refined{};
      q = RefineQuad(search, q, fraction, options, &refined);
      if (!DecodesAs(search, q, codes, static_cast<int>(m), &q)) continue;
      b->refined[m] = refined;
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

// The board's markers as OpenCV's detector finds them with adaptive-threshold windows of
// `window_min`..`window_max` px (step 10), added to *b where it has none (`added` lists them);
// the quads it rejected, and with `read_ids` false those it read too, go to `candidates`.
// Returns a marker found twice, or -1: twice in one pass, or in this pass at least half its side
// away from where an earlier one found it (two boards in view).
int DetectBoardMarkers(const cv::Mat& search, const PlanarTarget& t, const MarkerCodebook& codes, int window_min,
                       int window_max, bool read_ids, BoardMarkers* b, std::vector<int>* added,
                       std::vector<Quad>* candidates) {
  cv::Ptr<cv::aruco::DetectorParameters> params = cv::aruco::DetectorParameters::create();
  params->markerBorderBits = t.marker_border_bits;
  params->cornerRefinementMethod = cv::aruco::CORNER_REFINE_NONE;
  params->adaptiveThreshWinSizeMin = window_min;
  params->adaptiveThreshWinSizeMax = window_max;
  std::vector<std::vector<cv::Point2f>> corners, rejected;
  std::vector<int> ids;
  cv::aruco::detectMarkers(search, codes.dictionary, corners, ids, params, rejected);
  const auto to_quad = [](const std::vector<cv::Point2f>& c) { return Quad{c[0], c[1], c[2], c[3]}; };
  for (const std::vector<cv::Point2f>& c : rejected) {
    if (c.size() == 4) candidates->push_back(to_quad(c));
  }
  const int n = static_cast<int>(t.markers.size());
  std::vector<int> seen(n, 0);
  for (size_t k = 0; k < ids.size(); ++k) {
    if (corners[k].size() != 4) continue;
    if (!read_ids) {
      candidates->push_back(to_quad(corners[k]));
      continue;
    }
    const int m = ids[k];
    if (m < 0 || m >= n) continue;  // markers ids 0..n-1 (coded_target.h)
    if (seen[m]++ > 0) return m;
    const Quad q = to_quad(corners[k]);
    if (b->found[m]) {
      const double side = cv::norm(b->quads[m][1] - b->quads[m][0]);
      if (cv::norm(Centre(q) - Centre(b->quads[m])) > 0.5 * side) return m;
      continue;
    }
    b->found[m] = true;
    b->quads[m] = q;
    added->push_back(m);
  }
  return -1;
}

// Whether the quad's centre lies inside a marker already found (OpenCV rejects the parts of a
// found marker's bits: most candidates of a board in view).
bool InsideAFoundMarker(const Quad& q, const BoardMarkers& b) {
  const cv::Point2f centre = Centre(q);
  for (size_t m = 0; m < b.found.size(); ++m) {
    if (!b.found[m]) continue;
    const std::vector<cv::Point2f> outline(b.quads[m].begin(), b.quads[m].end());
    if (cv::pointPolygonTest(outline, centre, false) >= 0) return true;
  }
  return false;
}

// The candidates that, refined, read as one of the board's markers not yet found
// (IdentifyMarker): added to *b with their refined corners. A candidate inside a found marker, or
// whose cells do not read as a marker's as they stand (MayBeAMarker), is not refined.
void IdentifyCandidates(const cv::Mat& search, const MarkerCodebook& codes, const std::vector<Quad>& candidates,
                        double fraction, const DetectOptions& options, BoardMarkers* b) {
  for (const Quad& c : candidates) {
    if (InsideAFoundMarker(c, *b) || !MayBeAMarker(search, c, codes)) continue;
    std::array<bool, 4> refined{};
    const Quad q = RefineQuad(search, c, fraction, options, &refined);
    Quad read;
    const int m = IdentifyMarker(search, q, codes, &read);
    if (m < 0 || b->found[m]) continue;
    // The refinement's flags follow the corners into the marker's order.
    for (int k = 0; k < 4; ++k) {
      for (int j = 0; j < 4; ++j) {
        if (read[k] == q[j]) b->refined[m][k] = refined[j];
      }
    }
    b->found[m] = true;
    b->quads[m] = read;
  }
}

// Whether a marker the board's markers put inside the image (the homography of all those found)
// is not found and was not `tried` at its predicted place: missed by the detector, out of the
// prediction's reach. (One tried and not decoded there is occluded, or unreadable: the detector's
// other windows would not read it either.) With `tried` empty: whether one is not found.
bool MarkerMissingInView(const cv::Mat& search, const PlanarTarget& t, const BoardMarkers& b,
                         const std::vector<bool>& tried) {
  std::vector<int> found;
  for (size_t m = 0; m < t.markers.size(); ++m) {
    if (b.found[m]) found.push_back(static_cast<int>(m));
  }
  cv::Matx33d h;
  if (found.size() < 2 || !FitMarkers(t, b, found, &h)) return true;  // nothing to predict from
  for (size_t m = 0; m < t.markers.size(); ++m) {
    if (b.found[m] || (!tried.empty() && tried[m])) continue;
    bool inside = true;
    for (const Eigen::Vector2d& corner : t.markers[m].corners_mm) {
      const cv::Point2f p = Apply(h, ToCv(corner));
      inside = inside && p.x >= 0 && p.y >= 0 && p.x <= search.cols - 1 && p.y <= search.rows - 1;
    }
    if (inside) return true;
  }
  return false;
}

}  // namespace

// OpenCV's detector with its smallest adaptive-threshold window first (3 px: a local edge
// detector that on the real sets finds every marker the default's three windows find, in a third
// of the time); its markers refined, checked and the missing ones predicted; then, only where a
// marker the board puts inside the image is still missing, the default's other windows (13 and
// 23 px), and the same steps for what they add. Where markers are still missing, the quads it
// rejected are read by p4pcal (IdentifyMarker), and the same steps again.
//
// Then, for an AprilGrid where markers are still missing (a marker in view not found, whether or
// not a prediction tried it: through a curved lens a prediction can miss), the same on the image
// with its dark parts thinned by a pixel (a 3 x 3 grey-level dilation): its tags touch the
// crossing squares at their corners, and in a small or steep view the blur joins every tag and
// square into one dark contour, in which OpenCV finds no quad. The thinning parts them; it also
// thins the tags' dark bits, so that OpenCV's reading of them is not used: its quads, refined on
// the image itself, are read by p4pcal there.
BoardMarkers FindBoardMarkers(const cv::Mat& search, const PlanarTarget& t, const MarkerCodebook& codes,
                              const DetectOptions& options) {
  const int n = static_cast<int>(t.markers.size());
  BoardMarkers b;
  b.found.assign(n, false);
  b.predicted.assign(n, false);
  b.quads.assign(n, Quad{});
  b.refined.assign(n, {false, false, false, false});
  const double fraction = QuadWindowFraction(t, codes);
  const std::vector<std::vector<int>> near = Neighbours(t);
  std::vector<bool> dropped(n, false), tried(n, false);
  cv::Mat thinned;
  for (const auto& [window_min, window_max, thin] :
       {std::tuple{3, 3, false}, std::tuple{13, 23, false}, std::tuple{3, 3, true}, std::tuple{13, 23, true}}) {
    if (thin && t.type != TargetType::kAprilGrid) break;  // ChArUco's markers touch no other dark part
    if ((window_min > 3 || thin) && !MarkerMissingInView(search, t, b, thin ? std::vector<bool>{} : tried)) continue;
    if (thin && thinned.empty()) cv::dilate(search, thinned, cv::Mat());
    std::vector<int> added;
    std::vector<Quad> candidates;
    b.duplicate = DetectBoardMarkers(thin ? thinned : search, t, codes, window_min, window_max, !thin, &b, &added, &candidates);
    if (b.duplicate >= 0) return b;
    for (int m : added) b.quads[m] = RefineQuad(search, b.quads[m], fraction, options, &b.refined[m]);
    // The rejected quads are read only where the board's geometry left a marker missing (a whole
    // board's rejected quads are its parts), and checked with the rest.
    for (bool read_candidates : {false, true}) {
      if (read_candidates) {
        if (!MarkerMissingInView(search, t, b, {})) break;
        IdentifyCandidates(search, codes, candidates, fraction, options, &b);
      }
      const std::vector<bool> before = b.found;
      KeepConsistent(t, near, &b);
      for (int m = 0; m < n; ++m) dropped[m] = dropped[m] || (before[m] && !b.found[m]);
      PredictMissing(search, t, near, codes, options, &b, &tried);
    }
  }
  for (int m = 0; m < n; ++m) {
    b.dropped += dropped[m] && !b.found[m];
    b.predicted_count += b.predicted[m] && b.found[m];
  }
  return b;
}

}  // namespace p4pcal::internal
