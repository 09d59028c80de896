// SPDX-License-Identifier: Apache-2.0
// How the attitude precision of one view grows with the target: the design's alternative
// targets under its image noise only, at its first nominal attitude, each by the first-order
// prediction (paper, closed_form), the Jacobian covariance (refined) and Monte Carlo. The study
// `p4pcal compare-targets` runs, as data, a Markdown report and an SVG plot.
#pragma once

#include <functional>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "p4pcal/analysis/design.h"
#include "p4pcal/analysis/simulate.h"
#include "p4pcal/base/error.h"
#include "p4pcal/base/target.h"

namespace p4pcal {

struct TargetComparisonEntry {
  std::string group;                     // the series it belongs to (TargetVariant::group)
  PlanarTarget target;
  Eigen::Vector2d extent_mm = Eigen::Vector2d::Zero();  // width and height of its points
  std::vector<SimulationRow> rows;       // one per estimator, image noise only
};

struct TargetComparison {
  SystemDesign design;                   // as compared: one attitude, image noise only
  int trials = 0;
  std::vector<std::string> groups;       // in order of first appearance
  std::vector<TargetComparisonEntry> entries;  // one per alternative target, in design order

  std::vector<SimulationRow> Rows() const;  // every entry's rows, in order
};

// Runs the comparison: `options` gives the trials, seed and threads (its sources are replaced
// by image noise); `progress`, when set, is called after each target. Errors: no alternative
// targets, or the one that failed ("alternative_targets[3]: ...").
StatusOr<TargetComparison> CompareTargets(const SystemDesign& design, SimulateOptions options,
                                          const std::function<void(long long done, long long total)>& progress = nullptr);


}  // namespace p4pcal
