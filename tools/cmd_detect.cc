// SPDX-License-Identifier: Apache-2.0
// p4pcal detect: the target's points in each image, alone: a corners file in mrcal's format, a
// per-image summary, overlays with the point ids.
#include <cstdio>
#include <filesystem>
#include <string>
#include <utility>
#include <vector>

#include "commands.h"
#include "option_flags.h"
#include "overlay.h"
#include "p4pcal/base/io.h"
#include "p4pcal/base/target.h"
#include "p4pcal/formats/corners_file.h"
#include "p4pcal/formats/target_spec.h"
#include "p4pcal/vision/detect.h"
#include "p4pcal/vision/image_pose.h"

namespace p4pcal::cli {
namespace {

constexpr const char* kCommand = "detect";

struct DetectFlags {
  std::string target_spec, images, corners, overlays, csv, shard;
  int threads = 0;
  bool quiet = false;
  DetectOptions detect;  // DetectOptionFields' flags bind to it
  OptionFlags<DetectOptions> detect_text;
  std::vector<std::string> more_images;
};

void AddFlags(FlagParser* flags, DetectFlags* f) {
  flags->AddString("target", &f->target_spec, "target spec or YAML file, e.g. charuco:5x7:40:20:DICT_6X6_250 (mm) (required)");
  flags->AddString("images", &f->images, "image file, directory or glob; more may follow as plain arguments (required)");
  flags->AddString("corners", &f->corners,
                   "write every image's points here in mrcal's corners-cache format (# filename x y level; '-' for a "
                   "point not seen, 'filename - - -' for an image without a detection)");
  flags->AddString("csv", &f->csv, "write the per-image summary here (image,status,n_points,markers,message)");
  flags->AddString("overlays", &f->overlays, "directory for overlays: the points found, labelled with their ids");
  AddOptionFlags(flags, DetectOptionFields(), &f->detect, &f->detect_text);
  flags->AddInt("threads", &f->threads, std::string(kThreadsHelp) + "; results keep the input order");
  flags->AddBool("quiet", &f->quiet, "no summary on stdout");
  flags->AddString("shard", &f->shard, std::string(kShardHelp) + "; the same for --corners (calibrate --corners reads the whole)",
                   "K/N");
}

Status CheckOutputs(const DetectFlags& f, const std::vector<std::string>& image_files) {
  std::vector<NamedFile> inputs = {{"--target", f.target_spec}};
  for (const std::string& image : image_files) inputs.push_back({"--images", image});
  std::vector<NamedFile> outputs;
  if (!f.corners.empty()) outputs.push_back({"--corners", f.corners});
  if (!f.csv.empty()) outputs.push_back({"--csv", f.csv});
  if (!f.corners.empty()) {
    for (const std::string& image : image_files) {
      if (image.find_first_of(" \t\n\r") != std::string::npos) {
        return Status::Error(image + ": --corners: the corners-cache format cannot hold a file name with whitespace");
      }
    }
  }
  if (!f.overlays.empty()) {
    std::error_code ec;
    std::filesystem::create_directories(f.overlays, ec);
    if (ec) return Status::Error(f.overlays + ": cannot create directory: " + ec.message());
  }
  for (NamedFile& overlay : OverlayOutputs(image_files, f.overlays, "--overlays")) outputs.push_back(std::move(overlay));
  return CheckOutputFiles(inputs, outputs);
}

std::string SummaryCsv(const std::vector<std::string>& files, const std::vector<Detection>& detections) {
  std::string out = "image,status,n_points,markers,message\n";
  for (size_t i = 0; i < files.size(); ++i) {
    const Detection& d = detections[i];
    out += CsvField(files[i]) + ',' + DetectionStatusName(d.status) + ',' + std::to_string(d.ids.size()) + ',' +
           std::to_string(d.markers_found) + ',' + CsvField(d.message) + "\n";
  }
  return out;
}

// Each image's corners-file entry (its points in target order, or none); overlays when asked;
// `found` counts the images with the target.
std::vector<CornersFileImage> Corners(const DetectFlags& f, const std::vector<std::string>& files,
                                      const std::vector<Detection>& detections, const PlanarTarget& target, int* found) {
  std::vector<CornersFileImage> corners;
  const std::vector<std::string> overlays = f.overlays.empty() ? files : OverlayPaths(files, f.overlays);
  for (size_t i = 0; i < files.size(); ++i) {
    const Detection& d = detections[i];
    const bool ok = d.status == DetectionStatus::kOk;
    *found += ok;
    if (!ok) std::fprintf(stderr, "p4pcal detect: %s: %s: %s\n", Printable(files[i]).c_str(), DetectionStatusName(d.status), Printable(d.message).c_str());
    CornersFileImage image{files[i], ok, {}};
    image.view.name = files[i];
    if (ok) image.view.pixels_px = PixelsByTargetPoint(d, target.size());
    corners.push_back(std::move(image));
    if (ok && !f.overlays.empty()) {
      const Overlay overlay{files[i], d.ids, d.pixels, {}, 1.0, std::to_string(d.ids.size()) + " points: " + d.message};
      if (Status s = SaveOverlay(overlay, overlays[i]); !s.ok()) std::fprintf(stderr, "p4pcal detect: %s\n", Printable(s.message()).c_str());
    }
  }
  return corners;
}

void PrintSummary(const std::vector<std::string>& files, const std::vector<Detection>& detections,
                  const PlanarTarget& target, int found) {
  std::vector<std::string> names;
  for (const std::string& f : files) names.push_back(Printable(std::filesystem::path(f).filename().string()));
  const int width = ColumnWidth(names, 32);
  std::printf("%-*s %-14s %8s %8s  %s\n", width, "image", "status", "points", "markers", "message");
  for (size_t i = 0; i < files.size(); ++i) {
    const Detection& d = detections[i];
    std::printf("%-*s %-14s %8zu %8d  %s\n", width, names[i].c_str(), DetectionStatusName(d.status), d.ids.size(),
                d.markers_found, d.message.c_str());
  }
  std::printf("target found in %d of %zu images (%s)\n", found, files.size(), target.Describe().c_str());
}

}  // namespace

int RunDetect(const std::vector<std::string>& args) {
  DetectFlags f;
  FlagParser flags(kCommand,
                   "Detects the target in each image, alone (no camera needed): the points found with their\n"
                   "ids (0-based target point ids: OpenCV's ChArUco corner ids, Kalibr's AprilGrid corner ids,\n"
                   "row-major for grids), as a corners file that calibrate --corners, pose --corners and mrcal\n"
                   "read, and a summary per image on stdout (points found, status, reason).\n"
                   "Target specs: " + std::string(kTargetSpecHelp) + ".\n"
                   "Exit status: 0 when the target was found in at least one image; 1 when in none; 2 bad flags.");
  AddFlags(&flags, &f);
  if (Status s = flags.Parse(args, &f.more_images); !s.ok()) return Fail(kCommand, s.message(), kExitUsage);
  if (flags.help_requested()) return flags.PrintHelp();
  if (f.target_spec.empty() || (f.images.empty() && f.more_images.empty())) {
    return Fail(kCommand, "--target and --images are required (see p4pcal detect --help)", kExitUsage);
  }
  StatusOr<int> threads = ResolveThreads(f.threads);
  if (!threads.ok()) return Fail(kCommand, threads.status().message(), kExitUsage);
  DetectOptions options;
  if (Status s = OptionsOfFlags(f.detect, f.detect_text, &options); !s.ok()) return Fail(kCommand, s.message(), kExitUsage);
  StatusOr<PlanarTarget> target = ParseTargetSpec(f.target_spec);
  if (!target.ok()) return Fail(kCommand, "--target: " + target.status().message(), kExitUsage);
  std::vector<std::string> paths = f.more_images;
  if (!f.images.empty()) paths.insert(paths.begin(), f.images);
  StatusOr<std::vector<std::string>> files = ExpandImagePaths(paths);
  if (!files.ok()) return Fail(kCommand, files.status().message(), kExitFailure);
  if (Status s = CheckOutputs(f, *files); !s.ok()) return Fail(kCommand, s.message(), kExitFailure);
  const StatusOr<Shard> shard = ParseShard(f.shard);
  if (!shard.ok()) return Fail(kCommand, shard.status().message(), kExitUsage);
  files->assign(files->begin() + shard->First(files->size()), files->begin() + shard->Last(files->size()));
  const std::vector<Detection> detections =
      DetectTargetInFiles(*files, *target, options, {*threads, TerminalProgress(kCommand, "images")});
  int found = 0;
  const std::vector<CornersFileImage> corners = Corners(f, *files, detections, *target, &found);
  std::vector<std::pair<std::string, std::string>> outputs;
  if (!f.corners.empty()) outputs.emplace_back(f.corners, ShardCsv(CornersFileText(corners), *shard));
  if (!f.csv.empty()) outputs.emplace_back(f.csv, ShardCsv(SummaryCsv(*files, detections), *shard));
  if (Status s = WriteFilesAtomically(outputs); !s.ok()) return Fail(kCommand, s.message(), kExitFailure);
  if (files->empty()) {  // more shards than images: an empty share is not a failure
    std::fprintf(stderr, "p4pcal detect: --shard %s: no image falls in this share\n", f.shard.c_str());
    return kExitOk;
  }
  if (!f.quiet) PrintSummary(*files, detections, *target, found);
  return found > 0 ? kExitOk : kExitFailure;
}

}  // namespace p4pcal::cli
