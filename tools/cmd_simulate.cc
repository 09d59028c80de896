// SPDX-License-Identifier: Apache-2.0
// p4pcal simulate: Monte Carlo of a system design against the first-order budget.
#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include <unistd.h>

#include "commands.h"
#include "option_flags.h"
#include "p4pcal/analysis/design.h"
#include "p4pcal/analysis/simulate.h"
#include "p4pcal/base/io.h"
#include "p4pcal/analysis/rig_budget.h"
#include "p4pcal/formats/rig_budget_report.h"
#include "p4pcal/formats/simulation_report.h"

namespace p4pcal::cli {

namespace {

// The rows as a table on stdout, every quantity with its unit, then how well the budget did.
void PrintRows(const std::vector<SimulationRow>& rows) {
  std::printf("%-12s %-18s %-16s %7s %-8s %-4s %11s %11s %11s %11s %11s %6s\n", "estimator", "attitude (deg)", "source",
              "trials", "quantity", "unit", "predicted", "mc_mean", "mc_std", "mc_rms", "mc_max_abs", "ratio");
  static const char* const kNames[6] = {"azimuth", "pitch", "roll", "tx", "ty", "tz"};
  bool any_bias = false;
  int zero_rows = 0;
  const std::vector<int>* noted_ids = nullptr;
  for (const SimulationRow& r : rows) {
    if (r.n_points < r.target_points && (!noted_ids || *noted_ids != r.point_ids)) {
      std::printf("%d of the target's %d points seen at this attitude (ids %s)\n", r.n_points, r.target_points,
                  FormatPointIds(r.point_ids).c_str());
      noted_ids = &r.point_ids;
    }
    char attitude[64];
    std::snprintf(attitude, sizeof(attitude), "(%g, %g, %g)", DegFromRad(r.attitude.azimuth_rad),
                  DegFromRad(r.attitude.pitch_rad), DegFromRad(r.attitude.roll_rad));
    const Vector6d rms = r.McRms();
    const std::string source = std::string(BudgetSourceName(r.source)) + (r.PredictionIncludesBias() ? "*" : "");
    any_bias = any_bias || r.PredictionIncludesBias();
    for (int q = 0; q < 6; ++q) {
      // A quantity the source does not move at all (zero predicted and in every trial): CSV only.
      if (r.predicted(q) == 0 && r.mean(q) == 0 && r.std_dev(q) == 0 && r.max_abs(q) == 0) {
        ++zero_rows;
        continue;
      }
      const double f = q < 3 ? DegFromRad(1.0) : 1.0;
      std::printf("%-12s %-18s %-16s %7d %-8s %-4s %11.6f %11.6f %11.6f %11.6f %11.6f %6s\n", EstimatorName(r.estimator),
                  attitude, source.c_str(), r.trials, kNames[q], q < 3 ? "deg" : "mm", f * r.predicted(q), f * r.mean(q),
                  f * r.std_dev(q), f * rms(q), f * r.max_abs(q),
                  std::isfinite(r.mc_rms_over_predicted(q)) ? FormatNumber(r.mc_rms_over_predicted(q), 3).c_str() : "-");
    }
    if (r.failures > 0) {
      std::printf("  note: %d trials failed to estimate and are excluded\n", r.failures);
    }
  }
  if (zero_rows > 0) std::printf("(%d rows exactly zero in every column, in the CSV only)\n", zero_rows);
  if (any_bias) {
    std::printf("* the prediction includes a bias (systematic sources), which Monte Carlo shows in mc_mean: "
                "compare predicted with mc_rms = sqrt(mc_mean^2 + mc_std^2); ratio = mc_rms / predicted\n");
  }
  std::printf("%s\n", CompareWithBudget(rows).Summary().c_str());
}


// The flags' values that make the options (a usage error names the flag).
struct SimulateFlags {
  std::string csv, shard, rig;
  int threads = 0;
  SimulateOptions options;  // SimulateOptionFields' flags bind to it
  OptionFlags<SimulateOptions> option_text;
};

StatusOr<SimulateOptions> OptionsOf(const SimulateFlags& f) {
  SimulateOptions options = f.options;
  if (Status s = ApplyOptionFlags(f.option_text, &options); !s.ok()) return s;
  StatusOr<int> resolved = ResolveThreads(f.threads);
  if (!resolved.ok()) return resolved.status();
  options.run.threads = *resolved;
  StatusOr<Shard> shard = ParseShard(f.shard);
  if (!shard.ok()) return shard.status();
  options.shard = *shard;
  if (Status s = options.Validate(); !s.ok()) return s;
  return options;
}

// With a rig (the design's rig: section or --rig): the point budget's Monte Carlo, printed.
Status SimulateRig(const SystemDesign& design, const SimulateFlags& f, const SimulateOptions& options) {
  StatusOr<RigBudgetInput> in = RigBudgetInputOf(design, f.rig);
  if (!in.ok()) return in.status();
  RigSimulationOptions rig_options;
  rig_options.trials = options.trials;
  rig_options.seed = options.seed;
  rig_options.run = options.run;
  StatusOr<std::vector<RigPointSimulation>> rows = SimulateRigBudget(in->rig, in->points_mm, in->image_noise_px, rig_options);
  if (!rows.ok()) return rows.status().WithContext("rig");
  std::printf("\n%s", RigSimulationTable(*rows).c_str());
  return Status::Ok();
}

}  // namespace

int RunSimulate(const std::vector<std::string>& args) {
  DesignFlags design_flags;
  SimulateFlags f;
  FlagParser flags("simulate",
                   "Monte Carlo of a rig design: for each attitude, each error source alone and all\n"
                   "together, and each estimator, synthesises observations with the error applied,\n"
                   "estimates, and compares with the truth. Prints, per row, the budget's prediction\n"
                   "beside the Monte Carlo mean (bias), standard deviation, RMS (sqrt(mean^2 + std^2), what\n"
                   "the prediction predicts) and largest error, in deg for angles and mm for translations,\n"
                   "and ends with how many values the budget predicts within +-10 %.\n"
                   "Without --config: the seed's Tables 1-2.");
  AddDesignFlags(&flags, &design_flags);
  AddOptionFlags(&flags, SimulateOptionFields(), &f.options, &f.option_text);
  flags.AddInt("threads", &f.threads, kThreadsHelp);
  flags.AddString("csv", &f.csv, "write the results as CSV here (angles in deg, translations in mm)");
  flags.AddString("rig", &f.rig,
                  "rig file from p4pcal calibrate --camera: its cameras, poses and joint covariance replace the design's "
                  "rig: section; with either, --trials rig measurements of the working points (mm) are simulated too");
  flags.AddString("shard", &f.shard,
                  "K/N: simulate the K-th of N contiguous shares of the rows (estimator, attitude, source), each "
                  "row with the numbers it has in the whole run; the CSVs of shards 1..N concatenate to the "
                  "unsharded one (shards 2..N write no header line)",
                  "K/N");
  if (Status s = flags.Parse(args); !s.ok()) return Fail("simulate", s.message(), kExitUsage);
  if (flags.help_requested()) return flags.PrintHelp();
  StatusOr<SimulateOptions> options = OptionsOf(f);
  if (!options.ok()) return Fail("simulate", options.status().message(), kExitUsage);
  if (!f.csv.empty()) {
    if (Status s = CheckOutputFiles({{"--config", design_flags.config}}, {{"--csv", f.csv}}); !s.ok()) {
      return Fail("simulate", s.message(), kExitFailure);
    }
  }
  int exit_code = kExitFailure;
  StatusOr<SystemDesign> design = DesignFromFlags(flags, design_flags, &exit_code);
  if (!design.ok()) return Fail("simulate", design.status().message(), exit_code);
  options->run.progress = TerminalProgress("simulate", "trials");
  StatusOr<std::vector<SimulationRow>> rows = Simulate(*design, *options);
  if (!rows.ok()) return Fail("simulate", rows.status().message(), kExitFailure);
  if (!f.csv.empty()) {
    if (Status s = WriteFileAtomically(f.csv, ShardCsv(SimulationCsv(*rows, options->noise_model), options->shard)); !s.ok()) {
      return Fail("simulate", s.message(), kExitFailure);
    }
  }
  if (rows->empty()) {  // more shards than rows: an empty share is not a failure
    std::fprintf(stderr, "p4pcal simulate: --shard %s: no row falls in this share\n", f.shard.c_str());
    return kExitOk;
  }
  PrintRows(*rows);
  if (design->rig || !f.rig.empty()) {
    if (Status s = SimulateRig(*design, f, *options); !s.ok()) return Fail("simulate", s.message(), kExitFailure);
  }
  return kExitOk;
}

}  // namespace p4pcal::cli
