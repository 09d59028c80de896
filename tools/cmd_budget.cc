// SPDX-License-Identifier: Apache-2.0
// p4pcal budget: the seed's first-order error budget (section 3) for a system design.
#include <cstdio>
#include <string>
#include <vector>

#include "commands.h"
#include "p4pcal/analysis/budget.h"
#include "p4pcal/analysis/design.h"
#include "p4pcal/base/io.h"
#include "p4pcal/formats/budget_report.h"
#include "p4pcal/formats/camera_file.h"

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

}  // namespace

int RunBudget(const std::vector<std::string>& args) {
  DesignFlags design_flags;
  std::string csv, output, camera_path;
  bool quiet = false;
  FlagParser flags("budget",
                   "Predicts, before a rig is built, how image noise (px), distortion (%),\n"
                   "principal point error (px), focal length error (%) and target point error\n"
                   "(mm) become errors in azimuth, pitch, roll (deg) and translation (mm), per\n"
                   "estimator and nominal attitude. Without --config: the seed's Tables 1-2.");
  AddDesignFlags(&flags, &design_flags);
  flags.AddString("camera", &camera_path,
                  "camera file from p4pcal calibrate: its standard deviations of cx, cy (px) and fx, fy (%) "
                  "replace the design's principal_point_px and focal_length_percent errors");
  flags.AddString("csv", &csv,
                  "write the budget as CSV here (angles in deg, translations in mm)");
  flags.AddString("output", &output, "write the budget as YAML here");
  flags.AddBool("quiet", &quiet, "do not print the table on stdout");
  if (Status s = flags.Parse(args); !s.ok()) return Fail("budget", s.message(), kExitUsage);
  if (flags.help_requested()) return flags.PrintHelp();
  if (quiet && csv.empty() && output.empty()) {
    return Fail("budget", "--quiet with neither --csv nor --output: nothing would be written", kExitUsage);
  }

  int exit_code = kExitFailure;
  StatusOr<SystemDesign> design = DesignFromFlags(flags, design_flags, &exit_code);
  const std::string& config = design_flags.config;
  if (!design.ok()) return Fail("budget", design.status().message(), exit_code);
  std::string measured;
  if (!camera_path.empty()) {
    StatusOr<std::string> applied = ApplyCalibratedCamera(camera_path, &*design);
    if (!applied.ok()) return Fail("budget", applied.status().message(), kExitFailure);
    measured = *applied;
  }
  std::vector<NamedFile> outputs;
  if (!csv.empty()) outputs.push_back({"--csv", csv});
  if (!output.empty()) outputs.push_back({"--output", output});
  if (Status s = CheckOutputFiles({{"--config", config}, {"--camera", camera_path}}, outputs); !s.ok()) {
    return Fail("budget", s.message(), kExitFailure);
  }

  StatusOr<std::vector<Budget>> computed = ComputeDesignBudgets(*design);
  if (!computed.ok()) return Fail("budget", computed.status().message(), kExitFailure);
  const std::vector<Budget>& budgets = *computed;
  // Files first, all whole or none at all; the table last.
  std::vector<std::pair<std::string, std::string>> files;
  if (!csv.empty()) files.emplace_back(csv, BudgetCsv(budgets));
  if (!output.empty()) files.emplace_back(output, BudgetYaml(budgets));
  if (Status s = WriteFilesAtomically(files); !s.ok()) return Fail("budget", s.message(), kExitFailure);
  if (!quiet) {
    std::printf("p4pcal budget: %s, target %s\n\n",
                config.empty() ? "built-in seed design (Zhu et al. 2018, Tables 1-2)"
                               : config.c_str(),
                design->target.Describe().c_str());
    if (!measured.empty()) std::printf("%s\n\n", measured.c_str());
    std::fputs(BudgetTable(budgets).c_str(), stdout);
  }
  return kExitOk;
}

}  // namespace p4pcal::cli
