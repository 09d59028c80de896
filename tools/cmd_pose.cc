// SPDX-License-Identifier: Apache-2.0
// p4pcal pose: per image of a target, the seed's attitude, the translation and their
// uncertainty.
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include <unistd.h>

#include "commands.h"
#include "option_flags.h"
#include "overlay.h"
#include "p4pcal/base/attitude.h"
#include "p4pcal/base/io.h"
#include "p4pcal/base/target.h"
#include "p4pcal/estimators/estimator_names.h"
#include "p4pcal/estimators/pose_requirement.h"
#include "p4pcal/formats/camera_file.h"
#include "p4pcal/formats/corners_file.h"
#include "p4pcal/formats/pose_report.h"
#include "p4pcal/formats/target_spec.h"
#include "p4pcal/vision/detect.h"
#include "p4pcal/vision/image_pose.h"

namespace p4pcal::cli {
namespace {

// The flags' values, as given.
struct PoseFlags {
  std::string camera_path, target_spec, images, corners, csv, output, overlays, intrinsics_covariance = "on", shard;
  int threads = 0;
  double gain = 50;
  bool quiet = false;
  std::string required_sigma;
  ImagePoseOptions options;  // ImagePoseOptionFields' flags bind to it, and DetectOptionFields' to its `detect`
  OptionFlags<ImagePoseOptions> option_text;
  OptionFlags<DetectOptions> detect_text;
  std::vector<std::string> more_images;
};

// The estimation options from the flags; a usage error names the flag.
Status OptionsFromFlags(const PoseFlags& f, ImagePoseOptions* options) {
  StatusOr<int> threads = ResolveThreads(f.threads);
  if (!threads.ok()) return threads.status();
  *options = f.options;
  if (Status s = ApplyOptionFlags(f.option_text, options); !s.ok()) return s;
  if (Status s = ApplyOptionFlags(f.detect_text, &options->detect); !s.ok()) return s;
  options->run.threads = *threads;
  if (f.intrinsics_covariance != "on" && f.intrinsics_covariance != "off") {
    return Status::Error("--intrinsics-covariance: expected on or off, got '" + f.intrinsics_covariance + "'");
  }
  return options->Validate();
}

// Failed images on stderr, overlays of the others; the number that succeeded.
int ReportImages(const std::vector<ImagePose>& poses, const PoseFlags& f) {
  int succeeded = 0;
  std::vector<std::string> images;
  for (const ImagePose& p : poses) images.push_back(p.image);
  const std::vector<std::string> overlays = f.overlays.empty() ? images : OverlayPaths(images, f.overlays);
  for (size_t i = 0; i < poses.size(); ++i) {
    const ImagePose& p = poses[i];
    if (!p.ok()) {
      std::fprintf(stderr, "p4pcal pose: %s: %s: %s\n", Printable(p.image).c_str(), p.StatusName(), Printable(p.message).c_str());
      continue;
    }
    ++succeeded;
    if (!f.overlays.empty()) {
      const Overlay overlay{p.image, p.detection.ids, p.points_px, p.reprojected, f.gain,
                            "rms " + FormatNumber(p.rms_px, 3) + " px, residuals x" + FormatNumber(f.gain)};
      if (Status s = SaveOverlay(overlay, overlays[i]); !s.ok()) std::fprintf(stderr, "p4pcal pose: %s\n", Printable(s.message()).c_str());
    }
  }
  return succeeded;
}

// One row per image: the attitude and translation with their 1-sigma, the RMS, and (with a
// requirement) whether it is met; a failed image's row carries its reason. Then the summary.
void PrintTable(const std::vector<ImagePose>& poses, int succeeded, const PoseRequirement* requirement) {
  std::vector<std::string> names;
  for (const ImagePose& p : poses) names.push_back(Printable(std::filesystem::path(p.image).filename().string()));
  const int width = ColumnWidth(names, 24);
  std::printf("%-*s %-9s %9s %9s %9s %10s %10s %10s %13s %11s %10s %8s %8s %8s %7s%s\n", width, "image", "status", "azimuth",
              "pitch", "roll", "tx", "ty", "tz", "sigma_azimuth", "sigma_pitch", "sigma_roll", "sigma_tx", "sigma_ty",
              "sigma_tz", "rms_px", requirement != nullptr ? "  meets" : "");
  int met = 0;
  for (size_t i = 0; i < poses.size(); ++i) {
    const ImagePose& p = poses[i];
    const std::string& name = names[i];
    const std::string unmet = requirement != nullptr ? UnmetRequirement(p, *requirement) : "";
    met += requirement != nullptr && unmet.empty();
    if (!p.ok()) {
      std::printf("%-*s %-9s %s%s\n", width, name.c_str(), p.StatusName(), Printable(p.message).c_str(), requirement != nullptr ? "  (meets: no)" : "");
      continue;
    }
    const Attitude& a = p.estimate.attitude;
    const Eigen::Vector3d& t = p.estimate.camera_from_target.translation_mm;
    std::printf("%-*s %-9s %9.4f %9.4f %9.4f %10.3f %10.3f %10.3f ", width, name.c_str(), "ok", DegFromRad(a.azimuth_rad),
                DegFromRad(a.pitch_rad), DegFromRad(a.roll_rad), t(0), t(1), t(2));
    if (p.covariance) {
      const Vector6d s = p.covariance->Sigmas();
      std::printf("%13.4f %11.4f %10.4f %8.3f %8.3f %8.3f ", DegFromRad(s(0)), DegFromRad(s(1)), DegFromRad(s(2)),
                  s(3), s(4), s(5));
    } else {  // no standard deviation exists (the message says why): none is printed
      std::printf("%13s %11s %10s %8s %8s %8s ", "-", "-", "-", "-", "-", "-");
    }
    std::printf("%7.3f%s\n", p.rms_px, requirement == nullptr ? "" : unmet.empty() ? "  yes" : ("  no: " + unmet).c_str());
  }
  std::printf("%d of %zu images succeeded (angles and their sigmas in deg, translations in mm)\n", succeeded, poses.size());
  if (requirement != nullptr) std::printf("%d of %zu images meet the required sigma\n", met, poses.size());
}

void AddFlags(FlagParser* flags, PoseFlags* f) {
  flags->AddString("camera", &f->camera_path, "camera file: OpenCV FileStorage YAML, ROS camera_info YAML or p4pcal YAML (required)");
  flags->AddString("target", &f->target_spec, "target spec or YAML file, e.g. checkerboard:9x6:25 (mm) (required)");
  flags->AddString("images", &f->images, "image file, directory or glob; more may follow as plain arguments");
  flags->AddString("corners", &f->corners,
                   "instead of --images: detections in mrcal's corners-cache format (p4pcal detect --corners)");
  flags->AddString("csv", &f->csv, "write one row per image here (angles deg, lengths mm, px)");
  flags->AddString("output", &f->output, "write YAML with the full 6x6 covariance, points and mirror pose here");
  AddOptionFlags(flags, ImagePoseOptionFields(), &f->options, &f->option_text);
  flags->AddChoice("intrinsics-covariance", &f->intrinsics_covariance, {"on", "off"},
                   "on: add the camera file's intrinsics_covariance (p4pcal calibrate) to each pose's; off: image noise only");
  AddOptionFlags(flags, DetectOptionFields(), &f->options.detect, &f->detect_text);
  flags->AddInt("threads", &f->threads, std::string(kThreadsHelp) + "; results keep the input order");
  flags->AddString("save-overlays", &f->overlays, "directory for overlays: detected, reprojected, residuals magnified");
  flags->AddDouble("overlay-gain", &f->gain, "residual magnification in overlays", "GAIN");
  flags->AddBool("quiet", &f->quiet, "no summary on stdout");
  flags->AddString("shard", &f->shard, kShardHelp, "K/N");
  flags->AddString("required-sigma", &f->required_sigma,
                   "AZ,PITCH,ROLL[,TX,TY,TZ]: the largest acceptable 1-sigma, deg and mm; a meets column, and exit 3 "
                   "when an image does not meet it");
}

// Every output is checked before any work: writable, and neither an input nor another output.
// Creates the overlay directory.
// `share`: the images this run poses (a shard's), whose overlays it writes.
Status CheckOutputs(const PoseFlags& f, const std::vector<std::string>& image_files, const std::vector<std::string>& share) {
  std::vector<NamedFile> inputs = {{"--camera", f.camera_path}, {"--target", f.target_spec}, {"--corners", f.corners}};
  for (const std::string& image : image_files) inputs.push_back({"--images", image});
  std::vector<NamedFile> output_files;
  if (!f.csv.empty()) output_files.push_back({"--csv", f.csv});
  if (!f.output.empty()) output_files.push_back({"--output", f.output});
  if (!f.overlays.empty()) {
    std::error_code ec;
    std::filesystem::create_directories(f.overlays, ec);
    if (ec) return Status::Error(f.overlays + ": cannot create directory: " + ec.message());
  }
  for (NamedFile& overlay : OverlayOutputs(share, f.overlays, "--save-overlays")) {
    output_files.push_back(std::move(overlay));
  }
  return CheckOutputFiles(inputs, output_files);
}

// The poses of the images, or of the corners file's detections (of `shard`'s share).
StatusOr<std::vector<ImagePose>> EstimatePoses(const PoseFlags& f, const Intrinsics& camera, const PlanarTarget& target,
                                               ImagePoseOptions options, const Shard& shard) {
  if (f.corners.empty()) {
    std::vector<std::string> paths = f.more_images;
    if (!f.images.empty()) paths.insert(paths.begin(), f.images);
    StatusOr<std::vector<std::string>> files = ExpandImagePaths(paths);
    if (!files.ok()) return files.status();
    const std::vector<std::string> share(files->begin() + shard.First(files->size()), files->begin() + shard.Last(files->size()));
    if (Status s = CheckOutputs(f, *files, share); !s.ok()) return s;
    options.run.progress = TerminalProgress("pose", "images");
    return EstimateImagePoses(share, camera, target, options);
  }
  if (Status s = CheckOutputs(f, {}, {}); !s.ok()) return s;
  StatusOr<std::vector<CornersFileImage>> images = LoadCornersFile(f.corners, target.size());
  if (!images.ok()) return images.status();
  std::vector<ImagePose> poses;
  for (size_t i = shard.First(images->size()); i < shard.Last(images->size()); ++i) {
    const CornersFileImage& image = (*images)[i];
    poses.push_back(PoseFromDetection(camera, target, DetectionFromCorners(image), options, image.filename));
  }
  return poses;
}

}  // namespace

int RunPose(const std::vector<std::string>& args) {
  PoseFlags f;
  FlagParser flags("pose",
                   "Per image of a planar target: detection, closed form, refinement and covariance:\n"
                   "the seed's azimuth, pitch, roll (deg), the translation of camera_from_target (in\n"
                   "the target's unit, mm) and their 1-sigma, the RMS reprojection error (px).\n"
                   "Images: files, directories (sorted) or quoted glob patterns, after --images.\n"
                   "Target specs: " + std::string(kTargetSpecHelp) + ".\n"
                   "Exit status: 0 when at least one image succeeded (and, with --required-sigma, every image\n"
                   "meets it); 1 when none did; 2 bad flags; 3 with --required-sigma, some image does not meet\n"
                   "it (an image without a pose or covariance does not).");
  AddFlags(&flags, &f);
  if (Status s = flags.Parse(args, &f.more_images); !s.ok()) return Fail("pose", s.message(), kExitUsage);
  if (flags.help_requested()) return flags.PrintHelp();
  const bool from_images = !f.images.empty() || !f.more_images.empty();
  if (from_images && !f.corners.empty()) return Fail("pose", "--images and --corners exclude each other", kExitUsage);
  if (f.camera_path.empty() || f.target_spec.empty() || from_images == !f.corners.empty()) {
    return Fail("pose", "--camera, --target and one of --images or --corners are required (see p4pcal pose --help)",
                kExitUsage);
  }
  ImagePoseOptions options;
  if (Status s = OptionsFromFlags(f, &options); !s.ok()) return Fail("pose", s.message(), kExitUsage);
  std::optional<PoseRequirement> requirement;
  if (!f.required_sigma.empty()) {
    StatusOr<PoseRequirement> parsed = PoseRequirement::Parse(f.required_sigma);
    if (!parsed.ok()) return Fail("pose", "--required-sigma: " + parsed.status().message(), kExitUsage);
    requirement = *parsed;
  }
  StatusOr<CameraFile> camera_file = LoadCameraFileWithCalibration(f.camera_path);
  if (!camera_file.ok()) return Fail("pose", camera_file.status().message(), kExitFailure);
  if (camera_file->calibration && f.intrinsics_covariance == "on") {
    options.intrinsics_covariance = camera_file->calibration->FullCovariance();
  }
  StatusOr<PlanarTarget> target = ParseTargetSpec(f.target_spec);
  if (!target.ok()) return Fail("pose", "--target: " + target.status().message(), kExitUsage);
  const StatusOr<Shard> shard = ParseShard(f.shard);
  if (!shard.ok()) return Fail("pose", shard.status().message(), kExitUsage);
  StatusOr<std::vector<ImagePose>> poses = EstimatePoses(f, camera_file->camera, *target, options, *shard);
  if (!poses.ok()) return Fail("pose", poses.status().message(), kExitFailure);
  if (poses->empty()) {  // more shards than inputs: an empty share is not a failure of the batch
    std::fprintf(stderr, "p4pcal pose: --shard %s: no input falls in this share\n", f.shard.c_str());
  }
  const int succeeded = ReportImages(*poses, f);
  std::vector<std::pair<std::string, std::string>> outputs;
  const PoseRequirement* required = requirement ? &*requirement : nullptr;
  if (!f.csv.empty()) {
    outputs.emplace_back(f.csv, ShardCsv(ImagePosesCsv(*poses, required), *shard));
  }
  if (!f.output.empty()) outputs.emplace_back(f.output, ImagePosesYaml(*poses));
  if (Status s = WriteFilesAtomically(outputs); !s.ok()) return Fail("pose", s.message(), kExitFailure);
  if (!f.quiet) PrintTable(*poses, succeeded, required);
  if (succeeded == 0 && !poses->empty()) return kExitFailure;
  for (const ImagePose& p : *poses) {
    if (required != nullptr && !UnmetRequirement(p, *required).empty()) return kExitRequirementNotMet;
  }
  return kExitOk;
}

}  // namespace p4pcal::cli
