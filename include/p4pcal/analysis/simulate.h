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
#include <string>
#include <vector>

#include "p4pcal/analysis/budget.h"
#include "p4pcal/base/error.h"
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
  int threads = 1;
  NoiseModel noise_model = NoiseModel::kGaussian;
  // The rows to simulate; empty: every source alone and all together (kTotal).
  std::vector<BudgetSource> sources;
  // Called from the calling thread after each block of trials with the trials done and in all.
  std::function<void(long long done, long long total)> progress;

  Status Validate() const;
};

struct SimulationRow {
  Estimator estimator = Estimator::kPaper;
  int n_points = 0;
  Attitude attitude;
  BudgetSource source = BudgetSource::kTotal;  // kTotal: all sources together
  int trials = 0;
  Vector6d predicted = Vector6d::Zero();  // the budget's first-order value
  Vector6d mean = Vector6d::Zero();       // mean error (bias); q order, rad and mm
  Vector6d std_dev = Vector6d::Zero();
  Vector6d max_abs = Vector6d::Zero();
  int failures = 0;  // trials whose estimate failed (excluded from the statistics)
};

StatusOr<std::vector<SimulationRow>> Simulate(const SystemDesign& design,
                                              const SimulateOptions& options);


}  // namespace p4pcal
