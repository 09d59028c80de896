#include "overlay.h"

#include <algorithm>
#include <filesystem>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "p4pcal/base/io.h"

namespace p4pcal::cli {

// Detected points (green, with their ids), reprojected points (red) and residuals magnified
// (yellow).
Status SaveOverlay(const Overlay& o, const std::string& dir) {
  cv::Mat image = cv::imread(o.image, cv::IMREAD_COLOR);
  if (image.empty()) return Status::Error(o.image + ": cannot read for the overlay");
  const int r = std::max(2, image.cols / 400);
  const double font = std::max(0.3, image.cols / 2400.0);
  for (size_t i = 0; i < o.points_px.size(); ++i) {
    const cv::Point2d d(o.points_px[i](0), o.points_px[i](1));
    cv::circle(image, d, r + 1, cv::Scalar(0, 200, 0), 1, cv::LINE_AA);
    if (i < o.ids.size()) {
      cv::putText(image, std::to_string(o.ids[i]), d + cv::Point2d(r + 2, -r - 2), cv::FONT_HERSHEY_SIMPLEX, font,
                  cv::Scalar(0, 200, 0), 1, cv::LINE_AA);
    }
    if (i < o.reprojected.size()) {
      const cv::Point2d p(o.reprojected[i](0), o.reprojected[i](1));
      cv::drawMarker(image, p, cv::Scalar(0, 0, 255), cv::MARKER_CROSS, 2 * r + 2, 1, cv::LINE_AA);
      cv::line(image, d, d + o.gain * (d - p), cv::Scalar(0, 220, 255), 1, cv::LINE_AA);
    }
  }
  cv::putText(image, o.label, cv::Point(8, 20), cv::FONT_HERSHEY_SIMPLEX, 0.5, cv::Scalar(0, 220, 255), 1, cv::LINE_AA);
  const std::filesystem::path stem = std::filesystem::path(o.image).stem();
  const std::string path = (std::filesystem::path(dir) / (stem.string() + "_overlay.png")).string();
  std::vector<unsigned char> png;
  try {
    if (!cv::imencode(".png", image, png)) return Status::Error(path + ": cannot encode the overlay");
  } catch (const cv::Exception& e) {
    return Status::Error(path + ": " + e.err);
  }
  return WriteFilesAtomically({{path, std::string(png.begin(), png.end())}});
}

}  // namespace p4pcal::cli
