// SPDX-License-Identifier: Apache-2.0
// The points of a splined lens's views grouped by the knots they may move in (point_groups.h).
#include "calibration/point_groups.h"

#include <algorithm>
#include <array>
#include <cstdlib>
#include <map>
#include <utility>
#include <vector>

#include <Eigen/Core>

#include "p4pcal/base/pose.h"
#include "p4pcal/base/splined_model.h"

namespace p4pcal::internal {
namespace {

// The patch of each point of view v at the current state; false for a point at the lens's back pole.
bool PatchesOfView(const Problem& problem, size_t v, std::vector<SplinedPatch<double>>* patches) {
  double r[9];
  RotationOfPose(problem.poses[v].data(), r);
  const ViewPoints& p = problem.points[v];
  patches->resize(p.size());
  for (int i = 0; i < p.size(); ++i) {
    const double z = problem.warp[0] * p.warp_basis[i](0) + problem.warp[1] * p.warp_basis[i](1);
    Eigen::Vector3d x;
    for (int a = 0; a < 3; ++a) x(a) = r[3 * a] * p.xy_mm[i](0) + r[3 * a + 1] * p.xy_mm[i](1) + r[3 * a + 2] * z + problem.poses[v][3 + a];
    if (!SplinedPatchOf(problem.spline, x, &(*patches)[i])) return false;
  }
  return true;
}

// The knots along one axis that the patches of positions i +- kRingMargin reach (knot intervals;
// patch start s covers knots s - 1 .. s - 2 + order + 1).
constexpr double kRingMargin = 0.25;
std::pair<int, int> RingAlong(const SplinedModel& m, double i, int knots) {
  return {internal::PatchStart(m.order, i - kRingMargin, knots) - 1,
          internal::PatchStart(m.order, i + kRingMargin, knots) - 1 + m.order};
}

}  // namespace

bool GroupByPatch(const Problem& problem, std::vector<std::vector<PointGroup>>* groups, size_t* failed_view) {
  const SplinedModel& m = problem.spline;
  groups->assign(problem.points.size(), {});
  for (size_t v = 0; v < problem.points.size(); ++v) {
    std::vector<SplinedPatch<double>> patches;
    if (!PatchesOfView(problem, v, &patches)) {
      *failed_view = v;
      return false;
    }
    std::map<std::array<int, 4>, size_t> group_of_ring;
    for (size_t i = 0; i < patches.size(); ++i) {
      const auto [x_first, x_last] = RingAlong(m, patches[i].ux * m.KnotsPerU() + (m.nx - 1) / 2.0, m.nx);
      const auto [y_first, y_last] = RingAlong(m, patches[i].uy * m.KnotsPerU() + (m.ny - 1) / 2.0, m.ny);
      const std::array<int, 4> key = {x_first, x_last, y_first, y_last};
      auto [at, added] = group_of_ring.emplace(key, (*groups)[v].size());
      if (added) {
        PointGroup g{x_first, x_last, y_first, y_last, {}, {}};
        for (int y = y_first; y <= y_last; ++y) {
          for (int x = x_first; x <= x_last; ++x) g.ring.push_back(y * m.nx + x);
        }
        (*groups)[v].push_back(g);
      }
      (*groups)[v][at->second].points.push_back(static_cast<int>(i));
    }
  }
  return true;
}

bool PatchesInRings(const Problem& problem, const std::vector<std::vector<PointGroup>>& groups) {
  const int last = problem.spline.order - 1;  // patch start s covers knots s - 1 .. s + last
  for (size_t v = 0; v < problem.points.size(); ++v) {
    std::vector<SplinedPatch<double>> patches;
    if (!PatchesOfView(problem, v, &patches)) return false;
    for (const PointGroup& g : groups[v]) {
      for (int i : g.points) {
        const SplinedPatch<double>& p = patches[i];
        if (p.x0 - 1 < g.x_first || p.x0 + last > g.x_last || p.y0 - 1 < g.y_first || p.y0 + last > g.y_last) return false;
      }
    }
  }
  return true;
}

}  // namespace p4pcal::internal
