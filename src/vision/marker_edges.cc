// SPDX-License-Identifier: Apache-2.0
// The corners of a marker's black square as the intersections of its four edges, each a line
// fitted to sub-pixel edge points sampled along the whole side (marker_decode.h).
#include <algorithm>
#include <cmath>
#include <vector>

#include <Eigen/Dense>

#include "vision/marker_decode.h"

namespace p4pcal::internal {
namespace {

// A line n . x = c (|n| = 1) through edge points found across the side a -> b: at each of its
// inner points, where the grey level along the normal, within +-reach px, crosses halfway between
// its ends. False with fewer than 5 points or an RMS distance above 0.3 px.
bool EdgeLine(const cv::Mat& gray, const cv::Point2f& a, const cv::Point2f& b, double reach, Eigen::Vector3d* line) {
  const Eigen::Vector2d pa(a.x, a.y), pb(b.x, b.y);
  const double length = (pb - pa).norm();
  if (!(length > 8)) return false;
  const Eigen::Vector2d d = (pb - pa) / length, normal(-d(1), d(0));
  constexpr double kStep = 0.25;
  const int samples = static_cast<int>(2 * reach / kStep) + 1;
  std::vector<Eigen::Vector2d> points;
  for (double s = 0.15 * length; s <= 0.85 * length; s += 1.0) {
    const Eigen::Vector2d base = pa + s * d;
    std::vector<double> profile(samples);
    bool inside = true;
    for (int k = 0; k < samples && inside; ++k) {
      const Eigen::Vector2d x = base + (-reach + k * kStep) * normal;
      inside = SampleBilinear(gray, x(0), x(1), &profile[k]);
    }
    if (!inside) continue;
    // The edge: where the profile crosses halfway between its two ends (the dark border and the
    // light surround), which a symmetric blur keeps at the step; linear between samples (the
    // gradient's peak of a bilinear profile would snap to the pixel grid).
    const double mid = 0.5 * (profile.front() + profile.back());
    if (!(std::abs(profile.back() - profile.front()) >= 10)) continue;  // no contrast: occluded or off the edge
    int crossing = -1;
    for (int k = 0; k + 1 < samples; ++k) {
      if ((profile[k] - mid) * (profile[k + 1] - mid) <= 0 && profile[k] != profile[k + 1]) {
        if (crossing >= 0) {  // two crossings: another edge within reach
          crossing = -2;
          break;
        }
        crossing = k;
      }
    }
    if (crossing < 0) continue;
    const double offset = (mid - profile[crossing]) / (profile[crossing + 1] - profile[crossing]);
    const int best = crossing;
    points.push_back(base + (-reach + (best + offset) * kStep) * normal);
  }
  if (points.size() < 5) return false;
  Eigen::Vector2d mean = Eigen::Vector2d::Zero();
  for (const Eigen::Vector2d& p : points) mean += p;
  mean /= static_cast<double>(points.size());
  Eigen::Matrix2d scatter = Eigen::Matrix2d::Zero();
  for (const Eigen::Vector2d& p : points) scatter += (p - mean) * (p - mean).transpose();
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d> solver(scatter);
  const Eigen::Vector2d n = solver.eigenvectors().col(0);  // the normal: the smallest spread
  if (!(std::sqrt(solver.eigenvalues()(0) / points.size()) <= 0.3)) return false;
  *line = Eigen::Vector3d(n(0), n(1), n.dot(mean));
  return true;
}

}  // namespace

int RefineMarkerEdges(const cv::Mat& gray, double reach_px, std::array<cv::Point2f, 4>* quad,
                      std::array<bool, 4>* refined) {
  std::array<Eigen::Vector3d, 4> lines;
  std::array<bool, 4> found{};
  for (int k = 0; k < 4; ++k) found[k] = EdgeLine(gray, (*quad)[k], (*quad)[(k + 1) % 4], reach_px, &lines[k]);
  const std::array<cv::Point2f, 4> in = *quad;
  int count = 0;
  for (int k = 0; k < 4; ++k) {  // corner k joins the sides k - 1 and k
    const int before = (k + 3) % 4;
    if (!found[before] || !found[k]) continue;
    const Eigen::Vector3d& l1 = lines[before];
    const Eigen::Vector3d& l2 = lines[k];
    const double det = l1(0) * l2(1) - l1(1) * l2(0);
    if (std::abs(det) < 1e-3) continue;  // near-parallel sides
    const double x = (l1(2) * l2(1) - l1(1) * l2(2)) / det, y = (l1(0) * l2(2) - l1(2) * l2(0)) / det;
    if (!(std::hypot(x - in[k].x, y - in[k].y) <= reach_px)) continue;
    (*quad)[k] = cv::Point2f(static_cast<float>(x), static_cast<float>(y));
    (*refined)[k] = true;
    ++count;
  }
  return count;
}

}  // namespace p4pcal::internal
