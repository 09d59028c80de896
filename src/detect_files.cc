// Detection from image files: reading, decoding and the size check, one image or a batch.
#include <string>
#include <utility>
#include <vector>

#include <opencv2/imgcodecs.hpp>

#include "p4pcal/detect.h"
#include "p4pcal/io.h"
#include "parallel.h"

namespace p4pcal {
namespace {

Detection Failed(DetectionStatus status, const std::string& message) {
  Detection d;
  d.status = status;
  d.message = message;
  return d;
}

Detection Detect(const std::string& path, const PlanarTarget& target, const DetectOptions& options,
                 int expected_width, int expected_height, std::pair<int, int>* size) {
  StatusOr<std::string> bytes = ReadFile(path);
  if (!bytes.ok()) return Failed(DetectionStatus::kUnreadable, bytes.status().message());
  if (bytes->empty()) return Failed(DetectionStatus::kUnreadable, "empty file");
  // A JPEG without its end-of-image marker is truncated: libjpeg would decode it partly (and
  // warn on stderr), so it is refused here with a clear reason.
  const bool jpeg = bytes->size() >= 2 && static_cast<unsigned char>((*bytes)[0]) == 0xFF &&
                    static_cast<unsigned char>((*bytes)[1]) == 0xD8;
  if (jpeg) {
    const size_t tail = bytes->size() > 64 ? bytes->size() - 64 : 0;
    if (bytes->find("\xFF\xD9", tail) == std::string::npos) {
      return Failed(DetectionStatus::kUnreadable, "truncated JPEG (no end-of-image marker)");
    }
  }
  cv::Mat image;
  try {
    image = cv::imdecode(cv::Mat(1, static_cast<int>(bytes->size()), CV_8U, bytes->data()), cv::IMREAD_GRAYSCALE);
  } catch (const cv::Exception& e) {
    return Failed(DetectionStatus::kUnreadable, std::string("cannot decode: ") + e.err);
  }
  if (image.empty()) return Failed(DetectionStatus::kUnreadable, "cannot decode: not an image format OpenCV reads");
  if (size != nullptr) *size = {image.cols, image.rows};
  if (expected_width > 0 && (image.cols != expected_width || image.rows != expected_height)) {
    return Failed(DetectionStatus::kSizeMismatch,
                  "image is " + std::to_string(image.cols) + "x" + std::to_string(image.rows) +
                      ", camera file says " + std::to_string(expected_width) + "x" + std::to_string(expected_height));
  }
  return DetectTarget(image, target, options);
}

}  // namespace

Detection DetectTargetInFile(const std::string& path, const PlanarTarget& target, const DetectOptions& options,
                             int expected_width_px, int expected_height_px) {
  return Detect(path, target, options, expected_width_px, expected_height_px, nullptr);
}

std::vector<Detection> DetectTargetInFiles(const std::vector<std::string>& paths, const PlanarTarget& target,
                                           const DetectOptions& options, int threads,
                                           const std::function<void(int done, int total)>& progress,
                                           std::vector<std::pair<int, int>>* sizes) {
  std::vector<Detection> detections(paths.size());
  std::vector<std::pair<int, int>> found(paths.size(), {0, 0});
  internal::ParallelFor(
      static_cast<int>(paths.size()), threads,
      [&](int i) { detections[i] = Detect(paths[i], target, options, 0, 0, &found[i]); }, progress);
  if (sizes != nullptr) *sizes = std::move(found);
  return detections;
}

}  // namespace p4pcal
