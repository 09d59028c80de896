// p4pcal render: images of a target at a design's nominal poses, with their ground truth.
#include <cstdio>
#include <filesystem>
#include <string>
#include <utility>
#include <vector>

#include <opencv2/imgcodecs.hpp>

#include "commands.h"
#include "p4pcal/analysis/design.h"
#include "p4pcal/base/camera.h"
#include "p4pcal/base/io.h"
#include "p4pcal/base/pose.h"
#include "p4pcal/base/target.h"
#include "p4pcal/formats/camera_file.h"
#include "p4pcal/formats/render_truth.h"
#include "p4pcal/formats/target_spec.h"
#include "p4pcal/vision/render.h"

namespace p4pcal::cli {

namespace {

// The design (DesignFromFlags) with the camera and target the flags override.
StatusOr<SystemDesign> RenderDesign(const FlagParser& flags, const std::string& config, const std::string& camera_path,
                                    const std::string& target_spec, int* exit_code) {
  StatusOr<SystemDesign> design = DesignFromFlags(flags, config, "", exit_code);
  if (!design.ok()) return design.status();
  *exit_code = kExitFailure;
  if (!camera_path.empty()) {
    StatusOr<Intrinsics> camera = LoadCameraFile(camera_path);
    if (!camera.ok()) return camera.status();
    design->camera = *camera;
  }
  if (!target_spec.empty()) {
    StatusOr<PlanarTarget> target = ParseTargetSpec(target_spec);
    *exit_code = kExitUsage;
    if (!target.ok()) return target.status().WithContext("--target");
    design->target = *target;
  }
  return design;
}

// Every view rendered and encoded, with its truth, and the camera file: path and contents, in
// DIR; the images' paths in *images.
StatusOr<std::vector<std::pair<std::string, std::string>>> RenderFiles(const SystemDesign& design, RenderOptions options,
                                                                       int seed, const std::string& prefix,
                                                                       const std::filesystem::path& dir,
                                                                       std::vector<std::string>* images) {
  std::vector<std::pair<std::string, std::string>> files = {
      {(dir / "camera.yaml").string(), OpenCvCameraYaml(design.camera)}};
  for (size_t i = 0; i < design.attitudes.size(); ++i) {
    const Pose pose = Pose::FromAttitude(design.attitudes[i], design.translation_mm);
    options.seed = static_cast<uint64_t>(seed) + i;
    StatusOr<RenderedImage> image = RenderTarget(design.camera, design.target, pose, options);
    if (!image.ok()) return image.status().WithContext("nominal.attitudes_deg[" + std::to_string(i) + "]");
    const std::string number = std::to_string(i + 1);
    const std::string name = prefix + (number.size() < 2 ? "0" : "") + number;
    std::vector<unsigned char> png;
    try {
      if (!cv::imencode(".png", image->image, png)) return Status::Error(name + ".png: cannot encode");
    } catch (const cv::Exception& e) {
      return Status::Error(name + ".png: cannot encode: " + e.err);
    }
    files.emplace_back((dir / (name + ".png")).string(), std::string(png.begin(), png.end()));
    files.emplace_back((dir / (name + ".yaml")).string(), RenderTruthYaml(name + ".png", pose, image->truth_px));
    images->push_back(files[files.size() - 2].first);
  }
  return files;
}

}  // namespace

int RunRender(const std::vector<std::string>& args) {
  std::string config, camera_path, target_spec, output_dir, prefix = "view";
  RenderOptions options;
  int seed = 1;
  FlagParser flags("render",
                   "Renders the target of a system design (docs/config.md) at each of its nominal\n"
                   "attitudes (deg) and translation (mm) through the full camera model, with\n"
                   "area-coverage antialiasing, and writes DIR/<prefix>NN.png with DIR/<prefix>NN.yaml\n"
                   "(the pose and the true pixel of every target point; circles: of the centre), and\n"
                   "DIR/camera.yaml (OpenCV FileStorage) for p4pcal pose.\n"
                   "Without --config: the seed's design (Table 1 camera, 450 mm square).");
  flags.AddString("config", &config, "system-design YAML; default: the built-in seed design");
  flags.AddString("camera", &camera_path, "camera file overriding the design's camera (OpenCV/ROS/p4pcal YAML)");
  flags.AddString("target", &target_spec, "target spec overriding the design's target: " + std::string(kTargetSpecHelp));
  flags.AddString("output-dir", &output_dir, "directory for the images and truth files (required)");
  flags.AddString("prefix", &prefix, "file name prefix");
  flags.AddInt("supersampling", &options.supersampling, "samples per axis in pixels an edge crosses");
  flags.AddDouble("blur", &options.blur_sigma_px, "Gaussian blur sigma, px");
  flags.AddDouble("noise", &options.noise_dn, "sensor noise sigma, DN (8-bit)");
  flags.AddInt("seed", &seed, "noise seed (view i uses seed + i)");
  if (Status s = flags.Parse(args); !s.ok()) return Fail("render", s.message(), kExitUsage);
  if (flags.help_requested()) return flags.PrintHelp();
  if (output_dir.empty()) return Fail("render", "--output-dir is required", kExitUsage);
  if (Status s = options.Validate(); !s.ok()) return Fail("render", s.message(), kExitUsage);
  int exit_code = kExitFailure;
  StatusOr<SystemDesign> design = RenderDesign(flags, config, camera_path, target_spec, &exit_code);
  if (!design.ok()) return Fail("render", design.status().message(), exit_code);
  // The prefix names files inside the output directory: no path of its own, a bounded length.
  if (prefix.size() > 200 || prefix.find('/') != std::string::npos || prefix.find("..") != std::string::npos ||
      prefix.find('\0') != std::string::npos) {
    return Fail("render", "--prefix: must be a plain file-name prefix (no '/', no '..', at most 200 characters)", kExitUsage);
  }
  // Every view is rendered and encoded first; the files are written together at the end, all
  // or none.
  std::vector<std::string> written;
  StatusOr<std::vector<std::pair<std::string, std::string>>> files =
      RenderFiles(*design, options, seed, prefix, std::filesystem::path(output_dir), &written);
  if (!files.ok()) return Fail("render", files.status().message(), kExitFailure);
  std::error_code ec;
  std::filesystem::create_directories(output_dir, ec);
  if (ec) return Fail("render", output_dir + ": cannot create directory: " + ec.message(), kExitFailure);
  std::vector<NamedFile> outputs;
  for (const auto& file : *files) outputs.push_back({"--output-dir", file.first});
  if (Status s = CheckOutputFiles({{"--config", config}, {"--camera", camera_path}, {"--target", target_spec}}, outputs);
      !s.ok()) {
    return Fail("render", s.message(), kExitFailure);
  }
  if (Status s = WriteFilesAtomically(*files); !s.ok()) return Fail("render", s.message(), kExitFailure);
  for (const std::string& png : written) std::printf("%s\n", png.c_str());
  return kExitOk;
}

}  // namespace p4pcal::cli
