#include "p4pcal/calibration_views.h"

#include <utility>

#include "p4pcal/corners_file.h"

namespace p4pcal {

StatusOr<CalibrationInput> CalibrationViewsFromImages(const std::vector<std::string>& files,
                                                      const PlanarTarget& target, const DetectOptions& detect,
                                                      int threads,
                                                      const std::function<void(int done, int total)>& progress) {
  std::vector<std::pair<int, int>> sizes;
  const std::vector<Detection> detections = DetectTargetInFiles(files, target, detect, threads, progress, &sizes);
  CalibrationInput input;
  for (size_t i = 0; i < files.size(); ++i) {
    if (sizes[i].first == 0) continue;
    if (input.width_px == 0) {
      input.width_px = sizes[i].first;
      input.height_px = sizes[i].second;
    } else if (sizes[i] != std::make_pair(input.width_px, input.height_px)) {
      return Status::Error(files[i] + ": image is " + std::to_string(sizes[i].first) + "x" +
                           std::to_string(sizes[i].second) + ", earlier images are " + std::to_string(input.width_px) +
                           "x" + std::to_string(input.height_px) + " (one calibration is one camera)");
    }
  }
  if (input.width_px == 0) return Status::Error("no image could be read");
  for (size_t i = 0; i < files.size(); ++i) {
    CalibrationView view;
    view.name = files[i];
    if (detections[i].status == DetectionStatus::kOk) {
      view.pixels_px = detections[i].pixels;
    } else {
      view.status = DetectionStatusName(detections[i].status);
      view.message = detections[i].message;
    }
    input.views.push_back(std::move(view));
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
      image.view.status = "not_found";
      image.view.message = "no detection in the corners file";
    }
    views.push_back(std::move(image.view));
  }
  return views;
}

}  // namespace p4pcal
