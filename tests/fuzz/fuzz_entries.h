// SPDX-License-Identifier: Apache-2.0
// What each libFuzzer target does with one input, shared by the targets (fuzz_*.cc) and by the
// suite's replay of their corpora (tests/formats/bad_input_test.cc), so that both drive the same public
// entries. Each returns nothing: an input gives a result or an error, never an exception, a
// crash, a hang or unbounded memory.
#pragma once

#include <algorithm>
#include <cstdio>
#include <string>
#include <vector>

#include <unistd.h>

#include "p4pcal/analysis/design.h"
#include "p4pcal/base/camera.h"
#include "p4pcal/base/target.h"
#include "p4pcal/calibration/calibrate.h"
#include "p4pcal/estimators/estimator.h"
#include "p4pcal/formats/camera_file.h"
#include "p4pcal/formats/corners_file.h"
#include "p4pcal/formats/design_file.h"
#include "p4pcal/formats/target_spec.h"
#include "p4pcal/vision/detect.h"

namespace p4pcal::fuzz {

// The text as a design, and as the base of `p4pcal design`'s varied designs: a few keys and the
// text's first line as a key, set and read back.
inline void Design(const std::string& text) {
  (void)ParseSystemDesign(text, "fuzz.yaml");
  const std::string first_line = text.substr(0, std::min<size_t>(text.find('\n'), 200));
  for (const std::string& key : {std::string("target.side_mm"), std::string("nominal.translation_mm[2]"),
                                 std::string("a.b[0][1].c"), first_line}) {
    StatusOr<std::string> varied = SetDesignValues(text, "fuzz.yaml", {key}, {1.5});
    if (varied.ok()) (void)ParseSystemDesign(*varied, "varied.yaml");
  }
}

inline void CameraFile(const std::string& text) { (void)ParseCameraFileWithCalibration(text, "fuzz.yaml"); }

// A target spec without a path (a '/' would read files).
inline void TargetSpec(const std::string& spec) {
  if (spec.find('/') != std::string::npos || spec.find('\0') != std::string::npos) return;
  (void)ParseTargetSpec(spec);
}

// Corners files for a 4 x 3 and a 9 x 6 board, written back; the views of a parsed file also go
// through EstimatePose and Calibrate, the entries that take a user's pixels.
inline void CornersFile(const std::string& text) {
  static const PlanarTarget boards[] = {MakeCheckerboardTarget(4, 3, 10).value(), MakeCheckerboardTarget(9, 6, 25).value()};
  static const Intrinsics camera = [] {
    Intrinsics c;
    c.fx_px = c.fy_px = 500;
    c.cx_px = 319.5;
    c.cy_px = 239.5;
    c.width_px = 640;
    c.height_px = 480;
    return c;
  }();
  for (const PlanarTarget& board : boards) {
    StatusOr<std::vector<CornersFileImage>> images = ParseCornersFile(text, "fuzz.vnl", board.size());
    if (!images.ok()) continue;
    (void)CornersFileText(*images);
    std::vector<CalibrationView> views;
    for (const CornersFileImage& image : *images) {
      if (!image.detected) continue;
      (void)EstimatePose(camera, board, image.view.pixels_px);
      views.push_back(image.view);
    }
    CalibrateOptions options;
    options.max_iterations = 20;
    options.uncertainty_grid_cols = 4;
    options.uncertainty_grid_rows = 3;
    if (views.size() <= 8) (void)Calibrate(board, 640, 480, views, options);
  }
}

// Image decoding and detection through DetectTargetInFile, on a file written once per input: a
// checkerboard (classic detector), an asymmetric circle grid and the 4-marker square.
inline void ImageDetect(const std::string& bytes) {
  static const std::string path = "/tmp/p4pcal_fuzz_image_" + std::to_string(getpid());
  static const PlanarTarget targets[] = {MakeCheckerboardTarget(4, 3, 10).value(),
                                         MakeAsymmetricCirclesTarget(4, 5, 10).value(), MakeSquareTarget(100).value()};
  DetectOptions options;
  options.detector = ChessboardDetector::kClassic;
  if (FILE* f = std::fopen(path.c_str(), "wb")) {
    std::fwrite(bytes.data(), 1, bytes.size(), f);
    std::fclose(f);
  }
  for (const PlanarTarget& target : targets) (void)DetectTargetInFile(path, target, options);
  std::remove(path.c_str());
}

}  // namespace p4pcal::fuzz
