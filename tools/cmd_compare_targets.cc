// SPDX-License-Identifier: Apache-2.0
// p4pcal compare-targets: attitude precision of alternative targets under image noise, from
// the first-order budget (paper, closed_form), the Jacobian covariance (refined) and Monte
// Carlo; as a table, Markdown and an SVG plot of sigma against the number of points.
#include <cstdio>
#include <string>
#include <utility>
#include <vector>

#include "commands.h"
#include "p4pcal/analysis/design.h"
#include "p4pcal/analysis/simulate.h"
#include "p4pcal/analysis/target_comparison.h"
#include "p4pcal/base/io.h"
#include "p4pcal/formats/design_file.h"
#include "p4pcal/formats/simulation_report.h"
#include "p4pcal/formats/target_comparison_report.h"

namespace p4pcal::cli {

int RunCompareTargets(const std::vector<std::string>& args) {
  constexpr const char* kCommand = "compare-targets";
  std::string config, markdown, svg_path, csv;
  int trials = 4000, seed = 1, threads = 0;
  FlagParser flags(kCommand,
                   "Attitude precision of the design's alternative_targets (docs/config.md) under its\n"
                   "image noise only, at its first nominal attitude: per target and estimator the\n"
                   "predicted 1-sigma (first-order budget; for refined the Jacobian covariance) and\n"
                   "the Monte Carlo standard deviation, in deg.");
  flags.AddString("config", &config, "system-design YAML with alternative_targets (required)");
  flags.AddInt("trials", &trials, "Monte Carlo trials per target and estimator");
  flags.AddInt("seed", &seed, "random seed");
  flags.AddInt("threads", &threads, kThreadsHelp);
  flags.AddString("markdown", &markdown, "write a Markdown report here");
  flags.AddString("svg", &svg_path, "write an SVG plot of sigma (deg) against n here");
  flags.AddString("csv", &csv, "write all rows as CSV here (the simulate header)");
  if (Status s = flags.Parse(args); !s.ok()) return Fail(kCommand, s.message(), kExitUsage);
  if (flags.help_requested()) return flags.PrintHelp();
  if (config.empty()) return Fail(kCommand, "--config is required", kExitUsage);
  std::vector<NamedFile> outputs;
  if (!markdown.empty()) outputs.push_back({"--markdown", markdown});
  if (!svg_path.empty()) outputs.push_back({"--svg", svg_path});
  if (!csv.empty()) outputs.push_back({"--csv", csv});
  if (Status s = CheckOutputFiles({{"--config", config}}, outputs); !s.ok()) return Fail(kCommand, s.message(), kExitFailure);
  SimulateOptions options;
  options.trials = trials;
  options.seed = static_cast<uint64_t>(seed);
  StatusOr<int> resolved = ResolveThreads(threads);
  if (!resolved.ok()) return Fail(kCommand, resolved.status().message(), kExitUsage);
  options.run.threads = *resolved;
  if (Status s = options.Validate(); !s.ok()) return Fail(kCommand, s.message(), kExitUsage);
  StatusOr<SystemDesign> design = LoadSystemDesign(config);
  if (!design.ok()) return Fail(kCommand, design.status().message(), kExitFailure);
  StatusOr<TargetComparison> comparison = CompareTargets(*design, options, TerminalProgress(kCommand, "targets"));
  if (!comparison.ok()) return Fail(kCommand, config + ": " + comparison.status().message(), kExitFailure);

  const std::string plot = svg_path.substr(svg_path.find_last_of('/') + 1);
  const std::string md = TargetComparisonMarkdown(
      *comparison, config,
      "p4pcal compare-targets --config " + config + " --trials " + std::to_string(trials) +
          " --markdown <this file> --svg <plot>",
      plot);
  std::vector<std::pair<std::string, std::string>> files;
  if (!markdown.empty()) files.emplace_back(markdown, md);
  if (!svg_path.empty()) files.emplace_back(svg_path, TargetComparisonSvg(*comparison, config));
  if (!csv.empty()) files.emplace_back(csv, SimulationCsv(comparison->Rows(), options.noise_model));
  if (Status s = WriteFilesAtomically(files); !s.ok()) return Fail(kCommand, s.message(), kExitFailure);
  if (markdown.empty()) std::fputs(md.c_str(), stdout);
  for (const auto& [path, contents] : files) std::fprintf(stderr, "p4pcal compare-targets: wrote %s\n", path.c_str());
  return kExitOk;
}

}  // namespace p4pcal::cli
