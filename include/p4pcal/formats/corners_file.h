// SPDX-License-Identifier: Apache-2.0
// Detections made elsewhere: mrcal's corners-cache format (a vnlog), read as calibration views.
//
//   # filename x y level
//   img0.png 1204.31 860.25 0        one row per target point, in target order (row-major),
//   img0.png 1251.70 861.02 -        a point to ignore: level '-' (its x y may be '-' too)
//   img1.png - - -                   an image without a detection: its only row, dashes
//
// `level` is mrcal's decimation level: the point's sigma is 2^level times the common sigma
// (level 0 = full weight). Rows of an image are contiguous. File names cannot contain
// whitespace (the format's fields are separated by it). Lines starting with '#' and blank
// lines are skipped; a data line has 3 fields (level 0) or 4.
#pragma once

#include <string>
#include <vector>

#include "p4pcal/base/error.h"
#include "p4pcal/calibration/calibrate.h"
#include "p4pcal/vision/detect.h"

namespace p4pcal {

struct CornersFileImage {
  std::string filename;
  bool detected = false;
  CalibrationView view;  // name = filename; pixels and relative sigmas (0 = ignored point)
};

// Every image in file order. Errors name the source and the line ("c.vnl:12: ...").
StatusOr<std::vector<CornersFileImage>> ParseCornersFile(const std::string& text, const std::string& source,
                                                         int points_per_image);
StatusOr<std::vector<CornersFileImage>> LoadCornersFile(const std::string& path, int points_per_image);

// An image's rows as a detection: the points with a level (x y given, level not '-') with their
// ids; kNotFound for an image without a detection. Levels are not weights here (pose weighs
// every point alike).
Detection DetectionFromCorners(const CornersFileImage& image);

// The same format from views (for detections p4pcal made, to compare elsewhere).
std::string CornersFileText(const std::vector<CornersFileImage>& images);

}  // namespace p4pcal
