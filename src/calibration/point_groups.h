// SPDX-License-Identifier: Apache-2.0
// A splined lens's solve (solve.cc): each view's points grouped by the knots they may move in, so
// that a Ceres residual block holds a few points and their ring of knots.
#pragma once

#include <cstddef>
#include <vector>

#include "calibration/problem.h"

namespace p4pcal::internal {

// Points of one view that share a ring: the knots their solve may move them in, the patches of every
// position within a quarter of a knot interval of where they are (GroupByPatch). Knots first..last
// along x and along y.
struct PointGroup {
  int x_first = 0, x_last = 0, y_first = 0, y_last = 0;
  std::vector<int> points;
  std::vector<int> ring;
};

// Per view, its points grouped by ring (PointGroup); false, with the view, when a point is at the
// back pole. Most points are a quarter interval from their patch's edges, so most rings are the
// patch itself (16 knots for order 3): Ceres' Schur elimination costs each group its ring squared.
bool GroupByPatch(const Problem& problem, std::vector<std::vector<PointGroup>>* groups, size_t* failed_view);

// True when every point's patch at the current state is still inside its group's ring.
bool PatchesInRings(const Problem& problem, const std::vector<std::vector<PointGroup>>& groups);

}  // namespace p4pcal::internal
