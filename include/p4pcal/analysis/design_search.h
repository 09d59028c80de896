// SPDX-License-Identifier: Apache-2.0
// The inverse of the budget: the cheapest design that meets a required precision (`p4pcal
// design`). The quantities that may vary are keys of the design file, each over a range; every
// combination on their grid is built, its first-order budget (budget.h) computed at each nominal
// attitude for each of the design's estimators, and the cheapest whose every budget meets the
// requirement is confirmed by Monte Carlo (simulate.h) before it is returned. Should Monte Carlo
// refute it, the next cheapest is tried. When none meets the requirement, the closest design (the
// smallest worst ratio of predicted to required sigma) is returned with the requirement that binds.
#pragma once

#include <algorithm>
#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "p4pcal/analysis/design.h"
#include "p4pcal/analysis/simulate.h"
#include "p4pcal/base/error.h"
#include "p4pcal/base/run_control.h"
#include "p4pcal/estimators/pose_requirement.h"

namespace p4pcal {

// The most designs one search builds (the product of the variables' value counts).
inline constexpr long long kMaxDesignCandidates = 1000000;

// The intervals of a varied key given without a step (MIN:MAX).
inline constexpr int kDefaultDesignIntervals = 100;

// A design file key (e.g. target.side_mm, nominal.translation_mm[2]) over min, min + step, ... max.
struct DesignVariable {
  std::string key;
  double min = 0, max = 0, step = 0;  // step 0: min and max only (or min alone when they are equal)

  // "KEY=MIN:MAX[:STEP]" (a comma-separated list of them in ParseList); the error names the entry.
  // Without STEP: kDefaultDesignIntervals equal intervals; for an integer key (target.cols,
  // target.rows, camera.resolution_px[i]) every integer, or whole steps when there are more than
  // kDefaultDesignIntervals + 1 of them.
  static StatusOr<DesignVariable> Parse(const std::string& text);
  static StatusOr<std::vector<DesignVariable>> ParseList(const std::string& text);
  Status Validate() const;  // finite, min <= max, step >= 0; names the key
  int count() const;        // the number of values
  double value(int index) const;  // index in [0, count()); the last is max
};

// What a design costs: the target's largest extent (mm, its points' bounding box), its number of
// points, or the value of one of the varied keys.
enum class DesignCost { kTargetExtent, kTargetPoints, kVariable };
struct DesignCostSpec {
  DesignCost kind = DesignCost::kTargetExtent;
  std::string key;  // kVariable: the varied key
  // target_extent_mm, target_points or a varied key; the error lists the names.
  static StatusOr<DesignCostSpec> Parse(const std::string& name, const std::vector<DesignVariable>& vary);
  std::string Name() const;
};

struct DesignSearchOptions {
  PoseRequirement requirement;  // at every nominal attitude, for every estimator of the design
  // A rig design's (rig_budget.h): the largest acceptable 1-sigma of a triangulated point, every axis
  // of every working point, all sources (mm); 0: none. At least one of the two is required.
  double required_point_sigma_mm = 0.0;
  std::vector<DesignVariable> vary;
  DesignCostSpec cost;
  // Monte Carlo of the chosen design (all sources together, simulate.h). A design is confirmed
  // when every trial estimates and no quantity's Monte Carlo RMS exceeds its requirement by more
  // than three standard errors of an RMS of `trials` draws (3 / sqrt(2 trials): 2.1 % at 10 000),
  // the estimate's own noise.
  int trials = 10000;
  uint64_t seed = 1;
  NoiseModel noise_model = NoiseModel::kGaussian;
  int max_confirmations = 5;  // designs tried by Monte Carlo before the search gives up
  // The Monte Carlo's threads; progress as designs are evaluated (done, total); cancel: not read.
  RunControl run;

  Status Validate() const;
};

// One design of the grid, as the budget sees it.
struct DesignCandidate {
  std::vector<double> values;  // of the varied keys, in order
  double cost = 0;
  // Per quantity, the largest |total first-order| over the attitudes and estimators (rad, mm).
  Vector6d worst_predicted = Vector6d::Zero();
  // Per quantity, worst_predicted / required (0 where nothing is required); the largest is the
  // binding one.
  Vector6d ratio = Vector6d::Zero();
  int binding_quantity = 0;
  std::string binding_where;  // the attitude and estimator of the binding value, e.g. "(30, 5, 5) deg, paper"
  // With required_point_sigma_mm: the largest total 1-sigma of a working point's axis (mm), its
  // ratio to the requirement, and where ("point 2, z").
  double worst_point_sigma_mm = 0, point_ratio = 0;
  std::string point_where;
  double WorstRatio() const { return std::max(ratio.maxCoeff(), point_ratio); }
  bool meets() const { return WorstRatio() <= 1.0; }
};

// Builds the design for the values of the varied keys, in DesignSearchOptions::vary's order.
using DesignBuilder = std::function<StatusOr<SystemDesign>(const std::vector<double>& values)>;

struct DesignSearchResult {
  bool met = false;  // by the budget and confirmed by Monte Carlo
  DesignCandidate chosen;  // the design returned: the cheapest confirmed, or the closest
  SystemDesign design;
  std::vector<SimulationRow> monte_carlo;  // of `design` (when a design met the budget)
  Vector6d monte_carlo_worst_rms = Vector6d::Zero();  // per quantity, the largest RMS over the rows
  double monte_carlo_worst_point_rms_mm = 0;  // with required_point_sigma_mm: the largest axis RMS
  long long evaluated = 0;  // designs whose budget was computed
  long long invalid = 0;    // value combinations the design file refused (first_invalid says why)
  std::string first_invalid;
  int meeting_budget = 0;   // designs whose budget met the requirement
  std::vector<DesignCandidate> refuted;  // met the budget, not Monte Carlo (cheapest first)
};

StatusOr<DesignSearchResult> SearchDesigns(const DesignBuilder& build, const DesignSearchOptions& options);

// "target.side_mm = 450, nominal.translation_mm[2] = 2000" (up to 12 significant digits).
std::string DesignValuesText(const std::vector<DesignVariable>& vary, const std::vector<double>& values);

// The largest of every quantity's |value| over the rows' budgets or Monte Carlo RMS, for reports.
Vector6d WorstTotal(const std::vector<Budget>& budgets);

}  // namespace p4pcal
