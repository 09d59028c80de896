// SPDX-License-Identifier: Apache-2.0
// Monte Carlo of a system design: for each nominal attitude, each error source alone and all
// together, and each estimator, synthesise observations with the error applied, estimate, and
// compare with the truth. Random sources draw fresh errors every trial; systematic sources are
// fixed offsets (one trial shows their bias exactly: the row says trials = 1).
//
// Reproducible: trial t of (attitude a, source s) draws from its own stream seeded by
// (seed, a, s, t), so the numbers do not depend on the thread count.
#pragma once

#include <cstdint>
#include <functional>
#include <limits>
#include <string>
#include <vector>

#include "p4pcal/base/run_control.h"
#include "p4pcal/base/shard.h"
#include "p4pcal/analysis/budget.h"
#include "p4pcal/base/error.h"
#include "p4pcal/base/option_fields.h"
#include "p4pcal/estimators/estimator_names.h"

namespace p4pcal {

struct SystemDesign;

// Every model has standard deviation sigma: N(0, sigma^2), U(-sqrt(3) sigma, +sqrt(3) sigma),
// or +-sigma with random sign (the seed's section 4.2 test).
enum class NoiseModel { kGaussian, kUniform, kRandomSign };
const char* NoiseModelName(NoiseModel model);  // gaussian, uniform, random_sign
StatusOr<NoiseModel> ParseNoiseModel(const std::string& name);

// The most trials one row may have (at ~1 M trials/s, about 2 minutes a row).
inline constexpr int kMaxSimulationTrials = 100000000;

struct SimulateOptions {
  int trials = 10000;  // 2 .. kMaxSimulationTrials
  uint64_t seed = 1;
  NoiseModel noise_model = NoiseModel::kGaussian;
  // The rows to simulate; empty: every source alone and all together (kTotal).
  std::vector<BudgetSource> sources;
  // Threads; progress after each block of trials, with the trials done and in all; with cancel
  // set, the run stops within a block of trials and returns Interrupted.
  RunControl run;
  // One share of the rows (base/shard.h): the rows of share K of N, each with the numbers it has
  // in the whole run (its seed and its ratio's threshold are the whole run's), so that the
  // shares' rows in order are the whole run's rows, to the last bit.
  Shard shard;

  Status Validate() const;
};

// SimulateOptions' fields as the CLI's flags and Python's keywords name them (option_fields.h):
// trials, seed and noise_model (not `sources`, `run` or `shard`, the caller's).
const std::vector<OptionField<SimulateOptions>>& SimulateOptionFields();

struct SimulationRow {
  Estimator estimator = Estimator::kPaper;
  int n_points = 0;
  std::vector<int> point_ids;  // the points seen (the design's visibility), of target_points
  int target_points = 0;
  Attitude attitude;
  BudgetSource source = BudgetSource::kTotal;  // kTotal: all sources together
  int trials = 0;
  Vector6d predicted = Vector6d::Zero();  // the budget's first-order value
  // The share of `predicted` that is a bias, not a spread: a systematic source's whole value;
  // for the total, the signed sum of the systematic sources' values (0 for a random source).
  // Monte Carlo shows it in `mean`: compare `predicted` with McRms(), not with `std_dev`.
  Vector6d predicted_bias = Vector6d::Zero();
  Vector6d mean = Vector6d::Zero();       // mean error (bias); q order, rad and mm
  Vector6d std_dev = Vector6d::Zero();
  Vector6d max_abs = Vector6d::Zero();
  int failures = 0;  // trials whose estimate failed (excluded from the statistics)
  // McRms() / predicted; NaN where the prediction is rounding (below 1e-9 of the run's largest
  // prediction of that quantity: a source without a first-order effect on it).
  Vector6d mc_rms_over_predicted = Vector6d::Constant(std::numeric_limits<double>::quiet_NaN());

  // sqrt(mean^2 + std^2): the root-mean-square error, what the first-order value predicts.
  Vector6d McRms() const { return (mean.cwiseProduct(mean) + std_dev.cwiseProduct(std_dev)).cwiseSqrt(); }
  bool PredictionIncludesBias() const { return predicted_bias.cwiseAbs().maxCoeff() > 0; }
};

StatusOr<std::vector<SimulationRow>> Simulate(const SystemDesign& design,
                                              const SimulateOptions& options);

// How well the budget predicts Monte Carlo: over every row's quantities with a prediction > 0,
// the ratio mc_rms / predicted (SimulationRow::mc_rms_over_predicted, where defined), how many
// are within 1 +- tolerance, and the worst.
struct SimulationAgreement {
  double tolerance = 0.1;
  int within = 0, compared = 0;
  double worst_ratio = 1.0;
  std::string worst;  // e.g. "closed_form (5, 3, 3) deg total pitch"
  std::string Summary() const;  // "the budget is within +-10 % of Monte Carlo on N of M values; worst: ..."
};
SimulationAgreement CompareWithBudget(const std::vector<SimulationRow>& rows, double tolerance = 0.1);


}  // namespace p4pcal
