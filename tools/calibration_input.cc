// SPDX-License-Identifier: Apache-2.0
// The flags and steps `calibrate` and `next-view` share (calibration_input.h).
#include "calibration_input.h"

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

#include "p4pcal/formats/calibration_views.h"
#include "p4pcal/formats/target_spec.h"
#include "p4pcal/vision/image_pose.h"

namespace p4pcal::cli {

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


void AddCalibrationInputFlags(FlagParser* flags, CalibrationInputFlags* f) {
  flags->AddString("target", &f->target_spec, "target spec or YAML file, e.g. checkerboard:9x6:25 (mm) (required)");
  flags->AddString("images", &f->images, "image file, directory or glob; more may follow as plain arguments");
  flags->AddString("corners", &f->corners, "instead of --images: detections in mrcal's corners-cache format (# filename x y level)");
  flags->AddString("image-size", &f->image_size,
                   "with --corners: WIDTHxHEIGHT of the images, px (default: read from the first of the corners "
                   "file's images that is here)", "WxH");
  std::vector<std::string> models = EnumNames(CameraModelName, CameraModel::kSplined);
  models.insert(models.end(), {"fisheye", "auto"});
  flags->AddChoice("model", &f->model, models, "pinhole, opencv4 (k1 k2 p1 p2), opencv5 (+k3), opencv8 (+k4 k5 k6, rational); fisheye: kb4 (cv::fisheye's k1 k2 k3 k4; also named fisheye, as OpenCV does) or ds (double sphere xi alpha); splined[:ORDER:NX:NY:FOV_DEG]: mrcal's splined stereographic model, fitted from --spline-start (default grid: order 3, one knot per 200 px, the field of the image); auto (calibrate only): pinhole, opencv4, opencv5, opencv8 and splined (default grid) calibrated and compared by nested F tests, the leanest kept that no richer one fits significantly better; with --camera, per camera as NAME=M,NAME=M (an item without NAME= for the others: kb4,left=opencv5)", /*per_name=*/true);
  std::vector<std::string> lean = EnumNames(CameraModelName, CameraModel::kDs);
  lean.push_back("fisheye");
  flags->AddChoice("spline-start", &f->spline_start, lean, "with --model splined: the lean model fitted first, whose core the splined model keeps (opencv8; kb4 for a fisheye)");
  // Every CalibrateOptions field but the two above from its table: flag, help and default together.
  AddOptionFlags(flags, CalibrateOptionFields(), &f->options, &f->option_text, {"model", "spline_start"});
  flags->AddInt("threads", &f->threads, "worker threads for detection, 0: every core (the solve runs on one, so that the numbers do not depend on it)");
  AddOptionFlags(flags, DetectOptionFields(), &f->detect, &f->detect_text);
}

Status CheckCalibrationInputFlags(const std::string& command, const CalibrationInputFlags& f) {
  if (f.from_images() && !f.corners.empty()) {
    return Status::Error("--images and --corners exclude each other: give the images, or the corners detected in them");
  }
  if (f.target_spec.empty() || (!f.from_images() && f.corners.empty())) {
    return Status::Error("--target and one of --images or --corners are required (see p4pcal " + command + " --help)");
  }
  if (f.from_images() && !f.image_size.empty()) return Status::Error("--image-size goes with --corners (images carry their size)");
  if (f.model.find_first_of("=,") != std::string::npos) {
    return Status::Error("--model " + f.model + ": NAME=M per camera goes with --camera (a rig); give one model");
  }
  if (f.model == "auto" && command != "calibrate") {
    return Status::Error("--model auto: calibrate chooses models; give " + command + " the one calibrate kept");
  }
  return Status::Ok();
}

std::string CommonModel(const std::string& model_flag) {
  std::string common = CalibrationInputFlags{}.model;
  for (const std::string& item : CommaItems(model_flag)) {
    if (item.find('=') == std::string::npos) common = item;
  }
  return common;
}

Status ParseCalibrationInputOptions(const CalibrationInputFlags& f, CalibrateOptions* options, DetectOptions* detect) {
  *options = f.options;
  // auto: calibrate's candidates replace the model (analysis/model_choice.h); opencv5 checks the rest.
  const std::string model = CommonModel(f.model);
  StatusOr<CameraModel> m = ParseCameraModel(model == "auto" ? "opencv5" : model, &options->splined);
  if (!m.ok()) return m.status().WithContext("--model");
  options->model = *m;
  StatusOr<CameraModel> start = ParseCameraModel(f.spline_start);
  if (!start.ok()) return start.status().WithContext("--spline-start");
  options->spline_start = *start;
  if (Status s = ApplyOptionFlags(f.option_text, options); !s.ok()) return s;
  options->run.threads = 1;  // Ceres' threaded Schur elimination sums in a varying order: one thread, the same numbers
  if (StatusOr<int> threads = ResolveThreads(f.threads); !threads.ok()) return threads.status();
  if (Status s = options->Validate(); !s.ok()) return s;
  return OptionsOfFlags(f.detect, f.detect_text, detect);
}

StatusOr<CalibrationSource> PrepareCalibrationSource(const CalibrationInputFlags& f, int* exit_code) {
  CalibrationSource source;
  *exit_code = kExitUsage;
  if (!f.image_size.empty()) {
    if (Status s = ParseImageSize(f.image_size, &source.width_px, &source.height_px); !s.ok()) return s;
  }
  StatusOr<PlanarTarget> target = ParseTargetSpec(f.target_spec);
  if (!target.ok()) return target.status().WithContext("--target");
  source.target = std::move(*target);
  if (f.from_images()) {
    std::vector<std::string> paths = f.more_images;
    if (!f.images.empty()) paths.insert(paths.begin(), f.images);
    StatusOr<std::vector<std::string>> expanded = ExpandImagePaths(paths);
    if (!expanded.ok()) {
      *exit_code = kExitFailure;
      return expanded.status();
    }
    source.image_files = std::move(*expanded);
  }
  return source;
}

void ReportViews(const std::string& command, const std::vector<ViewNote>& notes, bool quiet) {
  if (quiet && notes.size() > 1) {
    std::fprintf(stderr, "p4pcal %s: %zu views: %s: %s, and %zu more (--csv lists each)\n", command.c_str(), notes.size(),
                 Printable(notes[0].view).c_str(), Printable(notes[0].note).c_str(), notes.size() - 1);
    return;
  }
  for (const ViewNote& n : notes) {
    std::fprintf(stderr, "p4pcal %s: %s: %s\n", command.c_str(), Printable(n.view).c_str(), Printable(n.note).c_str());
  }
}

// --corners without --image-size: the size of the first of the corners file's images that is
// here to read (its header), said on stderr; an error when none is.
Status ImageSizeFromViews(const std::string& corners, CalibrationSource* source) {
  for (const CalibrationView& v : source->views) {
    std::error_code ec;
    if (!std::filesystem::is_regular_file(v.name, ec)) continue;
    StatusOr<std::pair<int, int>> size = ImageFileSize(v.name);
    if (!size.ok()) continue;
    source->width_px = size->first;
    source->height_px = size->second;
    return Status::Ok();
  }
  return Status::Error("--corners " + corners + " needs --image-size WIDTHxHEIGHT: none of its " +
                       std::to_string(source->views.size()) + " images" +
                       (source->views.empty() ? std::string() : " (" + source->views.front().name + ", ...)") +
                       " is here to read the size from");
}

Status ReadCalibrationViews(const std::string& command, const CalibrationInputFlags& f, const DetectOptions& detect,
                            bool quiet, CalibrationSource* source) {
  if (f.from_images()) {
    StatusOr<int> threads = ResolveThreads(f.threads);
    if (!threads.ok()) return threads.status();
    StatusOr<CalibrationInput> input = CalibrationViewsFromImages(source->image_files, source->target, detect,
                                                                  {*threads, TerminalProgress(command, "images")});
    if (!input.ok()) return input.status();
    source->views = std::move(input->views);
    source->width_px = input->width_px;
    source->height_px = input->height_px;
  } else {
    StatusOr<std::vector<CalibrationView>> read = CalibrationViewsFromCornersFile(f.corners, source->target);
    if (!read.ok()) return read.status();
    source->views = std::move(*read);
    if (source->width_px == 0) {
      if (Status s = ImageSizeFromViews(f.corners, source); !s.ok()) return s;
    }
  }
  std::vector<ViewNote> failed;
  for (const CalibrationView& v : source->views) {
    if (v.status != DetectionStatus::kOk) failed.push_back({v.name, std::string(DetectionStatusName(v.status)) + ": " + v.message});
  }
  ReportViews(command, failed, quiet);
  return Status::Ok();
}

}  // namespace p4pcal::cli
