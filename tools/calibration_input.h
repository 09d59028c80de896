// SPDX-License-Identifier: Apache-2.0
// The flags and steps `calibrate` and `next-view` share: the views (from images or a corners
// file), the target, and the calibration's options.
#pragma once

#include <string>
#include <vector>

#include "cli.h"
#include "option_flags.h"
#include "p4pcal/base/error.h"
#include "p4pcal/base/target.h"
#include "p4pcal/calibration/calibrate.h"
#include "p4pcal/vision/detect.h"

namespace p4pcal::cli {

// calibrate's and next-view's exit statuses beyond cli.h's (with kExitRequirementNotMet when the
// projection uncertainty at the working range exceeds --max-uncertainty: every file written, the
// verdict in them): the views do not determine the calibration (no camera file written; --csv,
// --report, --save-corners are), and calibrated but not usable yet (verdict.h Usability).
inline constexpr int kExitNotDetermined = 4;
inline constexpr int kExitNotUsableYet = 5;

// The flags' values, as given.
struct CalibrationInputFlags {
  std::string target_spec, images, corners, image_size, model = "opencv5", spline_start = "opencv8";
  CalibrateOptions options;  // the table's flags (CalibrateOptionFields) bind to it
  OptionFlags<CalibrateOptions> option_text;
  DetectOptions detect;  // DetectOptionFields' flags bind to it
  OptionFlags<DetectOptions> detect_text;
  int threads = 0;  // detection (ResolveThreads); the solve runs on one thread
  std::vector<std::string> more_images;  // plain arguments after the flags

  bool from_images() const { return !images.empty() || !more_images.empty(); }
};

void AddCalibrationInputFlags(FlagParser* flags, CalibrationInputFlags* f);

// --image-size WIDTHxHEIGHT (px); the error names the flag.
Status ParseImageSize(const std::string& text, int* width, int* height);

// --target and one of --images or --corners (with --image-size); a usage error naming them.
Status CheckCalibrationInputFlags(const std::string& command, const CalibrationInputFlags& f);

// --model's one model for every camera: its item without NAME= (a rig's --model may name cameras'
// own), else the flag's default.
std::string CommonModel(const std::string& model_flag);

// The calibration's and detection's options of the flags; the error names the flag.
Status ParseCalibrationInputOptions(const CalibrationInputFlags& f, CalibrateOptions* options, DetectOptions* detect);


// The input as read: the image files (expanded), the target, and the views with the image size.
struct CalibrationSource {
  std::vector<std::string> image_files;
  PlanarTarget target;
  std::vector<CalibrationView> views;
  int width_px = 0, height_px = 0;
};

// Expands --images, parses --target and --image-size: the views are not read yet. *exit_code
// says usage or failure on error.
StatusOr<CalibrationSource> PrepareCalibrationSource(const CalibrationInputFlags& f, int* exit_code);
// Reads the views: detected in the images (their common size) or from the corners file; the
// views that could not be used are reported on stderr (ReportViews).
Status ReadCalibrationViews(const std::string& command, const CalibrationInputFlags& f, const DetectOptions& detect,
                            bool quiet, CalibrationSource* source);

// A view (image) name with what became of it: "STATUS: MESSAGE".
struct ViewNote {
  std::string view, note;
};
// On stderr, "p4pcal COMMAND: VIEW: NOTE" per view; with `quiet`, one line for them all (the count,
// the first, and that --csv lists them), so that 175 copies of one view print one line, not 175.
void ReportViews(const std::string& command, const std::vector<ViewNote>& notes, bool quiet);

}  // namespace p4pcal::cli
