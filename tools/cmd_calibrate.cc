// p4pcal calibrate: intrinsics with their covariance from images (or corners) of a planar target.
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

#include "commands.h"
#include "p4pcal/base/attitude.h"
#include "p4pcal/base/io.h"
#include "p4pcal/calibration/calibrate.h"
#include "p4pcal/formats/calibration_report.h"
#include "p4pcal/formats/calibration_views.h"
#include "p4pcal/formats/camera_file.h"
#include "p4pcal/formats/corners_file.h"
#include "p4pcal/formats/target_spec.h"
#include "p4pcal/vision/detect.h"
#include "p4pcal/vision/image_pose.h"

namespace p4pcal::cli {
namespace {

constexpr const char* kCommand = "calibrate";

std::vector<std::string> SplitList(const std::string& text) {
  std::vector<std::string> items;
  std::stringstream in(text);
  for (std::string item; std::getline(in, item, ',');) {
    if (!item.empty()) items.push_back(item);
  }
  return items;
}

Status ParseImageSize(const std::string& text, int* width, int* height) {
  const size_t x = text.find('x');
  char* end = nullptr;
  if (x != std::string::npos) {
    const long w = std::strtol(text.c_str(), &end, 10);
    const bool w_ok = end == text.c_str() + x;
    const long h = std::strtol(text.c_str() + x + 1, &end, 10);
    if (w_ok && *end == '\0' && x > 0 && x + 1 < text.size() && w > 0 && h > 0 && w <= 100000 && h <= 100000) {
      *width = static_cast<int>(w);
      *height = static_cast<int>(h);
      return Status::Ok();
    }
  }
  return Status::Error("--image-size: expected WIDTHxHEIGHT in px (each 1..100000), got '" + text + "'");
}

void PrintSummary(const Calibration& c) {
  int used = 0;
  for (const CalibratedView& v : c.views) used += v.used ? 1 : 0;
  std::printf("model %s, %d of %zu views, %d points, %d outliers dropped\n", CameraModelName(c.model), used,
              c.views.size(), c.n_points, c.n_outliers);
  std::printf("RMS reprojection error %.4f px; pixel sigma %.4f px (%s, %d degrees of freedom)\n", c.rms_px,
              c.sigma_px, c.sigma_estimated ? "estimated" : "given", c.degrees_of_freedom);
  const IntrinsicParameters p = c.camera.Parameters();
  const Eigen::VectorXd sd = c.StdDev();
  std::printf("%-4s %16s %12s\n", "", "value", "1-sigma");
  for (size_t i = 0; i < c.parameters.size(); ++i) {
    const int k = c.parameters[i];
    if (c.free[i]) {
      std::printf("%-4s %16.8g %12.4g\n", IntrinsicParameterName(k), p[k], sd(i));
    } else {
      std::printf("%-4s %16.8g %12s\n", IntrinsicParameterName(k), p[k], "held");
    }
  }
  if (c.rms_without_warp_px > 0) {
    std::printf("board warp k_x %.4g +- %.2g mm, k_y %.4g +- %.2g mm (RMS %.4f px without it)\n", c.board_warp_mm(0),
                std::sqrt(c.board_warp_covariance(0, 0)), c.board_warp_mm(1), std::sqrt(c.board_warp_covariance(1, 1)),
                c.rms_without_warp_px);
  }
  for (const ProjectionUncertainty& u : c.projection_uncertainty) {
    const auto [lo, hi] = u.Range();
    std::printf("projection uncertainty %s: %.3g .. %.3g px\n",
                std::isfinite(u.range_mm) ? ("at " + FormatNumber(u.range_mm, 4) + " mm").c_str() : "at infinity", lo, hi);
  }
}

}  // namespace

int RunCalibrate(const std::vector<std::string>& args) {
  std::string target_spec, images, corners, image_size, output, model = "opencv5", fixed, sigma_text = "auto",
                                                                csv, report, detector = "auto", ros, save_corners;
  bool fix_aspect = false, fix_pp = false, zero_tangent = false, warp = false, quiet = false;
  double outlier_sigma = 0;
  int threads = 1;
  FlagParser flags(kCommand,
                   "Intrinsic calibration from images of a planar target: Zhang's closed-form start, one\n"
                   "Ceres problem over the intrinsics and every view's pose, and the intrinsics' covariance\n"
                   "(the poses marginalised). Writes an OpenCV FileStorage camera file that `p4pcal pose`\n"
                   "and cv::FileStorage read, with the covariance that `pose` and `budget` carry on.\n"
                   "Target specs: " + std::string(kTargetSpecHelp) + ".\n"
                   "Exit status: 0 calibrated; 1 nothing could be calibrated (reason on stderr); 2 bad flags.");
  flags.AddString("target", &target_spec, "target spec or YAML file, e.g. checkerboard:9x6:25 (mm) (required)");
  flags.AddString("images", &images, "image file, directory or glob; more may follow as plain arguments");
  flags.AddString("corners", &corners, "instead of --images: detections in mrcal's corners-cache format (# filename x y level)");
  flags.AddString("image-size", &image_size, "with --corners: WIDTHxHEIGHT of the images, px");
  flags.AddString("output", &output, "camera file to write, OpenCV FileStorage YAML (required)");
  flags.AddString("ros", &ros, "also write a ROS camera_info YAML here");
  flags.AddString("model", &model, "pinhole, opencv4 (k1 k2 p1 p2), opencv5 (+k3) or opencv8 (+k4 k5 k6, rational)");
  flags.AddBool("fix-aspect-ratio", &fix_aspect, "hold fy = fx (aspect ratio 1)");
  flags.AddBool("fix-principal-point", &fix_pp, "hold (cx, cy) at the image centre ((w-1)/2, (h-1)/2) px");
  flags.AddBool("zero-tangent", &zero_tangent, "hold p1 = p2 = 0");
  flags.AddString("fix", &fixed, "comma-separated parameters to hold at their start (distortion at 0): fx,fy,cx,cy,k1,...,k6");
  flags.AddBool("board-warp", &warp, "fit mrcal's board flatness model (two parabolas, mm) and report it");
  flags.AddDouble("outlier-sigma", &outlier_sigma, "K > 0: drop points whose residual exceeds K sigma and re-solve; 0: off");
  flags.AddString("pixel-sigma", &sigma_text, "image noise for the covariance, px, or auto (estimated from the residuals)");
  flags.AddString("csv", &csv, "write one row per view here (angles deg, lengths mm, px)");
  flags.AddString("report", &report, "directory for the report: residuals, histogram, coverage, uncertainty map (SVG), report.md");
  flags.AddString("save-corners", &save_corners, "write the detections in mrcal's corners-cache format here");
  flags.AddInt("threads", &threads, "worker threads for detection and the solve");
  flags.AddString("detector", &detector, "checkerboard detector: auto (classic, then SB), sb or classic");
  flags.AddBool("quiet", &quiet, "no summary on stdout");
  std::vector<std::string> more_images;
  if (Status s = flags.Parse(args, &more_images); !s.ok()) return Fail(kCommand, s.message(), kExitUsage);
  if (flags.help_requested()) return flags.PrintHelp();
  const bool from_images = !images.empty() || !more_images.empty();
  if (from_images && !corners.empty()) {
    return Fail(kCommand, "--images and --corners exclude each other: give the images, or the corners detected in them",
                kExitUsage);
  }
  if (target_spec.empty() || output.empty() || (!from_images && corners.empty())) {
    return Fail(kCommand, "--target, --output and one of --images or --corners are required (see p4pcal calibrate --help)",
                kExitUsage);
  }
  if (!corners.empty() && image_size.empty()) return Fail(kCommand, "--corners needs --image-size WIDTHxHEIGHT", kExitUsage);
  if (from_images && !image_size.empty()) return Fail(kCommand, "--image-size goes with --corners (images carry their size)", kExitUsage);
  CalibrateOptions options;
  StatusOr<CameraModel> m = ParseCameraModel(model);
  if (!m.ok()) return Fail(kCommand, "--model: " + m.status().message(), kExitUsage);
  options.model = *m;
  options.fix_aspect_ratio = fix_aspect;
  options.fix_principal_point = fix_pp;
  options.zero_tangent = zero_tangent;
  options.fixed = SplitList(fixed);
  options.board_warp = warp;
  options.outlier_sigma = outlier_sigma;
  options.threads = threads;
  if (Status s = ParsePixelSigma(sigma_text, &options.pixel_sigma_px); !s.ok()) return Fail(kCommand, s.message(), kExitUsage);
  if (Status s = options.Validate(); !s.ok()) return Fail(kCommand, s.message(), kExitUsage);
  DetectOptions detect;
  StatusOr<ChessboardDetector> chessboard = ParseChessboardDetector(detector);
  if (!chessboard.ok()) return Fail(kCommand, "--detector: " + chessboard.status().message(), kExitUsage);
  detect.chessboard = *chessboard;
  int width = 0, height = 0;
  if (!image_size.empty()) {
    if (Status s = ParseImageSize(image_size, &width, &height); !s.ok()) return Fail(kCommand, s.message(), kExitUsage);
  }
  std::vector<std::string> image_files;
  if (from_images) {
    std::vector<std::string> paths = more_images;
    if (!images.empty()) paths.insert(paths.begin(), images);
    StatusOr<std::vector<std::string>> expanded = ExpandImagePaths(paths);
    if (!expanded.ok()) return Fail(kCommand, expanded.status().message(), kExitFailure);
    image_files = std::move(*expanded);
  }
  // Every output is checked before any work (writable, neither an input nor another output), and
  // all are written together at the end.
  std::vector<NamedFile> inputs = {{"--target", target_spec}, {"--corners", corners}};
  for (const std::string& image : image_files) inputs.push_back({"--images", image});
  std::vector<NamedFile> outputs = {{"--output", output}};
  if (!ros.empty()) outputs.push_back({"--ros", ros});
  if (!csv.empty()) outputs.push_back({"--csv", csv});
  if (!save_corners.empty()) outputs.push_back({"--save-corners", save_corners});
  if (!report.empty()) {
    std::error_code ec;
    std::filesystem::create_directories(report, ec);
    if (ec || !std::filesystem::is_directory(report)) {
      return Fail(kCommand, report + ": cannot create the report directory" + (ec ? ": " + ec.message() : std::string()),
                  kExitFailure);
    }
    for (const char* name : kCalibrationReportFiles) {
      outputs.push_back({"--report", (std::filesystem::path(report) / name).string()});
    }
  }
  if (Status s = CheckOutputFiles(inputs, outputs); !s.ok()) return Fail(kCommand, s.message(), kExitFailure);
  StatusOr<PlanarTarget> target = ParseTargetSpec(target_spec);
  if (!target.ok()) return Fail(kCommand, "--target: " + target.status().message(), kExitUsage);

  std::vector<CalibrationView> views;
  if (from_images) {
    for (const std::string& f : image_files) {
      if (!save_corners.empty() && f.find_first_of(" \t\n\r") != std::string::npos) {
        return Fail(kCommand, f + ": --save-corners: the corners-cache format cannot hold a file name with whitespace",
                    kExitFailure);
      }
    }
    StatusOr<CalibrationInput> input =
        CalibrationViewsFromImages(image_files, *target, detect, threads, TerminalProgress(kCommand, "images"));
    if (!input.ok()) return Fail(kCommand, input.status().message(), kExitFailure);
    views = std::move(input->views);
    width = input->width_px;
    height = input->height_px;
  } else {
    StatusOr<std::vector<CalibrationView>> read = CalibrationViewsFromCornersFile(corners, *target);
    if (!read.ok()) return Fail(kCommand, read.status().message(), kExitFailure);
    views = std::move(*read);
  }
  for (const CalibrationView& v : views) {
    if (v.status != "ok") std::fprintf(stderr, "p4pcal calibrate: %s: %s: %s\n", v.name.c_str(), v.status.c_str(), v.message.c_str());
  }

  StatusOr<Calibration> c = Calibrate(*target, width, height, views, options);
  if (!c.ok()) return Fail(kCommand, c.status().message(), kExitFailure);
  for (const CalibratedView& v : c->views) {
    if (v.status == "not_used") std::fprintf(stderr, "p4pcal calibrate: %s: not used: %s\n", v.name.c_str(), v.message.c_str());
  }

  const CameraCalibrationInfo info = c->Info();
  std::vector<std::pair<std::string, std::string>> files = {{output, OpenCvCameraYaml(c->camera, &info)}};
  if (!ros.empty()) files.emplace_back(ros, RosCameraInfoYaml(c->camera, std::filesystem::path(output).stem().string()));
  if (!csv.empty()) files.emplace_back(csv, CalibrationViewsCsv(*c));
  if (!save_corners.empty()) {
    std::vector<CornersFileImage> detected;
    for (const CalibrationView& v : views) {
      detected.push_back({v.name, v.status == "ok", v});
    }
    files.emplace_back(save_corners, CornersFileText(detected));
  }
  if (!report.empty()) {
    for (const ReportFile& f : CalibrationReport(*c, *target)) {
      files.emplace_back((std::filesystem::path(report) / f.name).string(), f.contents);
    }
  }
  if (Status s = WriteFilesAtomically(files); !s.ok()) return Fail(kCommand, s.message(), kExitFailure);
  if (!quiet) PrintSummary(*c);
  return kExitOk;
}

}  // namespace p4pcal::cli
