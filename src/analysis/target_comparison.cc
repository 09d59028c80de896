// SPDX-License-Identifier: Apache-2.0
#include "p4pcal/analysis/target_comparison.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>
#include <sstream>
#include <utility>

#include "p4pcal/analysis/design.h"
#include "p4pcal/base/io.h"
#include "p4pcal/base/target.h"

namespace p4pcal {
namespace {

// Width and height of the target's points, mm.
Eigen::Vector2d Extent(const PlanarTarget& t) {
  Eigen::Vector2d lo = t.points_mm.front(), hi = lo;
  for (const auto& p : t.points_mm) {
    lo = lo.cwiseMin(p);
    hi = hi.cwiseMax(p);
  }
  return hi - lo;
}

}  // namespace

std::vector<SimulationRow> TargetComparison::Rows() const {
  std::vector<SimulationRow> rows;
  for (const TargetComparisonEntry& e : entries) rows.insert(rows.end(), e.rows.begin(), e.rows.end());
  return rows;
}

namespace {

StatusOr<TargetComparison> CompareTargetsOrThrow(const SystemDesign& design, SimulateOptions options,
                                          const std::function<void(long long done, long long total)>& progress) {
  if (design.alternative_targets.empty()) return Status::Error("alternative_targets: missing or empty");
  options.sources = {BudgetSource::kImageNoise};
  options.run.progress = nullptr;
  if (Status s = options.Validate(); !s.ok()) return s;
  TargetComparison c;
  c.trials = options.trials;
  c.design = design;
  c.design.attitudes = {design.attitudes.front()};
  c.design.errors = {};
  c.design.errors.image_noise_px = design.errors.image_noise_px;
  c.design.alternative_targets.clear();
  const long long total = static_cast<long long>(design.alternative_targets.size());
  for (size_t i = 0; i < design.alternative_targets.size(); ++i) {
    const TargetVariant& v = design.alternative_targets[i];
    SystemDesign d = c.design;
    d.target = v.target;
    StatusOr<std::vector<SimulationRow>> rows = Simulate(d, options);
    if (!rows.ok()) return rows.status().WithContext("alternative_targets[" + std::to_string(i) + "]");
    if (std::find(c.groups.begin(), c.groups.end(), v.group) == c.groups.end()) c.groups.push_back(v.group);
    c.entries.push_back({v.group, v.target, Extent(v.target), std::move(*rows)});
    if (progress) progress(static_cast<long long>(i + 1), total);
  }
  return c;
}

}  // namespace

StatusOr<TargetComparison> CompareTargets(const SystemDesign& design, SimulateOptions options,
                                          const std::function<void(long long done, long long total)>& progress) {
  return NoThrow("target comparison", [&]() -> StatusOr<TargetComparison> {
    return CompareTargetsOrThrow(design, options, progress);
  });
}


}  // namespace p4pcal
