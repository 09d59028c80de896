// SPDX-License-Identifier: Apache-2.0
#include <algorithm>
#include <array>
#include <cmath>
#include <optional>

#include <opencv2/imgproc.hpp>

#include "vision/detect_internal.h"
#include "p4pcal/base/attitude.h"
#include "p4pcal/base/target.h"

namespace p4pcal::internal {
namespace {

constexpr size_t kSquareCandidates = 40;  // the blobs FindSquare looks at, largest first

// Among the convex quadrilaterals of similar blobs (the first 40), the one whose blobs are most
// alike and whose blob size best matches the side (when `expected_ratio`, the marker diameter
// over the side, is known), else the largest; in clockwise image order.
std::optional<std::array<int, 4>> FindSquare(const std::vector<cv::KeyPoint>& blobs, double expected_ratio) {
  double best_score = 1e30;
  std::optional<std::array<int, 4>> best;
  const int n = static_cast<int>(std::min(blobs.size(), kSquareCandidates));
  for (int a = 0; a < n; ++a) {
    for (int b = a + 1; b < n; ++b) {
      for (int c = b + 1; c < n; ++c) {
        for (int e = c + 1; e < n; ++e) {
          const int idx[4] = {a, b, c, e};
          double smin = 1e30, smax = 0;
          cv::Point2f mean(0, 0);
          for (int i : idx) {
            smin = std::min<double>(smin, blobs[i].size);
            smax = std::max<double>(smax, blobs[i].size);
            mean += blobs[i].pt * 0.25f;
          }
          if (smax > 1.6 * smin) continue;  // markers of one size (foreshortening < 1.6x)
          std::array<int, 4> order = {a, b, c, e};
          std::sort(order.begin(), order.end(), [&](int i, int j) {
            const cv::Point2f u = blobs[i].pt - mean, v = blobs[j].pt - mean;
            return std::atan2(u.y, u.x) < std::atan2(v.y, v.x);
          });
          // Convex, clockwise in the image (angles increase with y down).
          bool convex = true;
          double area = 0, side = 0;
          for (int k = 0; k < 4; ++k) {
            const cv::Point2f p = blobs[order[k]].pt, q = blobs[order[(k + 1) % 4]].pt, r = blobs[order[(k + 2) % 4]].pt;
            const cv::Point2f u = q - p, v = r - q;
            if (u.x * v.y - u.y * v.x <= 0) convex = false;
            area += 0.5 * (p.x * q.y - q.x * p.y);
            side += 0.25 * cv::norm(u);
          }
          if (!convex || !(area > 0)) continue;
          double score = -area;
          if (expected_ratio > 0) {
            const double ratio = 0.5 * (smin + smax) / side;
            if (ratio < 0.6 * expected_ratio || ratio > 1.6 * expected_ratio) continue;
            score = std::abs(std::log(ratio / expected_ratio)) + std::log(smax / smin);
          }
          if (score < best_score) {
            best_score = score;
            best = order;
          }
        }
      }
    }
  }
  return best;
}

// How far a bright blob stands out: the mean of its core (within 0.7 of its radius) less the mean
// of the ring from 1.5 to 2.5 radii around it, over the ring's standard deviation. A printed
// marker stands out by tens (white on black, the ring's spread its noise); a blob that a threshold
// cuts out of noise or texture by about one (its core is bright by selection, its ring about as
// spread as the core is bright: about 1 on uniform noise, 1.4 on binary noise).
double BlobContrast(const cv::Mat& gray, const cv::KeyPoint& blob) {
  const double r = std::max(1.0, 0.5 * blob.size);
  double core = 0, ring = 0, ring2 = 0;
  int n_core = 0, n_ring = 0;
  const int reach = static_cast<int>(std::ceil(2.5 * r));
  const int cx = static_cast<int>(std::lround(blob.pt.x)), cy = static_cast<int>(std::lround(blob.pt.y));
  for (int y = std::max(0, cy - reach); y <= std::min(gray.rows - 1, cy + reach); ++y) {
    for (int x = std::max(0, cx - reach); x <= std::min(gray.cols - 1, cx + reach); ++x) {
      const double d = std::hypot(x - blob.pt.x, y - blob.pt.y) / r;
      const double v = gray.at<uchar>(y, x);
      if (d <= 0.7 || (x == cx && y == cy)) {
        core += v;
        ++n_core;
      } else if (d >= 1.5 && d <= 2.5) {
        ring += v;
        ring2 += v * v;
        ++n_ring;
      }
    }
  }
  if (n_core == 0 || n_ring < 8) return 0.0;  // at the image's edge: not judged a marker
  const double mean = ring / n_ring;
  const double spread = std::sqrt(std::max(0.0, ring2 / n_ring - mean * mean));
  return (core / n_core - mean) / std::max(spread, 2.0);  // 2 DN: an 8-bit sensor's least noise
}

// The blobs that stand out as markers do (BlobContrast at least kMinMarkerContrast), in the
// blobs' order, up to the kSquareCandidates that FindSquare looks at (noise holds thousands).
constexpr double kMinMarkerContrast = 4.0;
std::vector<cv::KeyPoint> Markers(const cv::Mat& gray, const std::vector<cv::KeyPoint>& blobs) {
  std::vector<cv::KeyPoint> markers;
  for (size_t i = 0; i < blobs.size() && markers.size() < kSquareCandidates; ++i) {
    if (BlobContrast(gray, blobs[i]) >= kMinMarkerContrast) markers.push_back(blobs[i]);
  }
  return markers;
}

}  // namespace

// The seed's 4-marker square among clutter (detect.h): the fast blobs first, OpenCV's
// multi-threshold blob detector when they hold no square (uneven light that one threshold
// cannot split), so the square is found whenever SimpleBlobDetector finds it.
Detection DetectSquareMarkers(const cv::Mat& gray, const PlanarTarget& target, const DetectOptions& options) {
  const double expected_ratio =
      target.marker_diameter_mm > 0 ? target.marker_diameter_mm / target.spacing_mm : 0.0;  // diameter / side
  std::vector<cv::KeyPoint> blobs = Markers(gray, FastBlobs(gray, false));
  std::optional<std::array<int, 4>> square = FindSquare(blobs, expected_ratio);
  if (!square) {  // on at most kMaxSearchPixels (detect.h); the centres are measured at full resolution
    blobs.clear();
    double scale = 1.0;
    const cv::Mat search = SearchImage(gray, &scale);
    BlobDetector(search, false, true)->detect(search, blobs);
    for (cv::KeyPoint& blob : blobs) {
      blob.pt = AtFullResolution(blob.pt, scale);
      blob.size /= static_cast<float>(scale);
    }
    blobs = Markers(gray, blobs);
    square = FindSquare(blobs, expected_ratio);
  }
  if (!square) {
    Detection d;
    d.status = blobs.size() < 4 ? DetectionStatus::kTooFewPoints : DetectionStatus::kNotFound;
    d.message = "no four markers forming the square (" + std::to_string(blobs.size()) +
                (blobs.size() == kSquareCandidates ? " or more" : "") + " bright blobs that stand out as markers)";
    return d;
  }
  // Point 1 nearest the top-left direction (-135 deg with y down), then clockwise.
  const std::array<int, 4>& best = *square;
  cv::Point2f mean(0, 0);
  for (int i : best) mean += blobs[i].pt * 0.25f;
  int first = 0;
  double best_angle = 1e30;
  for (int k = 0; k < 4; ++k) {
    const cv::Point2f u = blobs[best[k]].pt - mean;
    const double diff = std::abs(std::remainder(std::atan2(u.y, u.x) + 0.75 * kPi, 2 * kPi));
    if (diff < best_angle) {
      best_angle = diff;
      first = k;
    }
  }
  std::vector<double> roi;
  std::vector<Eigen::Vector2d> coarse;
  for (int k = 0; k < 4; ++k) {
    const cv::KeyPoint& blob = blobs[best[(first + k) % 4]];
    coarse.emplace_back(blob.pt.x, blob.pt.y);
    roi.push_back(1.0 * blob.size);  // twice the blob's radius
  }
  return MeasuredBlobs(gray, false, options, std::move(coarse), roi, "marker");
}

}  // namespace p4pcal::internal
