// SPDX-License-Identifier: Apache-2.0
// p4pcal budget: the seed's first-order error budget (section 3) for a system design.
#include <cstdio>
#include <optional>
#include <utility>
#include <string>
#include <vector>

#include "commands.h"
#include "p4pcal/analysis/budget.h"
#include "p4pcal/analysis/design.h"
#include "p4pcal/base/io.h"
#include "p4pcal/formats/budget_report.h"
#include "p4pcal/formats/camera_file.h"
#include "p4pcal/formats/rig_budget_report.h"
#include "p4pcal/formats/rig_file.h"

namespace p4pcal::cli {

namespace {

// The principal point and focal length errors of the design from the intrinsics covariance in a
// camera file written by p4pcal calibrate; a sentence saying so.
StatusOr<std::string> ApplyCalibratedCamera(const std::string& camera_path, SystemDesign* design) {
  StatusOr<CameraFile> camera = LoadCameraFileWithCalibration(camera_path);
  if (!camera.ok()) return camera.status();
  if (!camera->calibration) {
    return Status::Error(camera_path + ": intrinsics_covariance: missing (write the file with p4pcal calibrate)");
  }
  if (Status s = ApplyCalibratedCamera(camera->camera, camera->calibration->FullCovariance(), design); !s.ok()) {
    return s.WithContext(camera_path);
  }
  return "principal point error (" + FormatNumber(design->errors.principal_point_px(0), 3) + ", " +
         FormatNumber(design->errors.principal_point_px(1), 3) + ") px and focal length error " +
         FormatNumber(design->errors.focal_length_percent, 3) + " % measured by the calibration in " + camera_path;
}

// The rig's point budget (the design's rig: section, or --rig's rig file).
StatusOr<std::vector<RigPointBudget>> PointBudget(const SystemDesign& design, const std::string& rig_path) {
  StatusOr<RigBudgetInput> in = RigBudgetInputOf(design, rig_path);
  if (!in.ok()) return in.status();
  StatusOr<std::vector<RigPointBudget>> b = ComputeRigBudget(in->rig, in->points_mm, in->image_noise_px);
  if (!b.ok()) return b.status().WithContext("rig");
  return b;
}

}  // namespace

// The tables on stdout: the attitude budgets, then the rig's point budget when there is one.
void PrintBudget(const std::string& config, const SystemDesign& design, const std::string& measured,
                 const std::vector<Budget>& budgets, const std::optional<std::vector<RigPointBudget>>& points) {
  std::printf("p4pcal budget: %s, target %s\n\n",
              config.empty() ? "built-in seed design (Zhu et al. 2018, Tables 1-2)"
                             : config.c_str(),
              design.target.Describe().c_str());
  if (!measured.empty()) std::printf("%s\n\n", measured.c_str());
  std::fputs(BudgetTable(budgets).c_str(), stdout);
  if (points) std::printf("\n%s", RigBudgetTable(*points, design.errors.image_noise_px).c_str());
}

struct BudgetFlags {
  DesignFlags design;
  std::string csv, output, camera, rig, points_csv;
  bool quiet = false;
};

void AddFlags(FlagParser* flags, BudgetFlags* f) {
  AddDesignFlags(flags, &f->design);
  flags->AddString("camera", &f->camera,
                   "camera file from p4pcal calibrate: its standard deviations of cx, cy (px) and fx, fy (%) "
                   "replace the design's principal_point_px and focal_length_percent errors");
  flags->AddString("csv", &f->csv, "write the budget as CSV here (angles in deg, translations in mm)");
  flags->AddString("output", &f->output, "write the budget as YAML here");
  flags->AddString("rig", &f->rig,
                   "rig file from p4pcal calibrate --camera: its cameras, poses and joint covariance replace the "
                   "design's rig: section for the point budget (at the section's points_mm, else the nominal translation)");
  flags->AddString("points-csv", &f->points_csv,
                   "with a rig (the design's rig: section or --rig): write the point budget as CSV here (sigmas in mm "
                   "per source: image noise, intrinsics, poses)");
  flags->AddBool("quiet", &f->quiet, "do not print the table on stdout");
}

int RunBudget(const std::vector<std::string>& args) {
  BudgetFlags f;
  FlagParser flags("budget",
                   "Predicts, before a rig is built, how image noise (px), distortion (%),\n"
                   "principal point error (px), focal length error (%) and target point error\n"
                   "(mm) become errors in azimuth, pitch, roll (deg) and translation (mm), per\n"
                   "estimator and nominal attitude; with a rig (the design's rig: section or --rig),\n"
                   "the 1-sigma (mm) of a point it triangulates at each working point, per source.\n"
                   "Without --config: the seed's Tables 1-2.");
  AddFlags(&flags, &f);
  if (Status s = flags.Parse(args); !s.ok()) return Fail("budget", s.message(), kExitUsage);
  if (flags.help_requested()) return flags.PrintHelp();
  const std::string &csv = f.csv, &output = f.output, &camera_path = f.camera, &rig_path = f.rig, &points_csv = f.points_csv;
  if (f.quiet && csv.empty() && output.empty() && points_csv.empty()) {
    return Fail("budget", "--quiet with none of --csv, --output and --points-csv: nothing would be written", kExitUsage);
  }

  int exit_code = kExitFailure;
  StatusOr<SystemDesign> design = DesignFromFlags(flags, f.design, &exit_code);
  const std::string& config = f.design.config;
  if (!design.ok()) return Fail("budget", design.status().message(), exit_code);
  std::string measured;
  if (!camera_path.empty()) {
    StatusOr<std::string> applied = ApplyCalibratedCamera(camera_path, &*design);
    if (!applied.ok()) return Fail("budget", applied.status().message(), kExitFailure);
    measured = *applied;
  }
  std::vector<NamedFile> outputs;
  for (const NamedFile& o : std::vector<NamedFile>{{"--csv", csv}, {"--output", output}, {"--points-csv", points_csv}}) {
    if (!o.path.empty()) outputs.push_back(o);
  }
  if (Status s = CheckOutputFiles({{"--config", config}, {"--camera", camera_path}, {"--rig", rig_path}}, outputs); !s.ok()) {
    return Fail("budget", s.message(), kExitFailure);
  }

  StatusOr<std::vector<Budget>> computed = ComputeDesignBudgets(*design);
  if (!computed.ok()) return Fail("budget", computed.status().message(), kExitFailure);
  const std::vector<Budget>& budgets = *computed;
  std::optional<std::vector<RigPointBudget>> points;
  if (design->rig || !rig_path.empty()) {
    StatusOr<std::vector<RigPointBudget>> b = PointBudget(*design, rig_path);
    if (!b.ok()) return Fail("budget", b.status().message(), kExitFailure);
    points = std::move(*b);
  } else if (!points_csv.empty()) {
    return Fail("budget", "--points-csv: the design has no rig: section and no --rig was given", kExitUsage);
  }
  // Files first, all whole or none at all; the table last.
  std::vector<std::pair<std::string, std::string>> files;
  if (!points_csv.empty()) files.emplace_back(points_csv, RigBudgetCsv(*points));
  if (!csv.empty()) files.emplace_back(csv, BudgetCsv(budgets));
  if (!output.empty()) files.emplace_back(output, BudgetYaml(budgets));
  if (Status s = WriteFilesAtomically(files); !s.ok()) return Fail("budget", s.message(), kExitFailure);
  if (!f.quiet) PrintBudget(config, *design, measured, budgets, points);
  return kExitOk;
}

}  // namespace p4pcal::cli
