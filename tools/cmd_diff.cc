// SPDX-License-Identifier: Apache-2.0
// p4pcal diff: are two calibrations of one camera the same? Their projection difference across
// the image with the best-fitting motion between the camera frames taken out, in px and, with
// both covariances, in units of its own uncertainty (analysis/projection_diff.h).
#include <cstdio>
#include <filesystem>
#include <string>
#include <utility>
#include <vector>

#include "commands.h"
#include "p4pcal/analysis/projection_diff.h"
#include "p4pcal/analysis/rig_diff.h"
#include "p4pcal/base/camera.h"
#include "p4pcal/base/io.h"
#include "p4pcal/formats/camera_file.h"
#include "p4pcal/formats/projection_diff_report.h"
#include "p4pcal/formats/rig_diff_report.h"
#include "p4pcal/formats/rig_file.h"

namespace p4pcal::cli {

namespace {

constexpr const char* kCommand = "diff";

struct DiffFlags {
  std::string csv, svg, poses_csv, grid = "32x24";
  double range_mm = 0, max_sigmas = 3;
  bool quiet = false;
  std::vector<std::string> files;
};

Status ParseGrid(const std::string& text, ProjectionDiffOptions* options) {
  const size_t x = text.find('x');
  try {
    size_t used = 0;
    if (x != std::string::npos) {
      options->cols = std::stoi(text.substr(0, x), &used);
      const bool cols_ok = used == x;
      options->rows = std::stoi(text.substr(x + 1), &used);
      if (cols_ok && used == text.size() - x - 1) return Status::Ok();
    }
  } catch (const std::exception&) {
  }
  return Status::Error("--grid: expected COLSxROWS, got '" + text + "'");
}

// The camera and, when its file carries one, its covariance.
StatusOr<CameraFile> Load(const std::string& path) { return LoadCameraFileWithCalibration(path); }

void AddFlags(FlagParser* flags, DiffFlags* f) {
  flags->AddDouble("range", &f->range_mm, "also compare at this range from the camera, mm (0: at infinity only)");
  flags->AddString("grid", &f->grid, "cells across and down the image, COLSxROWS", "COLSxROWS");
  flags->AddDouble("max-sigmas", &f->max_sigmas, "consistent when 95 % of the cells differ by at most this many sigma", "SIGMAS");
  flags->AddString("csv", &f->csv, "write one row per map and cell here (px, sigma)");
  flags->AddString("svg", &f->svg, "write the maps (px, and sigma with covariances) here");
  flags->AddString("poses-csv", &f->poses_csv,
                   "two rig files: write one row per camera here, its pose change (deg, mm), z-scores, Mahalanobis "
                   "distance and p-value");
  flags->AddBool("quiet", &f->quiet, "no summary on stdout");
}

// Two rig files: each camera both have, its projection difference (FILE:NAME, its joint block as
// its covariance) and its pose change (rig_diff.h); exit 3 when any differs beyond the uncertainty.
int DiffRigs(const DiffFlags& f, const ProjectionDiffOptions& options, const RigCalibration& a, const RigCalibration& b) {
  bool differ = false;
  std::vector<std::pair<std::string, ProjectionDiff>> diffs;
  std::vector<std::pair<int, int>> sizes;
  for (const std::string& name : a.names) {
    if (b.CameraIndex(name) < 0) continue;
    StatusOr<CameraFile> ca = Load(f.files[0] + ":" + name), cb = Load(f.files[1] + ":" + name);
    if (!ca.ok()) return Fail(kCommand, ca.status().message(), kExitFailure);
    if (!cb.ok()) return Fail(kCommand, cb.status().message(), kExitFailure);
    const Eigen::MatrixXd va = ca->calibration->ParameterCovariance(), vb = cb->calibration->ParameterCovariance();
    StatusOr<ProjectionDiff> diff = DiffProjections(ca->camera, &va, cb->camera, &vb, options);
    if (!diff.ok()) return Fail(kCommand, "camera " + name + ": " + diff.status().message(), kExitFailure);
    differ = differ || (diff->with_uncertainty && !diff->consistent);
    if (!f.quiet) std::printf("camera %s: %s\n", name.c_str(), diff->summary.c_str());
    diffs.emplace_back(name, std::move(*diff));
    sizes.emplace_back(cb->camera.width_px, cb->camera.height_px);
  }
  constexpr double kSignificance = 0.01;
  StatusOr<RigPoseDiff> poses = DiffRigPoses(a, b, kSignificance);
  if (!poses.ok()) return Fail(kCommand, poses.status().message(), kExitFailure);
  std::vector<std::pair<std::string, std::string>> files;
  if (!f.csv.empty()) files.emplace_back(f.csv, RigProjectionDiffCsv(diffs));
  if (!f.poses_csv.empty()) files.emplace_back(f.poses_csv, RigPoseDiffCsv(*poses, kSignificance));
  if (!f.svg.empty()) {
    files.emplace_back(f.svg, RigProjectionDiffSvg(diffs, sizes, std::filesystem::path(f.files[0]).filename().string(),
                                                   std::filesystem::path(f.files[1]).filename().string()));
  }
  if (Status s = WriteFilesAtomically(files); !s.ok()) return Fail(kCommand, s.message(), kExitFailure);
  for (const CameraPoseChange& c : poses->cameras) {
    if (!f.quiet) std::printf("%s\n", c.summary.c_str());
  }
  return differ || poses->moved ? kExitRequirementNotMet : kExitOk;
}

// --range, --grid and --max-sigmas; the error names the flag.
Status OptionsOf(const DiffFlags& f, ProjectionDiffOptions* options) {
  options->range_mm = f.range_mm;
  options->max_sigmas = f.max_sigmas;
  if (Status s = ParseGrid(f.grid, options); !s.ok()) return s;
  return FlagError(options->Validate(), {{"range_mm", "--range"}, {"grid", "--grid"}, {"max_sigmas", "--max-sigmas"}},
                   "--range, --grid or --max-sigmas");
}

}  // namespace

int RunDiff(const std::vector<std::string>& args) {
  DiffFlags f;
  FlagParser flags(kCommand,
                   "p4pcal diff A.yaml B.yaml: are two calibrations of one camera the same (after a lens\n"
                   "was touched, between two runs, between two tools)? For each cell of a grid over the\n"
                   "image, the point A sees there is moved into B's frame by the best-fitting rotation (at\n"
                   "infinity) or rotation and translation (at --range) and projected by B; the difference is\n"
                   "B's pixel minus A's. With the files' covariances (p4pcal calibrate writes them; with one\n"
                   "file's only, that one's alone, said) it is also given in units of its own standard\n"
                   "deviation, and the calibrations are consistent when 95 % of the image is within\n"
                   "--max-sigmas. Reads p4pcal's, OpenCV's (cv::FileStorage), ROS, Kalibr, Basalt and mrcal\n"
                   "(.cameramodel) camera files, of any model. Two rig files (calibrate --camera): each camera's\n"
                   "projection difference, and each camera's pose change from the reference against both rigs'\n"
                   "uncertainty (a z-score per component, the Mahalanobis distance and its p-value).\n"
                   "Exit status: 0 consistent (or no covariance to judge by: the summary says so); 1 bad\n"
                   "input; 2 bad flags; 3 the calibrations differ beyond their uncertainty.");
  AddFlags(&flags, &f);
  if (Status s = flags.Parse(args, &f.files); !s.ok()) return Fail(kCommand, s.message(), kExitUsage);
  if (flags.help_requested()) return flags.PrintHelp();
  if (f.files.size() != 2) return Fail(kCommand, "expected two camera files, A and B (see p4pcal diff --help)", kExitUsage);
  ProjectionDiffOptions options;
  if (Status s = OptionsOf(f, &options); !s.ok()) return Fail(kCommand, s.message(), kExitUsage);
  std::vector<NamedFile> outputs;
  for (const NamedFile& o : std::vector<NamedFile>{{"--csv", f.csv}, {"--svg", f.svg}, {"--poses-csv", f.poses_csv}}) {
    if (!o.path.empty()) outputs.push_back(o);
  }
  if (Status s = CheckOutputFiles({{"A", f.files[0]}, {"B", f.files[1]}}, outputs); !s.ok()) return Fail(kCommand, s.message(), kExitFailure);
  if (StatusOr<RigCalibration> ra = LoadRigFile(f.files[0]), rb = LoadRigFile(f.files[1]); ra.ok() || rb.ok()) {
    if (ra.ok() && rb.ok()) return DiffRigs(f, options, *ra, *rb);
    return Fail(kCommand, f.files[ra.ok() ? 0 : 1] + " is a rig file, " + f.files[ra.ok() ? 1 : 0] +
                              " is not: give two rig files, or one camera of the rig as RIG.yaml:NAME", kExitFailure);
  }
  if (!f.poses_csv.empty()) return Fail(kCommand, "--poses-csv: goes with two rig files", kExitUsage);
  StatusOr<CameraFile> a = Load(f.files[0]), b = Load(f.files[1]);
  if (!a.ok() || !b.ok()) return Fail(kCommand, (a.ok() ? b : a).status().message(), kExitFailure);
  const Eigen::MatrixXd ca = a->calibration ? a->calibration->ParameterCovariance() : Eigen::MatrixXd();
  const Eigen::MatrixXd cb = b->calibration ? b->calibration->ParameterCovariance() : Eigen::MatrixXd();
  StatusOr<ProjectionDiff> diff = DiffProjections(a->camera, a->calibration ? &ca : nullptr, b->camera,
                                                  b->calibration ? &cb : nullptr, options);
  if (!diff.ok()) return Fail(kCommand, f.files[0] + " against " + f.files[1] + ": " + diff.status().message(), kExitFailure);
  const std::string a_name = std::filesystem::path(f.files[0]).filename().string();
  const std::string b_name = std::filesystem::path(f.files[1]).filename().string();
  std::vector<std::pair<std::string, std::string>> files;
  if (!f.csv.empty()) files.emplace_back(f.csv, ProjectionDiffCsv(*diff));
  if (!f.svg.empty()) files.emplace_back(f.svg, ProjectionDiffSvg(*diff, a->camera.width_px, a->camera.height_px, a_name, b_name));
  if (Status s = WriteFilesAtomically(files); !s.ok()) return Fail(kCommand, s.message(), kExitFailure);
  std::string summary = diff->summary;
  for (const auto& [letter, name] : {std::pair<std::string, std::string>{"A", a_name}, {"B", b_name}}) {
    const std::string key = "no covariance in " + letter;
    if (const size_t at = summary.find(key); at != std::string::npos) summary.replace(at, key.size(), "no covariance in " + name);
  }
  if (!f.quiet) std::printf("%s (A %s, B %s)\n", summary.c_str(), a_name.c_str(), b_name.c_str());
  return diff->with_uncertainty && !diff->consistent ? kExitRequirementNotMet : kExitOk;
}

}  // namespace p4pcal::cli
