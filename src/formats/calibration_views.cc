// SPDX-License-Identifier: Apache-2.0
#include "p4pcal/formats/calibration_views.h"

#include <map>
#include <utility>

#include "p4pcal/base/io.h"
#include "p4pcal/base/target.h"
#include "p4pcal/calibration/calibrate.h"
#include "p4pcal/formats/corners_file.h"

namespace p4pcal {
namespace {

// A checkerboard found in none of the images: the commonest slip is the board's squares for its
// inner corners (10x7 for a 9x6 board). When the first readable image holds a board of one corner
// fewer each way, that is the error, naming the spec to give.
Status CheckSquaresForCorners(const std::vector<std::string>& files, const std::vector<std::pair<int, int>>& sizes,
                              const PlanarTarget& target, const DetectOptions& detect) {
  if (target.type != TargetType::kCheckerboard || target.cols < 3 || target.rows < 3) return Status::Ok();
  StatusOr<PlanarTarget> smaller = MakeCheckerboardTarget(target.cols - 1, target.rows - 1, target.spacing_mm);
  for (size_t i = 0; i < files.size() && smaller.ok(); ++i) {
    if (sizes[i].first == 0) continue;
    if (DetectTargetInFile(files[i], *smaller, detect).status != DetectionStatus::kOk) break;
    const std::string found = std::to_string(smaller->cols) + "x" + std::to_string(smaller->rows);
    return Status::Error(files[i] + ": the images hold a " + found + " inner-corner board, not " +
                         std::to_string(target.cols) + "x" + std::to_string(target.rows) +
                         " (a checkerboard spec counts inner corners = squares - 1): its spec is checkerboard:" + found +
                         ":" + FormatNumber(target.spacing_mm));
  }
  return Status::Ok();
}

}  // namespace

StatusOr<CalibrationInput> CalibrationViewsFromImages(const std::vector<std::string>& files,
                                                      const PlanarTarget& target, const DetectOptions& detect,
                                                      const RunControl& run) {
  std::vector<std::pair<int, int>> sizes;
  const std::vector<Detection> detections = DetectTargetInFiles(files, target, detect, run, &sizes);
  if (run.cancelled()) return Status::Interrupted("detection interrupted");
  CalibrationInput input;
  // The camera's image size is the most common one among the images where the target was found
  // (the first such on a tie): an image without the target (a stray thumbnail) only gets its
  // status, whatever its size; one with the target in another size is an error naming it.
  std::map<std::pair<int, int>, int> count;
  std::pair<int, int> size{0, 0};
  for (size_t i = 0; i < files.size(); ++i) {
    if (detections[i].status != DetectionStatus::kOk) continue;
    if (++count[sizes[i]] > count[size] || size.first == 0) size = sizes[i];
  }
  for (size_t i = 0; i < files.size() && size.first == 0; ++i) size = sizes[i];  // none found: any read size
  if (size.first == 0) return Status::Error("no image could be read");
  input.width_px = size.first;
  input.height_px = size.second;
  for (size_t i = 0; i < files.size(); ++i) {
    if (detections[i].status == DetectionStatus::kOk && sizes[i] != size) {
      return Status::Error(files[i] + ": image is " + std::to_string(sizes[i].first) + "x" +
                           std::to_string(sizes[i].second) + ", the other images with the target are " +
                           std::to_string(size.first) + "x" + std::to_string(size.second) +
                           " (one calibration is one camera)");
    }
  }
  for (size_t i = 0; i < files.size(); ++i) {
    CalibrationView view;
    view.name = files[i];
    if (detections[i].status == DetectionStatus::kOk) {
      view.pixels_px = PixelsByTargetPoint(detections[i], target.size());  // NaN: not seen (partial views)
    } else {
      view.status = detections[i].status;
      view.message = detections[i].message;
    }
    input.views.push_back(std::move(view));
  }
  if (count.empty()) {
    if (Status s = CheckSquaresForCorners(files, sizes, target, detect); !s.ok()) return s;
  }
  return input;
}

StatusOr<std::vector<CalibrationView>> CalibrationViewsFromCornersFile(const std::string& path,
                                                                       const PlanarTarget& target) {
  StatusOr<std::vector<CornersFileImage>> images = LoadCornersFile(path, target.size());
  if (!images.ok()) return images.status();
  std::vector<CalibrationView> views;
  for (CornersFileImage& image : *images) {
    if (!image.detected) {
      image.view.status = DetectionStatus::kNotFound;
      image.view.message = "no detection in the corners file";
    }
    views.push_back(std::move(image.view));
  }
  return views;
}

}  // namespace p4pcal
