// SPDX-License-Identifier: Apache-2.0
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
  StatusOr<SystemDesign> design = DesignFromFlags(flags, DesignFlags{config, "", ""}, exit_code);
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
    Pose pose = Pose::FromAttitude(design.attitudes[i], design.translation_mm);
    // Kalibr's AprilGrid frame has z out of the printed side: turned to face the camera.
    if (design.target.type == TargetType::kAprilGrid) pose.rotation = pose.rotation * Eigen::Vector3d(1, -1, -1).asDiagonal();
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

// The prefix names files inside the output directory: no path of its own, a bounded length.
bool PlainPrefix(const std::string& prefix) {
  return prefix.size() <= 200 && prefix.find('/') == std::string::npos && prefix.find("..") == std::string::npos &&
         prefix.find('\0') == std::string::npos;
}

// render --print: the target's sheet at `dpi` as PNG, or as SVG whose width and height are in mm
// (the same raster inside, so that a printer at 100 % keeps the scale).
// The smallest printed feature is at least kMinFeatureDots printer dots: below that, a square or
// a marker's bit is not its size on paper (a 0.001 mm checkerboard printed as 0.08 mm squares).
constexpr double kMinFeatureDots = 4;

int PrintSheet(const PlanarTarget& target, const std::string& path, double dpi, const std::vector<NamedFile>& inputs) {
  const std::string ext = std::filesystem::path(path).extension().string();
  if (ext != ".png" && ext != ".svg") return Fail("render", "--print: " + path + ": the sheet is .png or .svg", kExitUsage);
  if (!(dpi >= 50 && dpi <= 2400)) return Fail("render", "--dpi: must be in 50..2400", kExitUsage);
  const double feature_mm = target.marker_mm > 0 ? std::min(target.spacing_mm, target.marker_mm) : target.spacing_mm;
  const double min_mm = kMinFeatureDots * 25.4 / dpi;
  if (feature_mm > 0 && feature_mm < min_mm) {
    return Fail("render", "--print: the target's " + FormatNumber(feature_mm, 4) + " mm features are below " +
                              FormatNumber(kMinFeatureDots) + " dots at " + FormatNumber(dpi, 5) + " dpi (" +
                              FormatNumber(min_mm, 3) + " mm): give the target in mm, or a higher --dpi",
                kExitFailure);
  }
  const std::string caption = "p4pcal " + target.Describe() + " | " + FormatNumber(dpi, 5) +
                              " dpi; print at 100 %: the bar is 50 mm";
  StatusOr<cv::Mat> sheet = RenderSheet(target, dpi / 25.4, caption);
  if (!sheet.ok()) return Fail("render", "--print: " + sheet.status().message(), kExitFailure);
  std::vector<unsigned char> png;
  if (!cv::imencode(".png", *sheet, png)) return Fail("render", path + ": cannot encode", kExitFailure);
  std::string contents(png.begin(), png.end());
  if (ext == ".svg") {
    const std::string w = FormatNumber(sheet->cols * 25.4 / dpi, 8), h = FormatNumber(sheet->rows * 25.4 / dpi, 8);
    contents = "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"" + w + "mm\" height=\"" + h + "mm\" viewBox=\"0 0 " +
               std::to_string(sheet->cols) + " " + std::to_string(sheet->rows) + "\">\n<title>" + caption +
               "</title>\n<image width=\"" + std::to_string(sheet->cols) + "\" height=\"" + std::to_string(sheet->rows) +
               "\" style=\"image-rendering:pixelated\" href=\"data:image/png;base64," + Base64(contents) + "\"/>\n</svg>\n";
  }
  if (Status s = CheckOutputFiles(inputs, {{"--print", path}}); !s.ok()) return Fail("render", s.message(), kExitFailure);
  if (Status s = WriteFilesAtomically({{path, contents}}); !s.ok()) return Fail("render", s.message(), kExitFailure);
  std::printf("%s: %d x %d px, %s x %s mm at %s dpi\n", path.c_str(), sheet->cols, sheet->rows,
              FormatNumber(sheet->cols * 25.4 / dpi, 5).c_str(), FormatNumber(sheet->rows * 25.4 / dpi, 5).c_str(),
              FormatNumber(dpi, 5).c_str());
  return kExitOk;
}

}  // namespace

int RunRender(const std::vector<std::string>& args) {
  std::string config, camera_path, target_spec, output_dir, prefix = "view", print_path;
  RenderOptions options;
  int seed = 1;
  double dpi = 300;
  FlagParser flags("render",
                   "Renders the target of a system design (docs/config.md) at each of its nominal\n"
                   "attitudes (deg) and translation (mm) through the full camera model, with\n"
                   "area-coverage antialiasing, and writes DIR/<prefix>NN.png with DIR/<prefix>NN.yaml\n"
                   "(the pose and the true pixel of every target point; circles: of the centre), and\n"
                   "DIR/camera.yaml (OpenCV FileStorage) for p4pcal pose. An AprilGrid's printed side is its\n"
                   "+z (Kalibr's frame): its poses are turned half a turn about its x axis to face the camera.\n"
                   "Without --config: the seed's design (Table 1 camera, 450 mm square).\n"
                   "With --print FILE.png|FILE.svg: a printable sheet of the target instead, 1:1 at --dpi, with\n"
                   "a caption and a 50 mm bar to check the printer's scale.");
  flags.AddString("config", &config, "system-design YAML; default: the built-in seed design");
  flags.AddString("camera", &camera_path, "camera file overriding the design's camera (OpenCV/ROS/p4pcal YAML)");
  flags.AddString("target", &target_spec, "target spec overriding the design's target: " + std::string(kTargetSpecHelp));
  flags.AddString("output-dir", &output_dir, "directory for the images and truth files (required)");
  flags.AddString("prefix", &prefix, "file name prefix", "TEXT");
  flags.AddInt("supersampling", &options.supersampling, "samples per axis in pixels an edge crosses");
  flags.AddDouble("blur", &options.blur_sigma_px, "Gaussian blur sigma, px");
  flags.AddDouble("noise", &options.noise_dn, "sensor noise sigma, DN (8-bit)", "DN");
  flags.AddInt("seed", &seed, "noise seed (view i uses seed + i)");
  flags.AddString("print", &print_path, "write a printable sheet of the target here (.png or .svg) instead");
  flags.AddDouble("dpi", &dpi, "with --print: dots per inch of the sheet", "DPI");
  if (Status s = flags.Parse(args); !s.ok()) return Fail("render", s.message(), kExitUsage);
  if (flags.help_requested()) return flags.PrintHelp();
  if (!print_path.empty()) {
    int exit_code = kExitFailure;
    StatusOr<SystemDesign> design = RenderDesign(flags, config, camera_path, target_spec, &exit_code);
    if (!design.ok()) return Fail("render", design.status().message(), exit_code);
    return PrintSheet(design->target, print_path, dpi,
                      {{"--config", config}, {"--camera", camera_path}, {"--target", target_spec}});
  }
  if (output_dir.empty()) return Fail("render", "--output-dir is required", kExitUsage);
  if (Status s = options.Validate(); !s.ok()) return Fail("render", s.message(), kExitUsage);
  int exit_code = kExitFailure;
  StatusOr<SystemDesign> design = RenderDesign(flags, config, camera_path, target_spec, &exit_code);
  if (!design.ok()) return Fail("render", design.status().message(), exit_code);
  if (!PlainPrefix(prefix)) {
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
  const std::vector<NamedFile> inputs = {{"--config", config}, {"--camera", camera_path}, {"--target", target_spec}};
  if (Status s = CheckOutputFiles(inputs, outputs); !s.ok()) return Fail("render", s.message(), kExitFailure);
  if (Status s = WriteFilesAtomically(*files); !s.ok()) return Fail("render", s.message(), kExitFailure);
  for (const std::string& png : written) std::printf("%s\n", png.c_str());
  return kExitOk;
}

}  // namespace p4pcal::cli
