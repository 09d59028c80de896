// SPDX-License-Identifier: Apache-2.0
// Private: the reflectance of a coded target (ChArUco, AprilGrid) in its plane, for render.cc
// (images with truth) and the printable sheet: 0 dark, 1 light, 0.5 outside the plate.
#pragma once

#include <vector>

#include <Eigen/Core>

#include "p4pcal/base/target.h"
#include "vision/marker_decode.h"

namespace p4pcal::internal {

class CodedPattern {
 public:
  // `target` and `codes` (LoadCodebook(target)) must outlive the pattern.
  CodedPattern(const PlanarTarget& target, const MarkerCodebook& codes);

  // The reflectance at x (mm) and a lower bound on the distance (mm) to the nearest edge.
  double Value(const Eigen::Vector2d& x, double* edge_distance) const;

  // The plate (light) around the pattern, mm: [lo, hi].
  Eigen::Vector2d lo() const { return plate_lo_; }
  Eigen::Vector2d hi() const { return plate_hi_; }

 private:
  double Marker(int m, const Eigen::Vector2d& x, double* edge) const;
  double Charuco(const Eigen::Vector2d& x, double* edge) const;
  double AprilGrid(const Eigen::Vector2d& x, double* edge) const;

  const PlanarTarget& t_;
  const MarkerCodebook& codes_;
  std::vector<int> marker_at_;  // per board cell (row-major, board_cols x board_rows): marker index or -1
  Eigen::Vector2d plate_lo_, plate_hi_;
};

}  // namespace p4pcal::internal
