// SPDX-License-Identifier: Apache-2.0
#include "p4pcal/analysis/simulate.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <random>
#include <sstream>
#include <string>

#include "p4pcal/analysis/design.h"
#include "p4pcal/base/attitude.h"
#include "p4pcal/base/camera.h"
#include "p4pcal/base/io.h"
#include "p4pcal/base/names.h"
#include "p4pcal/base/pose.h"
#include "p4pcal/base/target.h"
#include "p4pcal/estimators/estimator.h"
#include "analysis/trial_noise.h"
#include "base/parallel.h"

namespace p4pcal {
namespace {

using internal::SplitMix;
using internal::TrialNoise;

// The sources a row can apply, alone or (kTotal) together.
bool Applies(BudgetSource row, BudgetSource source) {
  return row == BudgetSource::kTotal || row == source;
}

// One draw of `model` with standard deviation `sigma` (the uniform's half width is sqrt(3) sigma,
// the random sign's magnitude sigma).
double Draw(NoiseModel model, double sigma, TrialNoise& noise) {
  switch (model) {
    case NoiseModel::kGaussian: return sigma * noise.Gaussian();
    case NoiseModel::kUniform: return noise.Uniform(std::sqrt(3.0) * sigma);
    case NoiseModel::kRandomSign: return noise.Bit() ? sigma : -sigma;
  }
  return 0.0;
}

// An angle difference in (-pi, pi]: errors are small, so at most one turn off.
double WrapAngle(double a) {
  if (a > kPi) return a - 2 * kPi;
  if (a <= -kPi) return a + 2 * kPi;
  return a;
}

// One trial: observations of `truth` with the row's errors applied, estimated; the error of
// the estimate in `error` (q order). `target` holds the points seen at the attitude (the
// design's visibility); it is copied only when its points are perturbed.
bool Trial(const SystemDesign& d, const PlanarTarget& target, const Pose& truth, const Vector6d& truth_q,
           const EstimatorOptions& estimator, BudgetSource row, NoiseModel model, TrialNoise& noise, Vector6d* error) {
  const ErrorSources& e = d.errors;
  StatusOr<std::vector<Eigen::Vector2d>> pixels = Status::Error("");
  if (Applies(row, BudgetSource::kTargetPoints) && e.target_points_mm > 0) {
    PlanarTarget observed_target = target;
    for (auto& p : observed_target.points_mm) {
      p(0) += Draw(model, e.target_points_mm, noise);
      p(1) += Draw(model, e.target_points_mm, noise);
    }
    pixels = ProjectTarget(d.camera, truth, observed_target);
  } else {
    pixels = ProjectTarget(d.camera, truth, target);
  }
  if (!pixels.ok()) return false;
  const Eigen::Vector2d center(d.camera.cx_px, d.camera.cy_px);
  for (auto& p : *pixels) {
    if (Applies(row, BudgetSource::kDistortion)) p += e.distortion_percent / 100.0 * (p - center);
    if (Applies(row, BudgetSource::kImageNoise) && e.image_noise_px > 0) {
      p(0) += Draw(model, e.image_noise_px, noise);
      p(1) += Draw(model, e.image_noise_px, noise);
    }
  }
  Intrinsics model_camera = d.camera;
  if (Applies(row, BudgetSource::kPrincipalPoint)) {
    model_camera.cx_px += e.principal_point_px(0);
    model_camera.cy_px += e.principal_point_px(1);
  }
  if (Applies(row, BudgetSource::kFocalLength)) {
    model_camera.fx_px *= 1.0 + e.focal_length_percent / 100.0;
    model_camera.fy_px *= 1.0 + e.focal_length_percent / 100.0;
  }
  StatusOr<PoseEstimate> estimate = EstimatePose(model_camera, target, *pixels, estimator);
  if (!estimate.ok()) return false;
  *error = estimate->Quantities() - truth_q;
  for (int q = 0; q < 3; ++q) (*error)(q) = WrapAngle((*error)(q));
  return true;
}

}  // namespace

constexpr NamedValue<NoiseModel> kNoiseModelNames[] = {
    {NoiseModel::kGaussian, "gaussian"},
    {NoiseModel::kUniform, "uniform"},
    {NoiseModel::kRandomSign, "random_sign"},
};

const char* NoiseModelName(NoiseModel value) { return NameOf(kNoiseModelNames, value); }

StatusOr<NoiseModel> ParseNoiseModel(const std::string& name) { return ParseName(kNoiseModelNames, name, "noise model"); }

namespace {

Status ParseNoiseModelField(const std::string& text, SimulateOptions* o) {
  StatusOr<NoiseModel> model = ParseNoiseModel(text);
  if (!model.ok()) return model.status().WithContext("noise_model");
  o->noise_model = *model;
  return Status::Ok();
}
std::string FormatNoiseModelField(const SimulateOptions& o) { return NoiseModelName(o.noise_model); }
std::vector<std::string> NoiseModelChoices() { return NamesOf(kNoiseModelNames); }

constexpr const char* kTrialsMeaning = "a whole number from 2 to 100000000";

// Below 2 the range's message; above the cap, the cap's.
Status CheckTrials(double trials, const char* name) {
  if (trials > kMaxSimulationTrials) {
    return Status::Error(std::string(name) + ": at most " + std::to_string(kMaxSimulationTrials) +
                         " (p4pcal's cap per row, about 2 minutes a row), got " + FormatNumber(trials, 10));
  }
  if (trials >= 2) return Status::Ok();
  return FieldError(name, kTrialsMeaning, FormatNumber(trials, 10));
}

std::vector<OptionField<SimulateOptions>> MakeSimulateOptionFields() {
  using O = SimulateOptions;
  return {
      IntField<O>("trials", &O::trials, 2, kMaxSimulationTrials, kTrialsMeaning,
                  "trials per (attitude, random source, estimator); at most 10^8, p4pcal's cap per row")
          .WithCheck(CheckTrials),
      SeedField<O>("seed", &O::seed, "random seed; the same seed gives the same numbers at any thread count"),
      TextField<O>("noise_model", ParseNoiseModelField, FormatNoiseModelField,
                   "gaussian, uniform or random_sign (+-sigma), all with the design's sigma (px, mm)")
          .WithChoices(NoiseModelChoices),
  };
}

}  // namespace

const std::vector<OptionField<SimulateOptions>>& SimulateOptionFields() {
  static const std::vector<OptionField<SimulateOptions>> fields = MakeSimulateOptionFields();
  return fields;
}

Status SimulateOptions::Validate() const {
  if (Status s = CheckFields(SimulateOptionFields(), *this); !s.ok()) return s;
  if (Status s = run.Validate(); !s.ok()) return s;
  if (Status s = shard.Validate(); !s.ok()) return s;
  for (BudgetSource s : sources) {
    if (s == BudgetSource::kTargetPointsSeed) {
      return Status::Error("target_points_seed is a prediction, not a source to simulate");
    }
  }
  return Status::Ok();
}

namespace {

// SimulationRow::predicted_bias of `source`'s row.
Vector6d PredictedBias(const Budget& budget, BudgetSource source) {
  if (source != BudgetSource::kTotal) return IsRandomSource(source) ? Vector6d::Zero() : budget.term(source).first_order;
  Vector6d bias = Vector6d::Zero();
  for (const BudgetTerm& t : budget.terms) {
    if (t.source != BudgetSource::kTotal && t.source != BudgetSource::kTargetPointsSeed && !IsRandomSource(t.source)) {
      bias += t.first_order;
    }
  }
  return bias;
}

// Random sources and all together draw `trials`; a systematic source is one fixed offset.
int TrialCount(BudgetSource source, const SimulateOptions& options) {
  return IsRandomSource(source) || source == BudgetSource::kTotal ? options.trials : 1;
}

// What a row's trials read besides the design, and where they sit in the run's one sequence of
// trials (rows in output order, each row's trials in order).
struct RowTrials {
  Pose truth;
  Vector6d truth_q;
  EstimatorOptions estimator;
  BudgetSource source = BudgetSource::kTotal;
  size_t target = 0;  // the attitude's: its points seen (RunTrials' `targets`)
  uint64_t seed = 0;
  long long first = 0;  // the row's first trial in the run's sequence
};

// Welford's running mean and second moment, updated in trial order.
struct RunningMoments {
  int count = 0;
  Vector6d mean = Vector6d::Zero(), m2 = Vector6d::Zero();
  void Add(const Vector6d& x) {
    ++count;
    const Vector6d delta = x - mean;
    mean += delta / count;
    m2 += delta.cwiseProduct(x - mean);
  }
};

}  // namespace

namespace {

// Every row with its prediction, and where its trials start in the one sequence of all trials.
// `targets` gets each attitude's target of the points seen there.
Status PlanRows(const SystemDesign& design, const SimulateOptions& options, const std::vector<BudgetSource>& sources,
                std::vector<SimulationRow>* rows, std::vector<RowTrials>* row_trials, std::vector<PlanarTarget>* targets,
                long long* total_trials) {
  for (size_t a = 0; a < design.attitudes.size(); ++a) {
    const std::string context = "attitude " + std::to_string(a + 1) + " of the design";
    const Pose truth = Pose::FromAttitude(design.attitudes[a], design.translation_mm);
    StatusOr<VisibleTarget> visible = DesignVisibleTarget(design, a);
    if (!visible.ok()) return visible.status().WithContext(context);
    // The target estimated against is the same in every trial: its geometry is checked once.
    if (Status s = CheckTargetGeometry(visible->target); !s.ok()) return s.WithContext(context + ": target");
    targets->push_back(visible->target);
    Vector6d truth_q;
    truth_q << AttitudeFromRotation(truth.rotation).Vector(), truth.translation_mm;
    for (Estimator estimator : design.estimators) {
      EstimatorOptions estimator_options = EstimatorOptionsFor(estimator);
      estimator_options.closed_form.target_checked = true;
      StatusOr<Budget> budget =
          ComputeBudget(estimator, design.camera, visible->target, truth, design.errors);
      if (!budget.ok()) return budget.status().WithContext(context);
      for (const BudgetSource source : sources) {
        const int s = static_cast<int>(source);  // the stream id: stable whatever the list
        SimulationRow row;
        row.estimator = estimator;
        row.n_points = visible->target.size();
        row.point_ids = visible->point_ids;
        row.target_points = design.target.size();
        row.attitude = design.attitudes[a];
        row.source = source;
        row.predicted = budget->term(source).first_order;
        row.predicted_bias = PredictedBias(*budget, source);
        row.trials = TrialCount(source, options);
        rows->push_back(row);
        const uint64_t row_seed = SplitMix(SplitMix(SplitMix(options.seed) ^ a) ^ (s + 16));
        row_trials->push_back({truth, truth_q, estimator_options, source, a, row_seed, *total_trials});
        *total_trials += row.trials;
      }
    }
  }
  return Status::Ok();
}

// Keeps `shard`'s rows; their trials renumbered from 0 in the run's one sequence (a trial's noise
// depends on its row's seed and its index in the row only).
void ShareOfRows(const Shard& shard, std::vector<SimulationRow>* rows, std::vector<RowTrials>* row_trials,
                 long long* total_trials) {
  if (shard.whole()) return;
  const size_t first = shard.First(rows->size()), last = shard.Last(rows->size());
  rows->assign(rows->begin() + first, rows->begin() + last);
  row_trials->assign(row_trials->begin() + first, row_trials->begin() + last);
  *total_trials = 0;
  for (size_t r = 0; r < rows->size(); ++r) {
    (*row_trials)[r].first = *total_trials;
    *total_trials += (*rows)[r].trials;
  }
}

// All trials of all rows; failures and maxima into the rows, the moments into *moments.
void RunTrials(const SystemDesign& design, const SimulateOptions& options, const std::vector<RowTrials>& row_trials,
               const std::vector<PlanarTarget>& targets, long long total_trials, std::vector<SimulationRow>* rows,
               std::vector<RunningMoments>* moments) {
  // In chunks of a fixed size, each run on the threads and reduced in trial order: bounded
  // memory, and the same numbers whatever the thread count.
  constexpr long long kChunk = 65536;
  std::vector<Vector6d> errors(static_cast<size_t>(std::min(kChunk, total_trials)));
  std::vector<char> ok(errors.size(), 0);
  size_t reduce_row = 0;
  for (long long chunk = 0; chunk < total_trials && !options.run.cancelled(); chunk += kChunk) {
    const int size = static_cast<int>(std::min(kChunk, total_trials - chunk));
    // Everything a trial reads by value, outputs by raw pointer: a worker reading the caller's
    // variables (and the design's points) through references shared cache lines with the
    // calling thread's writes; on two threads that cost a sixth of the run, and the copies (per
    // chunk and thread) nothing measurable.
    const NoiseModel model = options.noise_model;
    Vector6d* const error_out = errors.data();
    char* const ok_out = ok.data();
    const RunControl run(options.run.threads, [&](long long done, long long) { options.run.Report(chunk + done, total_trials); },
                         options.run.cancel);
    internal::ParallelFor(
        size, run,
        [design, targets, row_trials, model, chunk, error_out, ok_out](int i) {
          const long long trial = chunk + i;
          const auto next_row = std::upper_bound(row_trials.begin(), row_trials.end(), trial,
                                                 [](long long t, const RowTrials& r) { return t < r.first; });
          const RowTrials& r = *(next_row - 1);
          TrialNoise noise(r.seed ^ SplitMix(static_cast<uint64_t>(trial - r.first)));
          ok_out[i] = Trial(design, targets[r.target], r.truth, r.truth_q, r.estimator, r.source, model, noise, &error_out[i]);
        });
    for (int i = 0; i < size; ++i) {
      while (chunk + i >= row_trials[reduce_row].first + (*rows)[reduce_row].trials) ++reduce_row;
      SimulationRow& row = (*rows)[reduce_row];
      if (!ok[i]) {
        ++row.failures;
        continue;
      }
      (*moments)[reduce_row].Add(errors[i]);
      row.max_abs = row.max_abs.cwiseMax(errors[i].cwiseAbs());
    }
  }
}

// mc_rms / predicted per row and quantity, where the prediction is more than rounding: at least
// 1e-9 of the largest prediction of that quantity in the run, `largest` (a source with no
// first-order effect on a quantity predicts ~1e-17 deg, and Monte Carlo shows ~1e-15 deg of
// rounding).
void SetRatios(const Vector6d& largest, std::vector<SimulationRow>* rows) {
  for (SimulationRow& r : *rows) {
    const Vector6d rms = r.McRms();
    for (int q = 0; q < 6; ++q) {
      r.mc_rms_over_predicted(q) = r.predicted(q) > 1e-9 * largest(q) && r.predicted(q) > 0
                                       ? rms(q) / r.predicted(q)
                                       : std::numeric_limits<double>::quiet_NaN();
    }
  }
}

StatusOr<std::vector<SimulationRow>> SimulateOrThrow(const SystemDesign& design,
                                              const SimulateOptions& options) {
  if (Status s = options.Validate(); !s.ok()) return s;
  std::vector<BudgetSource> sources = options.sources;
  if (sources.empty()) {
    sources = {BudgetSource::kImageNoise,     BudgetSource::kDistortion,
               BudgetSource::kPrincipalPoint, BudgetSource::kFocalLength,
               BudgetSource::kTargetPoints,   BudgetSource::kTotal};
  }
  // Every row and its prediction first; then all trials of all rows as one sequence, so that the
  // threads start once per chunk of that sequence, not once per row (a thread's start and its
  // cold caches cost a tenth of a row of 2000 closed-form trials on two threads).
  std::vector<SimulationRow> rows;
  std::vector<RowTrials> row_trials;
  std::vector<PlanarTarget> targets;
  long long total_trials = 0;
  if (Status s = PlanRows(design, options, sources, &rows, &row_trials, &targets, &total_trials); !s.ok()) return s;
  Vector6d largest = Vector6d::Zero();  // of the whole run, whatever the share
  for (const SimulationRow& r : rows) largest = largest.cwiseMax(r.predicted);
  ShareOfRows(options.shard, &rows, &row_trials, &total_trials);
  std::vector<RunningMoments> moments(rows.size());
  RunTrials(design, options, row_trials, targets, total_trials, &rows, &moments);
  if (options.run.cancelled()) return Status::Interrupted("simulation interrupted");
  for (size_t r = 0; r < rows.size(); ++r) {
    if (moments[r].count == 0) continue;
    rows[r].mean = moments[r].mean;
    rows[r].std_dev = (moments[r].m2 / moments[r].count).cwiseMax(0.0).cwiseSqrt();
  }
  SetRatios(largest, &rows);
  return rows;
}

}  // namespace

StatusOr<std::vector<SimulationRow>> Simulate(const SystemDesign& design,
                                              const SimulateOptions& options) {
  return NoThrow("simulation", [&]() -> StatusOr<std::vector<SimulationRow>> {
    return SimulateOrThrow(design, options);
  });
}


SimulationAgreement CompareWithBudget(const std::vector<SimulationRow>& rows, double tolerance) {
  static const char* const kNames[6] = {"azimuth", "pitch", "roll", "tx", "ty", "tz"};
  SimulationAgreement a;
  a.tolerance = tolerance;
  for (const SimulationRow& r : rows) {
    for (int q = 0; q < 6; ++q) {
      const double ratio = r.mc_rms_over_predicted(q);
      if (!std::isfinite(ratio)) continue;
      ++a.compared;
      a.within += std::abs(ratio - 1) <= tolerance;
      if (a.worst.empty() || std::abs(std::log(ratio)) > std::abs(std::log(a.worst_ratio))) {
        a.worst_ratio = ratio;
        a.worst = std::string(EstimatorName(r.estimator)) + " (" + FormatNumber(DegFromRad(r.attitude.azimuth_rad), 6) +
                  ", " + FormatNumber(DegFromRad(r.attitude.pitch_rad), 6) + ", " +
                  FormatNumber(DegFromRad(r.attitude.roll_rad), 6) + ") deg " + BudgetSourceName(r.source) + " " + kNames[q];
      }
    }
  }
  return a;
}

std::string SimulationAgreement::Summary() const {
  if (compared == 0) return "no prediction to compare with Monte Carlo";
  return "the budget is within +-" + FormatNumber(100 * tolerance, 3) + " % of Monte Carlo (mc_rms / predicted) on " +
         std::to_string(within) + " of " + std::to_string(compared) + " values; worst: " + worst + ", ratio " +
         FormatNumber(worst_ratio, 3);
}

}  // namespace p4pcal
