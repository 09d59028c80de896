// SPDX-License-Identifier: Apache-2.0
#include "overlay.h"

#include <algorithm>
#include <filesystem>
#include <map>
#include <set>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "p4pcal/base/io.h"

namespace p4pcal::cli {

// Detected points (green, with their ids), reprojected points (red) and residuals magnified
// (yellow).
std::vector<std::string> OverlayPaths(const std::vector<std::string>& images, const std::string& dir) {
  namespace fs = std::filesystem;
  // The name at each level: the stem; the file name with '.' as '_'; that and the index. An image
  // moves to the next level while another image (not the same path) shares its name there.
  auto name_at = [&](size_t i, int level) {
    if (level == 0) return fs::path(images[i]).stem().string();
    std::string name = fs::path(images[i]).filename().string();
    std::replace(name.begin(), name.end(), '.', '_');
    return level == 1 ? name : name + "_" + std::to_string(i + 1);
  };
  std::vector<int> level(images.size(), 0);
  for (int l = 0; l < 2; ++l) {
    std::map<std::string, std::set<std::string>> images_named;
    for (size_t i = 0; i < images.size(); ++i) {
      if (level[i] == l) images_named[name_at(i, l)].insert(images[i]);
    }
    for (size_t i = 0; i < images.size(); ++i) {
      if (level[i] == l && images_named[name_at(i, l)].size() > 1) level[i] = l + 1;
    }
  }
  std::vector<std::string> paths;
  for (size_t i = 0; i < images.size(); ++i) paths.push_back((fs::path(dir) / (name_at(i, level[i]) + "_overlay.png")).string());
  return paths;
}

std::vector<NamedFile> OverlayOutputs(const std::vector<std::string>& images, const std::string& dir,
                                      const std::string& flag) {
  std::vector<NamedFile> outputs;
  if (dir.empty()) return outputs;
  const std::vector<std::string> paths = OverlayPaths(images, dir);
  for (size_t i = 0; i < images.size(); ++i) {
    // The same image twice (calibrate uses it once) has one overlay, not two colliding outputs.
    if (std::find(images.begin(), images.begin() + i, images[i]) == images.begin() + i) {
      outputs.push_back({flag, paths[i]});
    }
  }
  return outputs;
}

Status SaveOverlay(const Overlay& o, const std::string& path) {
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
  std::vector<unsigned char> png;
  try {
    if (!cv::imencode(".png", image, png)) return Status::Error(path + ": cannot encode the overlay");
  } catch (const cv::Exception& e) {
    return Status::Error(path + ": " + e.err);
  }
  return WriteFilesAtomically({{path, std::string(png.begin(), png.end())}});
}

}  // namespace p4pcal::cli
