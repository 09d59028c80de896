// SPDX-License-Identifier: Apache-2.0
// p4pcal design: the cheapest rig design that meets a required attitude (and translation) precision.
#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include "commands.h"
#include "p4pcal/analysis/design_search.h"
#include "p4pcal/analysis/simulate.h"
#include "p4pcal/base/attitude.h"
#include "p4pcal/base/io.h"
#include "p4pcal/formats/design_file.h"

namespace p4pcal::cli {

namespace {

std::string Quantity(int q, double value) {
  return FormatNumber(q < 3 ? DegFromRad(value) : value, 4) + (q < 3 ? " deg" : " mm");
}

void PrintResult(const DesignSearchOptions& options, const DesignSearchResult& r) {
  std::printf("%s\n", r.met ? "cheapest design meeting the requirement (the budget, confirmed by Monte Carlo):"
                            : r.meeting_budget > 0 ? "the cheapest designs meeting the budget were refuted by Monte Carlo; the cheapest:"
                                                   : "no design of the grid meets the requirement; the closest:");
  std::printf("  %s (%s %s), target %s\n\n", DesignValuesText(options.vary, r.chosen.values).c_str(),
              options.cost.Name().c_str(), FormatNumber(r.chosen.cost, 6).c_str(), r.design.target.Describe().c_str());
  const bool mc = !r.monte_carlo.empty() || r.monte_carlo_worst_point_rms_mm > 0;
  std::printf("%-8s %14s %14s %14s %9s\n", "quantity", "required", "budget", mc ? "monte_carlo" : "", "margin");
  for (int q = 0; q < 6; ++q) {
    if (!std::isfinite(options.requirement.max_sigma(q))) continue;
    std::printf("%-8s %14s %14s %14s %8.1f%%\n", PoseQuantityName(q), Quantity(q, options.requirement.max_sigma(q)).c_str(),
                Quantity(q, r.chosen.worst_predicted(q)).c_str(), mc ? Quantity(q, r.monte_carlo_worst_rms(q)).c_str() : "",
                100.0 * (1.0 - r.chosen.ratio(q)));
  }
  if (options.required_point_sigma_mm > 0) {
    std::printf("%-8s %14s %14s %14s %8.1f%%\n", "point", (FormatNumber(options.required_point_sigma_mm, 4) + " mm").c_str(),
                (FormatNumber(r.chosen.worst_point_sigma_mm, 4) + " mm").c_str(),
                mc ? (FormatNumber(r.monte_carlo_worst_point_rms_mm, 4) + " mm").c_str() : "", 100.0 * (1.0 - r.chosen.point_ratio));
    std::printf("(point: the largest 1-sigma of a triangulated working point's axis, at %s)\n", r.chosen.point_where.c_str());
  }
  if (!options.requirement.empty()) {
    std::printf("(the largest 1-sigma over the %zu nominal attitudes and the design's estimators; margin: 1 - budget / "
                "required)\n",
                r.design.attitudes.size());
  }
  if (!r.met && r.meeting_budget == 0 && r.chosen.point_ratio >= r.chosen.ratio.maxCoeff()) {
    std::printf("binding: the point sigma %s mm > %s mm at %s\n", FormatNumber(r.chosen.worst_point_sigma_mm, 4).c_str(),
                FormatNumber(options.required_point_sigma_mm, 4).c_str(), r.chosen.point_where.c_str());
  } else if (!r.met && r.meeting_budget == 0) {
    const int q = r.chosen.binding_quantity;
    std::printf("binding: %s %s > %s at %s\n", PoseQuantityName(q), Quantity(q, r.chosen.worst_predicted(q)).c_str(),
                Quantity(q, options.requirement.max_sigma(q)).c_str(), r.chosen.binding_where.c_str());
  }
  std::printf("%lld designs evaluated, %d meet the requirement by the budget", r.evaluated, r.meeting_budget);
  if (!r.refuted.empty()) std::printf(", %zu refuted by Monte Carlo", r.refuted.size());
  if (r.invalid > 0) std::printf("; %lld refused by the design file (first: %s)", r.invalid, r.first_invalid.c_str());
  std::printf("\n");
  if (mc) {
    std::printf("Monte Carlo: %d trials %s, all sources together; a requirement is met when the RMS error is within it "
                "(+3 standard errors of the RMS)\n",
                options.trials, options.requirement.empty() ? "of the rig's measurement" : "per attitude and estimator");
  }
}

struct DesignArgs {
  DesignFlags design;
  std::string required, vary, cost, output, noise_model = "gaussian";
  double required_point_sigma_mm = 0;
  int trials = 10000, seed = 1, threads = 0;
};

void AddFlags(FlagParser* flags, DesignArgs* a) {
  AddDesignFlags(flags, &a->design);
  flags->AddString("required-sigma", &a->required,
                   "AZ,PITCH,ROLL (deg) or AZ,PITCH,ROLL,TX,TY,TZ (deg, mm): the largest acceptable 1-sigma of each",
                   "AZ,PITCH,ROLL[,TX,TY,TZ]");
  flags->AddDouble("required-point-sigma-mm", &a->required_point_sigma_mm,
                   "with the design's rig: section: the largest acceptable 1-sigma (mm) of a triangulated point, every "
                   "axis of every working point, all sources (image noise, the calibration's intrinsics and poses)",
                   "MM");
  flags->AddString("vary", &a->vary,
                   "KEY=MIN:MAX[:STEP],... the design file's keys that may vary (e.g. target.side_mm=100:1000:10, "
                   "target.cols=3:12:1, nominal.translation_mm[2]=1000:3000:250); mm, px or counts as the key's own; without "
                   "STEP, 100 equal intervals (every integer for target.cols, target.rows, camera.resolution_px)");
  flags->AddString("cost", &a->cost,
                   "what to minimise: target_extent_mm (the target points' largest extent, default), "
                   "target_points, or a varied KEY (with --required-point-sigma-mm alone: the first --vary key)", "NAME");
  flags->AddString("output", &a->output, "write the design found as YAML here (the closest one when none meets)");
  flags->AddInt("trials", &a->trials, "Monte Carlo trials per attitude and estimator confirming the design");
  flags->AddInt("seed", &a->seed, "random seed of the Monte Carlo");
  flags->AddInt("threads", &a->threads, std::string(kThreadsHelp) + ", for the Monte Carlo");
  flags->AddChoice("noise-model", &a->noise_model, EnumNames(NoiseModelName, NoiseModel::kRandomSign), "gaussian, uniform or random_sign, as simulate's");
}

Status ParseOptions(const DesignArgs& a, DesignSearchOptions* options) {
  const std::string& required = a.required;
  const std::string& vary = a.vary;
  if (required.empty() && a.required_point_sigma_mm == 0) {
    return Status::Error("--required-sigma (AZ,PITCH,ROLL[,TX,TY,TZ]) or --required-point-sigma-mm: give one or both");
  }
  if (!required.empty()) {
    StatusOr<PoseRequirement> requirement = PoseRequirement::Parse(required);
    if (!requirement.ok()) return requirement.status().WithContext("--required-sigma");
    options->requirement = *requirement;
  }
  if (!(a.required_point_sigma_mm >= 0)) return Status::Error("--required-point-sigma-mm: expected a positive number of mm");
  options->required_point_sigma_mm = a.required_point_sigma_mm;
  if (vary.empty()) return Status::Error("--vary: missing (KEY=MIN:MAX[:STEP],...)");
  StatusOr<std::vector<DesignVariable>> variables = DesignVariable::ParseList(vary);
  if (!variables.ok()) return variables.status().WithContext("--vary");
  options->vary = *variables;
  // A rig's point requirement alone: the first varied key is the cost (the smallest baseline).
  const bool points_only = options->requirement.empty();
  StatusOr<DesignCostSpec> cost_spec = DesignCostSpec::Parse(a.cost.empty() && points_only ? options->vary[0].key : a.cost, options->vary);
  if (!cost_spec.ok()) return cost_spec.status().WithContext("--cost");
  options->cost = *cost_spec;
  StatusOr<NoiseModel> model = ParseNoiseModel(a.noise_model);
  if (!model.ok()) return model.status().WithContext("--noise-model");
  options->noise_model = *model;
  options->trials = a.trials;
  options->seed = static_cast<uint64_t>(a.seed);
  StatusOr<int> threads = ResolveThreads(a.threads);
  if (!threads.ok()) return threads.status();
  options->run.threads = *threads;
  return options->Validate();
}

// "; --required-sigma ... --required-point-sigma-mm ...", the requirements given.
std::string RequirementText(const std::string& required, const DesignSearchOptions& options) {
  std::string text = required.empty() ? "" : "; --required-sigma " + required;
  if (options.required_point_sigma_mm > 0) text += "; --required-point-sigma-mm " + FormatNumber(options.required_point_sigma_mm, 6);
  return text;
}

// Writes the design found: the base text with the chosen values, under a comment saying so.
Status WriteDesign(const std::string& path, const std::string& text, const std::string& source,
                   const std::vector<std::string>& keys, const std::string& required, const DesignSearchOptions& options,
                   const DesignSearchResult& result) {
  StatusOr<std::string> found = SetDesignValues(text, source, keys, result.chosen.values);
  if (!found.ok()) return found.status();
  const std::string header = "# p4pcal design from " + source + ": " + DesignValuesText(options.vary, result.chosen.values) +
                             RequirementText(required, options) +
                             (result.met ? " met (budget and Monte Carlo)\n" : " NOT met: the closest design\n");
  return WriteFileAtomically(path, header + *found);
}

}  // namespace

int RunDesign(const std::vector<std::string>& args) {
  DesignArgs a;
  FlagParser flags("design",
                   "The cheapest rig design that meets a required precision: every combination of the\n"
                   "--vary keys' values is built from the base design (--config), its first-order budget\n"
                   "computed at every nominal attitude for every estimator, and the cheapest whose every\n"
                   "1-sigma meets --required-sigma is confirmed by Monte Carlo before it is printed (and\n"
                   "written with --output, a design that budget and simulate read). When nothing meets the\n"
                   "requirement, the closest design and the requirement that binds (exit 3).\n"
                   "Without --config: the seed's Tables 1-2. docs/design.md explains the search.");
  AddFlags(&flags, &a);
  if (Status s = flags.Parse(args); !s.ok()) return Fail("design", s.message(), kExitUsage);
  if (flags.help_requested()) return flags.PrintHelp();
  DesignSearchOptions options;
  if (Status s = ParseOptions(a, &options); !s.ok()) return Fail("design", s.message(), kExitUsage);
  const std::string& config = a.design.config;
  const std::vector<NamedFile> outputs =
      a.output.empty() ? std::vector<NamedFile>{} : std::vector<NamedFile>{{"--output", a.output}};
  if (Status s = CheckOutputFiles({{"--config", config}}, outputs); !s.ok()) return Fail("design", s.message(), kExitFailure);
  int exit_code = kExitFailure;
  StatusOr<SystemDesign> base = DesignFromFlags(flags, a.design, &exit_code);
  if (!base.ok()) return Fail("design", base.status().message(), exit_code);
  StatusOr<std::string> text = config.empty() ? StatusOr<std::string>(SeedDesignYaml()) : ReadFile(config);
  if (!text.ok()) return Fail("design", text.status().message(), kExitFailure);
  std::vector<std::string> keys;
  for (const DesignVariable& v : options.vary) keys.push_back(v.key);
  const std::string source = config.empty() ? "built-in seed design" : config;
  const DesignBuilder from_text = DesignTextBuilder(*text, source, keys);
  // --estimators and --visibility hold for every design of the search.
  const DesignBuilder build = [&](const std::vector<double>& values) -> StatusOr<SystemDesign> {
    StatusOr<SystemDesign> design = from_text(values);
    if (!design.ok()) return design;
    if (flags.WasSet("estimators")) design->estimators = base->estimators;
    if (flags.WasSet("visibility")) {
      if (Status s = base->visibility.Validate(design->target); !s.ok()) return s.WithContext("--visibility");
      design->visibility = base->visibility;
    }
    return design;
  };
  options.run.progress = TerminalProgress("design", "designs");
  StatusOr<DesignSearchResult> result = SearchDesigns(build, options);
  if (!result.ok()) return Fail("design", result.status().message(), kExitFailure);
  if (!a.output.empty()) {
    if (Status s = WriteDesign(a.output, *text, source, keys, a.required, options, *result); !s.ok()) {
      return Fail("design", s.message(), kExitFailure);
    }
  }
  std::printf("p4pcal design: %s, requirement%s, cost %s\n\n", source.c_str(), RequirementText(a.required, options).substr(1).c_str(),
              options.cost.Name().c_str());
  PrintResult(options, *result);
  return result->met ? kExitOk : kExitRequirementNotMet;
}

}  // namespace p4pcal::cli
