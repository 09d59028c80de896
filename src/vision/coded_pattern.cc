// SPDX-License-Identifier: Apache-2.0
#include "vision/coded_pattern.h"

#include <algorithm>
#include <cmath>

#include "p4pcal/base/coded_target.h"

namespace p4pcal::internal {
namespace {

// Distance from v to the nearest multiple of `step`.
double ToGrid(double v, double step) {
  const double f = v / step - std::floor(v / step);
  return std::min(f, 1 - f) * step;
}

}  // namespace

CodedPattern::CodedPattern(const PlanarTarget& target, const MarkerCodebook& codes)
    : t_(target), codes_(codes), marker_at_(static_cast<size_t>(target.board_cols) * target.board_rows, -1) {
  for (size_t m = 0; m < t_.markers.size(); ++m) {
    const auto [col, row] = MarkerGridPosition(t_, static_cast<int>(m));
    if (col >= 0 && row >= 0 && col < t_.board_cols && row < t_.board_rows) marker_at_[row * t_.board_cols + col] = static_cast<int>(m);
  }
  if (t_.type == TargetType::kCharuco) {  // one square of light plate around the board
    plate_lo_ = Eigen::Vector2d::Constant(-t_.spacing_mm);
    plate_hi_ = Eigen::Vector2d(t_.board_cols + 1, t_.board_rows + 1) * t_.spacing_mm;
  } else {  // the crossing squares span [-gap, n pitch]; half a tag of plate beyond
    const double gap = t_.spacing_mm - t_.marker_mm, margin = gap + t_.marker_mm / 2;
    plate_lo_ = Eigen::Vector2d::Constant(-margin);
    plate_hi_ = Eigen::Vector2d(t_.board_cols, t_.board_rows) * t_.spacing_mm + Eigen::Vector2d::Constant(margin - gap);
  }
}

// Marker m's cells: the marker image's column axis is corners 0 -> 1, its row axis 0 -> 3.
double CodedPattern::Marker(int m, const Eigen::Vector2d& x, double* edge) const {
  const TargetMarker& marker = t_.markers[m];
  const int n = codes_.cells();
  const double cell = t_.marker_mm / n;
  const Eigen::Vector2d across = (marker.corners_mm[1] - marker.corners_mm[0]) / t_.marker_mm;
  const Eigen::Vector2d down = (marker.corners_mm[3] - marker.corners_mm[0]) / t_.marker_mm;
  const Eigen::Vector2d d = x - marker.corners_mm[0];
  const double u = d.dot(across), v = d.dot(down);  // mm along the marker image's columns and rows
  const int col = static_cast<int>(std::floor(u / cell)), row = static_cast<int>(std::floor(v / cell));
  *edge = std::min(ToGrid(u, cell), ToGrid(v, cell));
  return codes_.Light(m, row, col) ? 1.0 : 0.0;
}

double CodedPattern::Charuco(const Eigen::Vector2d& x, double* edge) const {
  const double s = t_.spacing_mm;
  const int i = static_cast<int>(std::floor(x(0) / s)), j = static_cast<int>(std::floor(x(1) / s));
  *edge = std::min(ToGrid(x(0), s), ToGrid(x(1), s));
  if (i < 0 || j < 0 || i >= t_.board_cols || j >= t_.board_rows) return 1.0;  // the plate
  const int m = marker_at_[j * t_.board_cols + i];
  if (m < 0) return 0.0;  // a dark square
  const double margin = (s - t_.marker_mm) / 2;
  const Eigen::Vector2d local = x - Eigen::Vector2d(i * s, j * s);
  const double outline = std::min({std::abs(local(0) - margin), std::abs(local(0) - margin - t_.marker_mm),
                                   std::abs(local(1) - margin), std::abs(local(1) - margin - t_.marker_mm)});
  *edge = std::min(*edge, outline);
  if (local.minCoeff() < margin || local.maxCoeff() > margin + t_.marker_mm) return 1.0;  // the light margin
  double cell_edge = 0;
  const double value = Marker(m, x, &cell_edge);
  *edge = std::min(*edge, cell_edge);
  return value;
}

double CodedPattern::AprilGrid(const Eigen::Vector2d& x, double* edge) const {
  const double p = t_.spacing_mm, s = t_.marker_mm, gap = p - s;
  // The crossing squares: [k p - gap, k p) on each axis, k = 0..n.
  const double kx = std::floor((x(0) + gap) / p), ky = std::floor((x(1) + gap) / p);
  const double fx = x(0) + gap - kx * p, fy = x(1) + gap - ky * p;
  const bool in_gap_x = fx < gap && kx >= 0 && kx <= t_.board_cols;
  const bool in_gap_y = fy < gap && ky >= 0 && ky <= t_.board_rows;
  *edge = std::min({std::min(fx, std::abs(fx - gap)), std::min(fy, std::abs(fy - gap)), p - fx, p - fy});
  if (in_gap_x && in_gap_y) return 0.0;
  if (in_gap_x || in_gap_y) return 1.0;
  const int i = static_cast<int>(std::floor(x(0) / p)), j = static_cast<int>(std::floor(x(1) / p));
  if (i < 0 || j < 0 || i >= t_.board_cols || j >= t_.board_rows) return 1.0;
  double cell_edge = 0;
  const double value = Marker(marker_at_[j * t_.board_cols + i], x, &cell_edge);
  *edge = std::min(*edge, cell_edge);
  return value;
}

double CodedPattern::Value(const Eigen::Vector2d& x, double* edge_distance) const {
  const double plate_edge = std::min((x - plate_lo_).cwiseAbs().minCoeff(), (x - plate_hi_).cwiseAbs().minCoeff());
  if ((x.array() < plate_lo_.array()).any() || (x.array() > plate_hi_.array()).any()) {
    *edge_distance = plate_edge;
    return 0.5;
  }
  const double value = t_.type == TargetType::kCharuco ? Charuco(x, edge_distance) : AprilGrid(x, edge_distance);
  *edge_distance = std::min(*edge_distance, plate_edge);
  return value;
}

}  // namespace p4pcal::internal
