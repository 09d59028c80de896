// SPDX-License-Identifier: Apache-2.0
#include <algorithm>

#include <opencv2/calib3d.hpp>

#include "vision/detect_internal.h"

namespace p4pcal::internal {

Detection DetectCircleGrid(const cv::Mat& gray, const PlanarTarget& target, const DetectOptions& options) {
  Detection d;
  const bool asymmetric = target.type == TargetType::kAsymmetricCircles;
  std::vector<cv::Point2f> centres;
  const cv::Size size(target.cols, target.rows);
  const int flags = asymmetric ? cv::CALIB_CB_ASYMMETRIC_GRID : cv::CALIB_CB_SYMMETRIC_GRID;
  // Blob detectors from the fastest: one Otsu threshold (FastBlobs), the tuned multi-threshold
  // detector, then OpenCV's own default, so that p4pcal never finds fewer grids than the bare
  // call. On the real 4x11 set in data/circles-asym-4x11-left (dark background, hands on the
  // plate) the tuned detector's small-blob noise broke the layout of 8 of 25 views that the
  // default finds; findCirclesGrid checks the layout, so a detector that misses only costs time.
  // Each detector's blobs are capped: more than 20 per grid point (at least 1000) is noise or
  // clutter in which no grid is found, and findCirclesGrid's search over them took minutes.
  // The search runs on at most kMaxSearchPixels (detect.h); the centres are measured at full
  // resolution.
  const size_t max_blobs = std::max<size_t>(1000, 20 * static_cast<size_t>(target.size()));
  double scale = 1.0;
  const cv::Mat search = SearchImage(gray, &scale);
  const auto found_with = [&](const cv::Ptr<cv::Feature2D>& detector) {
    centres.clear();
    const bool found = cv::findCirclesGrid(search, size, centres, flags, CappedBlobs(detector, max_blobs));
    return found && static_cast<int>(centres.size()) == target.size();
  };
  const bool found = found_with(FastBlobFeatureDetector(true)) || found_with(BlobDetector(search, true, false)) ||
                     found_with(cv::SimpleBlobDetector::create());
  for (cv::Point2f& c : centres) c = AtFullResolution(c, scale);
  if (!found) {
    d.status = DetectionStatus::kNotFound;
    d.message = std::string("no ") + std::to_string(target.cols) + "x" + std::to_string(target.rows) + " " +
                TargetTypeName(target.type) + " grid found";
    return d;
  }
  if (!asymmetric) CanonicalOrder(target.cols, target.rows, &centres);
  std::vector<Eigen::Vector2d> coarse;
  for (const cv::Point2f& c : centres) coarse.emplace_back(c.x, c.y);
  return MeasuredBlobs(gray, true, options, std::move(coarse), {}, "circle");
}

}  // namespace p4pcal::internal
