// SPDX-License-Identifier: Apache-2.0
#include "calibrate_rig.h"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <cstdio>
#include <map>
#include <set>
#include <string>
#include <utility>
#include <vector>

#include "terminal.h"
#include "p4pcal/analysis/rig_verdict.h"
#include "p4pcal/base/attitude.h"
#include "p4pcal/base/io.h"
#include "p4pcal/calibration/rig.h"
#include "p4pcal/formats/calibration_views.h"
#include "p4pcal/formats/camera_file.h"
#include "p4pcal/formats/rig_file.h"
#include "p4pcal/formats/rig_report.h"
#include "p4pcal/formats/rig_views.h"
#include "p4pcal/formats/target_spec.h"
#include "p4pcal/vision/image_pose.h"

namespace p4pcal::cli {
namespace {


StatusOr<std::vector<RigCameraGlob>> ParseCameras(const std::vector<std::string>& specs) {
  std::vector<RigCameraGlob> out;
  for (const std::string& spec : specs) {
    StatusOr<RigCameraGlob> c = ParseRigCameraGlob(spec);
    if (!c.ok()) return c.status().WithContext("--camera");
    out.push_back(*c);
  }
  if (out.size() < 2) return Status::Error("--camera: a rig needs two or more, got " + std::to_string(out.size()));
  return out;
}

// A NAME=VALUE,... list's items: the camera each names (its index in `names`; -1 for an item without
// NAME=, meant for every camera) and its value. An unknown NAME is an error naming `flag`.
struct NamedItem {
  int camera;
  std::string item, value;
};
StatusOr<std::vector<NamedItem>> NamedItems(const std::string& flag, const std::string& text, const std::vector<std::string>& names) {
  std::vector<NamedItem> out;
  for (const std::string& item : CommaItems(text)) {
    const size_t eq = item.find('=');
    if (eq == std::string::npos) {
      out.push_back({-1, item, item});
      continue;
    }
    const auto at = std::find(names.begin(), names.end(), item.substr(0, eq));
    if (at == names.end()) return Status::Error(flag + " " + item + ": no --camera is named '" + item.substr(0, eq) + "'");
    out.push_back({static_cast<int>(at - names.begin()), item, item.substr(eq + 1)});
  }
  return out;
}

// --image-size with a rig: WxH for every camera, or NAME=WxH,NAME=WxH; in the cameras' order.
StatusOr<std::vector<std::pair<int, int>>> ImageSizes(const std::string& text, const std::vector<RigCameraGlob>& cameras) {
  std::vector<std::string> names;
  for (const RigCameraGlob& c : cameras) names.push_back(c.name);
  StatusOr<std::vector<NamedItem>> items = NamedItems("--image-size", text, names);
  if (!items.ok()) return items.status();
  std::vector<std::pair<int, int>> sizes(cameras.size(), {0, 0});
  for (const NamedItem& item : *items) {
    int w = 0, h = 0;
    if (Status s = ParseImageSize(item.value, &w, &h); !s.ok()) return s;
    for (size_t c = 0; c < cameras.size(); ++c) {
      if (item.camera < 0 || item.camera == static_cast<int>(c)) sizes[c] = {w, h};
    }
  }
  for (size_t c = 0; c < cameras.size(); ++c) {
    if (sizes[c].first == 0) return Status::Error("--image-size: camera " + cameras[c].name + " has no size (NAME=WIDTHxHEIGHT)");
  }
  return sizes;
}

// Each camera's views and frames: detected in its glob's images, or its glob's images of --corners.
StatusOr<std::vector<RigCamera>> ReadCameras(const std::string& command, const std::vector<RigCameraGlob>& globs,
                                             const CalibrationInputFlags& input, const PlanarTarget& target,
                                             const DetectOptions& detect, const CalibrateOptions& options) {
  if (!input.corners.empty()) {
    if (input.image_size.empty()) return Status::Error("--corners with --camera needs --image-size (WxH or NAME=WxH,...)");
    StatusOr<std::vector<std::pair<int, int>>> sizes = ImageSizes(input.image_size, globs);
    if (!sizes.ok()) return sizes.status();
    return RigCamerasFromCornersFile(globs, input.corners, target, *sizes, options);
  }
  StatusOr<int> threads = ResolveThreads(input.threads);
  if (!threads.ok()) return threads.status();
  return RigCamerasFromImages(globs, target, detect, options, {*threads, TerminalProgress(command, "images")});
}

// --model's NAME=M items into their cameras (the others keep the common model); the names given.
StatusOr<std::set<std::string>> ApplyCameraModels(const std::string& model_flag, std::vector<RigCamera>* cameras) {
  std::vector<std::string> names;
  for (const RigCamera& c : *cameras) names.push_back(c.name);
  StatusOr<std::vector<NamedItem>> items = NamedItems("--model", model_flag, names);
  if (!items.ok()) return items.status();
  std::set<std::string> named;
  for (const NamedItem& item : *items) {
    if (item.camera < 0) continue;  // the common model, already every camera's
    RigCamera& camera = (*cameras)[item.camera];
    if (!named.insert(camera.name).second) return Status::Error("--model: camera " + camera.name + " is given two models");
    if (item.value == "auto") return Status::Error("--model " + item.item + ": auto is not for a rig yet (give the model)");
    StatusOr<CameraModel> m = ParseCameraModel(item.value, &camera.options.splined);
    if (!m.ok()) return m.status().WithContext("--model " + camera.name);
    camera.options.model = *m;
  }
  return named;
}

// --intrinsics-prior NAME=FILE into the cameras: each file's intrinsics, covariance and model (a
// camera whose --model is in `named` must have the file's).
Status ReadPriors(const std::vector<std::string>& specs, const std::set<std::string>& named, std::vector<RigCamera>* cameras) {
  for (const std::string& spec : specs) {
    const size_t eq = spec.find('=');
    const std::string name = eq == std::string::npos ? "" : spec.substr(0, eq), path = eq == std::string::npos ? "" : spec.substr(eq + 1);
    RigCamera* camera = nullptr;
    for (RigCamera& c : *cameras) camera = c.name == name ? &c : camera;
    if (camera == nullptr || path.empty()) {
      return Status::Error("--intrinsics-prior: expected NAME=FILE with NAME a --camera, got '" + spec + "'");
    }
    StatusOr<CameraFile> file = LoadCameraFileWithCalibration(path);
    if (!file.ok()) return file.status().WithContext("--intrinsics-prior " + name);
    if (Status s = SetRigCameraPrior(*file, named.count(name) > 0, camera); !s.ok()) {
      return s.WithContext("--intrinsics-prior " + name + ": " + path);
    }
  }
  return Status::Ok();
}

void PrintRig(const RigCalibration& rig) {
  std::printf("rig of %zu cameras, %zu frames, %d points; RMS reprojection error %.4f px; pixel sigma %.4f px (%s)\n",
              rig.names.size(), rig.frames.size(), rig.n_points, rig.rms_px, rig.sigma_px,
              rig.sigma_estimated ? "estimated" : "given");
  for (size_t c = 0; c < rig.names.size(); ++c) {
    const CameraCalibrationInfo info = rig.CameraInfo(static_cast<int>(c));
    const Eigen::VectorXd sd = info.StdDev();
    const IntrinsicParameters p = rig.intrinsics[c].Parameters();
    std::printf("%s: %s, %d of %zu views, RMS %.4f px\n", rig.names[c].c_str(), info.model.c_str(),
                rig.shared_frames(c, c), rig.cameras[c].views.size(), rig.camera_rms_px[c]);
    for (size_t i = 0; i < info.intrinsics_names.size(); ++i) {
      const int k = IntrinsicParameterIndex(info.intrinsics_names[i]);
      std::printf("  %-4s %16.8g +- %.4g\n", info.intrinsics_names[i].c_str(), p[k], sd(i));
    }
    if (c == 0) continue;
    const Pose& pose = rig.camera_from_reference[c];
    const Eigen::Vector3d rvec = RvecFromRotation(pose.rotation) * 180 / M_PI;
    const Matrix6d cov = rig.PoseCovariance(static_cast<int>(c));
    std::printf("  from %s: rotation vector (deg)", rig.names[0].c_str());
    for (int i = 0; i < 3; ++i) std::printf(" %.5f +- %.2g", rvec(i), std::sqrt(cov(i, i)) * 180 / M_PI);
    std::printf("\n  translation (target units)");
    for (int i = 0; i < 3; ++i) std::printf(" %.4f +- %.2g", pose.translation_mm(i), std::sqrt(cov(3 + i, 3 + i)));
    std::printf("\n  baseline %.4f +- %.2g; frames shared with %s: %d\n", rig.Baseline(static_cast<int>(c)),
                rig.BaselineStdDev(static_cast<int>(c)), rig.names[0].c_str(), rig.shared_frames(0, c));
    if (!rig.RotationAbsorbedByLens(static_cast<int>(c))) continue;
    const Eigen::Vector3d centre = rig.Centre(static_cast<int>(c));
    const Eigen::Matrix3d centre_cov = rig.CentreCovariance(static_cast<int>(c));
    std::printf("  centre in %s (target units)", rig.names[0].c_str());
    for (int i = 0; i < 3; ++i) std::printf(" %.4f +- %.2g", centre(i), std::sqrt(centre_cov(i, i)));
    std::printf("\n  note: %s\n", RigCalibration::kRotationAbsorbedNote);
  }
}

// The verdict block: the headline, each camera's findings that are not ok, the rig's.
void PrintRigVerdict(const RigCalibration& rig, const RigVerdict& verdict) {
  std::printf("verdict: %s\n", Printable(verdict.headline).c_str());
  for (size_t c = 0; c < verdict.cameras.size(); ++c) {
    for (const Finding& f : verdict.cameras[c].findings) {
      if (f.severity == Severity::kOk) continue;
      std::printf("  %-7s %s %s: %s\n          -> %s\n", SeverityName(f.severity), rig.names[c].c_str(), f.name(),
                  Printable(f.summary).c_str(), Printable(f.action).c_str());
    }
  }
  for (const RigFinding& f : verdict.findings) {
    std::printf("  %-7s rig %s: %s\n", SeverityName(f.severity), f.check.c_str(), Printable(f.summary).c_str());
    if (!f.action.empty()) std::printf("          -> %s\n", Printable(f.action).c_str());
  }
}

// --report DIR: the directory and each camera's under it made, every file of the report an output.
Status AddReportOutputs(const std::string& report, const std::vector<RigCameraGlob>& cameras, std::vector<NamedFile>* outputs) {
  if (report.empty()) return Status::Ok();
  std::vector<std::filesystem::path> directories = {report};
  for (const RigCameraGlob& c : cameras) directories.push_back(std::filesystem::path(report) / c.name);
  for (const std::filesystem::path& d : directories) {
    std::error_code ec;
    std::filesystem::create_directories(d, ec);
    if (ec || !std::filesystem::is_directory(d)) {
      return Status::Error(d.string() + ": cannot create the report directory" + (ec ? ": " + ec.message() : std::string()));
    }
  }
  for (const char* name : kRigReportFiles) outputs->push_back({"--report", (std::filesystem::path(report) / name).string()});
  for (const RigCameraGlob& c : cameras) {
    for (const char* name : kCalibrationReportFiles) {
      outputs->push_back({"--report", (std::filesystem::path(report) / c.name / name).string()});
    }
  }
  return Status::Ok();
}

// The other tools' files of the rig that were asked for: --opencv-stereo, --kalibr, --basalt.
struct ExportWriter {
  const char* flag;
  std::string path;
  StatusOr<std::string> (*write)(const RigCalibration&);
};
std::vector<ExportWriter> ExportWriters(const RigFlags& flags, const RigOutputs& outputs) {
  std::vector<ExportWriter> out;
  for (const ExportWriter& e : {ExportWriter{"--opencv-stereo", flags.opencv_stereo, &OpenCvStereoYaml},
                                ExportWriter{"--kalibr", outputs.kalibr, &KalibrRigCamchainYaml},
                                ExportWriter{"--basalt", outputs.basalt, &BasaltRigCalibrationJson}}) {
    if (!e.path.empty()) out.push_back(e);
  }
  return out;
}

// Every file of the run, path and text: the rig file, the exports, the report's.
StatusOr<std::vector<std::pair<std::string, std::string>>> RigFiles(const RigCalibration& rig, const RigVerdict& verdict,
                                                                     const PlanarTarget& target,
                                                                     const std::vector<ExportWriter>& exports,
                                                                     const RigOutputs& outputs) {
  std::vector<std::pair<std::string, std::string>> files = {{outputs.rig, RigYaml(rig, &verdict)}};
  for (const ExportWriter& e : exports) {
    StatusOr<std::string> text = e.write(rig);
    if (!text.ok()) return text.status().WithContext(e.flag);
    files.emplace_back(e.path, *text);
  }
  if (!outputs.report.empty()) {
    for (ReportFile& f : RigReport(rig, target, &verdict)) {
      files.emplace_back((std::filesystem::path(outputs.report) / f.name).string(), std::move(f.contents));
    }
  }
  return files;
}

}  // namespace

void AddRigFlags(FlagParser* flags, RigFlags* f) {
  flags->AddStrings("camera", &f->cameras,
                    "a rig's camera and its images, given twice or more, the reference first: the text * matches is "
                    "the frame (left07.jpg and right07.jpg are frame 07); with --corners the glob matches its image "
                    "names; --output is then the rig file",
                    "NAME=GLOB");
  flags->AddStrings("intrinsics-prior", &f->priors,
                    "with --camera: a camera's intrinsics and their covariance from a camera file (calibrate's "
                    "--output) as a prior, so that the poses' sigmas include the intrinsics' uncertainty; the "
                    "camera's model is the file's",
                    "NAME=FILE");
  flags->AddBool("hold-intrinsics", &f->hold_intrinsics,
                 "with --camera: hold every camera's intrinsics exactly (at its prior, or its own calibration): the "
                 "poses' sigmas are then conditional (labelled so); a prior is the honest form");
  flags->AddString("opencv-stereo", &f->opencv_stereo,
                   "with two --camera: also write cv::stereoCalibrate's file here (M1 D1 M2 D2 R T E F, with "
                   "the extrinsics' covariance)");
}

int CalibrateRigCommand(const std::string& command, const RigFlags& flags, const CalibrationInputFlags& input,
                        const CalibrateOptions& options, const DetectOptions& detect, const VerdictOptions& verdict_options,
                        const RigOutputs& files_to_write, bool quiet) {
  StatusOr<std::vector<RigCameraGlob>> globs = ParseCameras(flags.cameras);
  if (!globs.ok()) return Fail(command, globs.status().message(), kExitUsage);
  if (!input.images.empty() || !input.more_images.empty()) return Fail(command, "--images: give each camera's with --camera", kExitUsage);
  if (!flags.opencv_stereo.empty() && globs->size() != 2) return Fail(command, "--opencv-stereo: needs two --camera", kExitUsage);
  StatusOr<PlanarTarget> target = ParseTargetSpec(input.target_spec);
  if (!target.ok()) return Fail(command, target.status().WithContext("--target").message(), kExitUsage);
  const std::vector<ExportWriter> exports = ExportWriters(flags, files_to_write);
  std::vector<NamedFile> outputs = {{"--output", files_to_write.rig}};
  for (const ExportWriter& e : exports) outputs.push_back({e.flag, e.path});
  if (Status s = AddReportOutputs(files_to_write.report, *globs, &outputs); !s.ok()) return Fail(command, s.message(), kExitFailure);
  if (Status s = CheckOutputFiles({{"--target", input.target_spec}, {"--corners", input.corners}}, outputs); !s.ok()) {
    return Fail(command, s.message(), kExitFailure);
  }
  StatusOr<std::vector<RigCamera>> cameras = ReadCameras(command, *globs, input, *target, detect, options);
  if (!cameras.ok()) return Fail(command, cameras.status().message(), kExitFailure);
  StatusOr<std::set<std::string>> named = ApplyCameraModels(input.model, &*cameras);
  if (!named.ok()) return Fail(command, named.status().message(), kExitUsage);
  for (const ExportWriter& e : exports) {  // no other tool's file holds a splined lens: refused before the work
    for (const RigCamera& c : *cameras) {
      if (!e.path.empty() && c.options.model == CameraModel::kSplined) {
        return Fail(command, std::string(e.flag) + ": camera " + c.name + "'s splined lens has no form in that file (write --output's rig file)", kExitUsage);
      }
    }
  }
  if (Status s = ReadPriors(flags.priors, *named, &*cameras); !s.ok()) return Fail(command, s.message(), kExitFailure);
  RigOptions rig_options;
  rig_options.pixel_sigma_px = options.pixel_sigma_px;
  rig_options.hold_intrinsics = flags.hold_intrinsics;
  StatusOr<RigCalibration> rig = CalibrateRig(*target, *cameras, rig_options);
  if (!rig.ok()) {
    return Fail(command, rig.status().message(),
                rig.status().kind() == StatusKind::kUndetermined ? kExitNotDetermined : kExitFailure);
  }
  StatusOr<RigVerdict> verdict = JudgeRig(*target, *cameras, *rig, verdict_options);
  if (!verdict.ok()) return Fail(command, verdict.status().message(), kExitFailure);
  StatusOr<std::vector<std::pair<std::string, std::string>>> files = RigFiles(*rig, *verdict, *target, exports, files_to_write);
  if (!files.ok()) return Fail(command, files.status().message(), kExitFailure);
  if (Status s = WriteFilesAtomically(*files); !s.ok()) return Fail(command, s.message(), kExitFailure);
  if (!quiet) {
    PrintRig(*rig);
    PrintRigVerdict(*rig, *verdict);
  }
  if (rig->conditional) std::fprintf(stderr, "p4pcal %s: warning: %s\n", command.c_str(), rig->note.c_str());
  const Usability usability = verdict->usability();
  if (usability == Usability::kNotUsableYet || usability == Usability::kRequirementNotMet) {
    return Fail(command, verdict->headline, usability == Usability::kNotUsableYet ? kExitNotUsableYet : kExitRequirementNotMet);
  }
  return kExitOk;
}

}  // namespace p4pcal::cli
