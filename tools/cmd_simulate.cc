// p4pcal simulate: Monte Carlo of a system design against the first-order budget.
#include <cstdio>
#include <string>
#include <vector>

#include <unistd.h>

#include "commands.h"
#include "p4pcal/analysis/design.h"
#include "p4pcal/analysis/simulate.h"
#include "p4pcal/base/io.h"
#include "p4pcal/formats/simulation_report.h"

namespace p4pcal::cli {

namespace {

// The rows as a table on stdout: angles in deg.
void PrintRows(const std::vector<SimulationRow>& rows) {
  std::printf("%-12s %-22s %-16s %7s %-8s %12s %12s %12s %12s\n", "estimator", "attitude (deg)",
              "source", "trials", "quantity", "predicted", "mc_mean", "mc_std", "mc_max_abs");
  for (const SimulationRow& r : rows) {
    char attitude[64];
    std::snprintf(attitude, sizeof(attitude), "(%g, %g, %g)", DegFromRad(r.attitude.azimuth_rad),
                  DegFromRad(r.attitude.pitch_rad), DegFromRad(r.attitude.roll_rad));
    const char* names[3] = {"azimuth", "pitch", "roll"};
    for (int q = 0; q < 3; ++q) {
      std::printf("%-12s %-22s %-16s %7d %-8s %12.6f %12.6f %12.6f %12.6f\n",
                  EstimatorName(r.estimator), attitude, BudgetSourceName(r.source), r.trials,
                  names[q], DegFromRad(r.predicted(q)), DegFromRad(r.mean(q)),
                  DegFromRad(r.std_dev(q)), DegFromRad(r.max_abs(q)));
    }
    if (r.failures > 0) {
      std::printf("  note: %d trials failed to estimate and are excluded\n", r.failures);
    }
  }
}

}  // namespace

int RunSimulate(const std::vector<std::string>& args) {
  std::string config, estimators, noise_model = "gaussian", csv;
  int trials = 10000, seed = 1, threads = 1;
  FlagParser flags("simulate",
                   "Monte Carlo of a rig design: for each attitude, each error source alone and all\n"
                   "together, and each estimator, synthesises observations with the error applied,\n"
                   "estimates, and compares with the truth. Prints, per row, the budget's prediction\n"
                   "beside the Monte Carlo mean (bias), standard deviation and largest error, in deg\n"
                   "for angles and mm for translations. Without --config: the seed's Tables 1-2.");
  flags.AddString("config", &config, "system-design YAML (docs/config.md); default: built-in seed design");
  flags.AddString("estimators", &estimators,
                  "comma-separated estimators overriding the file's list: paper, closed_form, refined");
  flags.AddInt("trials", &trials, "trials per (attitude, random source, estimator)");
  flags.AddInt("seed", &seed, "random seed; the same seed gives the same numbers at any --threads");
  flags.AddInt("threads", &threads, "worker threads");
  flags.AddString("noise-model", &noise_model,
                  "gaussian, uniform or random_sign (+-sigma), all with the design's sigma (px, mm)");
  flags.AddString("csv", &csv, "write the results as CSV here (angles in deg, translations in mm)");
  if (Status s = flags.Parse(args); !s.ok()) return Fail("simulate", s.message(), kExitUsage);
  if (flags.help_requested()) return flags.PrintHelp();
  SimulateOptions options;
  options.trials = trials;
  options.seed = static_cast<uint64_t>(seed);
  options.threads = threads;
  StatusOr<NoiseModel> model = ParseNoiseModel(noise_model);
  if (!model.ok()) return Fail("simulate", "--noise-model: " + model.status().message(), kExitUsage);
  options.noise_model = *model;
  if (Status s = options.Validate(); !s.ok()) return Fail("simulate", s.message(), kExitUsage);

  if (!csv.empty()) {
    if (Status s = CheckOutputFiles({{"--config", config}}, {{"--csv", csv}}); !s.ok()) {
      return Fail("simulate", s.message(), kExitFailure);
    }
  }
  int exit_code = kExitFailure;
  StatusOr<SystemDesign> design = DesignFromFlags(flags, config, estimators, &exit_code);
  if (!design.ok()) return Fail("simulate", design.status().message(), exit_code);
  options.progress = TerminalProgress("simulate", "trials");
  StatusOr<std::vector<SimulationRow>> rows = Simulate(*design, options);
  if (!rows.ok()) return Fail("simulate", rows.status().message(), kExitFailure);
  if (!csv.empty()) {
    if (Status s = WriteFileAtomically(csv, SimulationCsv(*rows, *model)); !s.ok()) {
      return Fail("simulate", s.message(), kExitFailure);
    }
  }
  PrintRows(*rows);
  return kExitOk;
}

}  // namespace p4pcal::cli
