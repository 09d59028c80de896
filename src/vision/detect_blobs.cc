// SPDX-License-Identifier: Apache-2.0
#include <algorithm>
#include <cmath>

#include <opencv2/imgproc.hpp>

#include "vision/detect_internal.h"
#include "p4pcal/base/attitude.h"

namespace p4pcal::internal {
namespace {

// Grey-level percentiles of the pixels within `radius` of `c`.
void Levels(const cv::Mat& gray, const Eigen::Vector2d& c, double radius, double* dark, double* light) {
  std::vector<unsigned char> values;
  const int r = static_cast<int>(std::ceil(radius));
  for (int y = static_cast<int>(c(1)) - r; y <= static_cast<int>(c(1)) + r; ++y) {
    for (int x = static_cast<int>(c(0)) - r; x <= static_cast<int>(c(0)) + r; ++x) {
      if (x < 0 || y < 0 || x >= gray.cols || y >= gray.rows) continue;
      if ((Eigen::Vector2d(x, y) - c).norm() <= radius) values.push_back(gray.at<unsigned char>(y, x));
    }
  }
  if (values.empty()) {
    *dark = 0;
    *light = 255;
    return;
  }
  std::sort(values.begin(), values.end());
  *dark = values[values.size() / 20];
  *light = values[values.size() - 1 - values.size() / 20];
}

// The grey-level centroid of the blob near `guess`, within a disc of `roi` px around the
// current estimate (re-centred until it settles, so a background-level error does not pull the
// centroid towards the first guess). Weights: darkness (or brightness) relative to the local
// dark and light levels, clamped to [0, 1].
bool Centroid(const cv::Mat& gray, Eigen::Vector2d guess, double roi, bool dark_blob, Eigen::Vector2d* centre) {
  double dark = 0, light = 0;
  Levels(gray, guess, roi, &dark, &light);
  if (!(light - dark > 10)) return false;  // no contrast
  Eigen::Vector2d c = guess;
  for (int iteration = 0; iteration < 10; ++iteration) {
    double sw = 0;
    Eigen::Vector2d sx = Eigen::Vector2d::Zero();
    const int r = static_cast<int>(std::ceil(roi));
    for (int y = static_cast<int>(std::round(c(1))) - r; y <= static_cast<int>(std::round(c(1))) + r; ++y) {
      for (int x = static_cast<int>(std::round(c(0))) - r; x <= static_cast<int>(std::round(c(0))) + r; ++x) {
        if (x < 0 || y < 0 || x >= gray.cols || y >= gray.rows) continue;
        if ((Eigen::Vector2d(x, y) - c).norm() > roi) continue;
        const double v = gray.at<unsigned char>(y, x);
        const double w = std::clamp(dark_blob ? (light - v) / (light - dark) : (v - dark) / (light - dark), 0.0, 1.0);
        sw += w;
        sx += w * Eigen::Vector2d(x, y);
      }
    }
    if (!(sw > 0)) return false;
    const Eigen::Vector2d next = sx / sw;
    const double step = (next - c).norm();
    c = next;
    if (step < 1e-4) break;
  }
  *centre = c;
  return (c - guess).norm() < roi;
}

// The centre of the ellipse fitted to the blob's sub-pixel iso-contour at the mid grey level
// (marching squares with linear interpolation) within `roi` px of the centroid.
bool EllipseCentre(const cv::Mat& gray, const Eigen::Vector2d& guess, double roi, bool dark_blob,
                   Eigen::Vector2d* centre) {
  Eigen::Vector2d c;
  if (!Centroid(gray, guess, roi, dark_blob, &c)) return false;
  double dark = 0, light = 0;
  Levels(gray, c, roi, &dark, &light);
  const double level = 0.5 * (dark + light);
  std::vector<cv::Point2f> edge;
  const int r = static_cast<int>(std::ceil(roi));
  const int x0 = static_cast<int>(c(0)), y0 = static_cast<int>(c(1));
  for (int y = y0 - r; y < y0 + r; ++y) {
    for (int x = x0 - r; x < x0 + r; ++x) {
      if (x < 0 || y < 0 || x + 1 >= gray.cols || y + 1 >= gray.rows) continue;
      const double v = gray.at<unsigned char>(y, x);
      const double right = gray.at<unsigned char>(y, x + 1), down = gray.at<unsigned char>(y + 1, x);
      if ((v - level) * (right - level) < 0) {
        const cv::Point2f p(static_cast<float>(x + (level - v) / (right - v)), static_cast<float>(y));
        if (cv::norm(p - cv::Point2f(c(0), c(1))) < roi) edge.push_back(p);
      }
      if ((v - level) * (down - level) < 0) {
        const cv::Point2f p(static_cast<float>(x), static_cast<float>(y + (level - v) / (down - v)));
        if (cv::norm(p - cv::Point2f(c(0), c(1))) < roi) edge.push_back(p);
      }
    }
  }
  if (edge.size() < 6) return false;
  const cv::RotatedRect e = cv::fitEllipseDirect(edge);
  *centre = Eigen::Vector2d(e.center.x, e.center.y);
  return (*centre - c).norm() < roi;
}

// Re-measures every blob centre within a disc of 0.45 times its distance to the nearest
// neighbour, or of `max_roi_px` if smaller (a blob's own size, where known).
bool MeasureCentres(const cv::Mat& gray, bool dark_blobs, CircleCentre method, std::vector<Eigen::Vector2d>* centres,
                    const std::vector<double>& max_roi_px = {}) {
  const std::vector<Eigen::Vector2d> coarse = *centres;
  for (size_t i = 0; i < coarse.size(); ++i) {
    double nearest = 1e30;
    for (size_t j = 0; j < coarse.size(); ++j) {
      if (j != i) nearest = std::min(nearest, (coarse[j] - coarse[i]).norm());
    }
    const double roi = std::min(0.45 * nearest, max_roi_px.empty() ? 1e30 : max_roi_px[i]);
    const bool ok = method == CircleCentre::kCentroid ? Centroid(gray, coarse[i], roi, dark_blobs, &(*centres)[i])
                                                      : EllipseCentre(gray, coarse[i], roi, dark_blobs, &(*centres)[i]);
    if (!ok) return false;
  }
  return true;
}

}  // namespace

// OpenCV's blob detector for blobs up to 1/16 of the image (larger "blobs" are the background
// around the plate, which would confuse the layout); `strict` (the square's markers among
// clutter) adds a circularity filter. Stricter filters for the grids lost views at 35-50 deg
// tilt that OpenCV's defaults find.
// Blobs found fast (bright ones, or dark with `dark`): one Otsu threshold of the image reduced to at most 1024 px on its long
// side (INTER_AREA), its 8-connected components kept when they fill at least 40 % of their box
// (an ellipse fills pi/4 = 79 % aligned, 47 % at 45 deg with aspect 3), do not touch the border,
// and are between 8 px (full resolution) and 1/16 of the image. SimpleBlobDetector thresholds
// the full image at 18 levels instead (300 ms at 4096 x 4096); the centres are measured at full
// resolution afterwards either way.
std::vector<cv::KeyPoint> FastBlobs(const cv::Mat& gray, bool dark) {
  const double scale = std::min(1.0, 1024.0 / std::max(gray.cols, gray.rows));
  cv::Mat small = gray;
  if (scale < 1.0) cv::resize(gray, small, cv::Size(), scale, scale, cv::INTER_AREA);
  cv::Mat mask, labels, stats, centroids;
  cv::threshold(small, mask, 0, 255, (dark ? cv::THRESH_BINARY_INV : cv::THRESH_BINARY) | cv::THRESH_OTSU);
  const int n = cv::connectedComponentsWithStats(mask, labels, stats, centroids, 8, CV_32S);
  std::vector<cv::KeyPoint> blobs;
  const double min_area = std::max(3.0, 8.0 * scale * scale), max_area = small.total() / 16.0;
  for (int i = 1; i < n; ++i) {
    const int x = stats.at<int>(i, cv::CC_STAT_LEFT), y = stats.at<int>(i, cv::CC_STAT_TOP);
    const int w = stats.at<int>(i, cv::CC_STAT_WIDTH), h = stats.at<int>(i, cv::CC_STAT_HEIGHT);
    const double area = stats.at<int>(i, cv::CC_STAT_AREA);
    if (area < min_area || area > max_area || area < 0.4 * w * h) continue;
    if (x == 0 || y == 0 || x + w == small.cols || y + h == small.rows) continue;
    // Pixel centres: full-resolution x = (x_small + 0.5) / scale - 0.5.
    const cv::Point2f centre(static_cast<float>((centroids.at<double>(i, 0) + 0.5) / scale - 0.5),
                             static_cast<float>((centroids.at<double>(i, 1) + 0.5) / scale - 0.5));
    blobs.emplace_back(centre, static_cast<float>(2.0 * std::sqrt(area / kPi) / scale));
  }
  // The largest first (the square's search looks at the first 40).
  std::sort(blobs.begin(), blobs.end(), [](const cv::KeyPoint& a, const cv::KeyPoint& b) { return a.size > b.size; });
  return blobs;
}

namespace {

// FastBlobs as the blob detector cv::findCirclesGrid takes.
class FastBlobDetector : public cv::Feature2D {
 public:
  explicit FastBlobDetector(bool dark) : dark_(dark) {}
  void detect(cv::InputArray image, std::vector<cv::KeyPoint>& keypoints, cv::InputArray = cv::noArray()) override {
    keypoints = FastBlobs(image.getMat(), dark_);
  }

 private:
  bool dark_;
};

// Another detector's blobs, or none when it finds more than `max_blobs`: on sensor noise the tuned
// SimpleBlobDetector finds 5000 blobs in 1280 x 960, and findCirclesGrid then ran for minutes.
class CappedBlobDetector : public cv::Feature2D {
 public:
  CappedBlobDetector(cv::Ptr<cv::Feature2D> inner, size_t max_blobs) : inner_(std::move(inner)), max_(max_blobs) {}
  void detect(cv::InputArray image, std::vector<cv::KeyPoint>& keypoints, cv::InputArray mask = cv::noArray()) override {
    inner_->detect(image, keypoints, mask);
    if (keypoints.size() > max_) keypoints.clear();
  }

 private:
  cv::Ptr<cv::Feature2D> inner_;
  size_t max_;
};

}  // namespace

cv::Ptr<cv::Feature2D> FastBlobFeatureDetector(bool dark) { return cv::makePtr<FastBlobDetector>(dark); }

cv::Ptr<cv::Feature2D> CappedBlobs(cv::Ptr<cv::Feature2D> detector, size_t max_blobs) {
  return cv::makePtr<CappedBlobDetector>(std::move(detector), max_blobs);
}

cv::Ptr<cv::SimpleBlobDetector> BlobDetector(const cv::Mat& image, bool dark, bool strict) {
  cv::SimpleBlobDetector::Params params;
  params.blobColor = dark ? 0 : 255;
  params.minArea = 8;
  params.maxArea = static_cast<float>(image.total()) / 16;
  if (strict) {
    params.filterByCircularity = true;
    params.minCircularity = 0.6f;
    params.minInertiaRatio = 0.05f;
    params.minConvexity = 0.85f;
  }
  return cv::SimpleBlobDetector::create(params);
}

// Measures the centres of blobs found at `coarse` (see MeasureCentres) into a detection.
Detection MeasuredBlobs(const cv::Mat& gray, bool dark, const DetectOptions& options, std::vector<Eigen::Vector2d> coarse,
                        const std::vector<double>& max_roi_px, const std::string& what) {
  Detection d;
  d.pixels = std::move(coarse);
  if (!MeasureCentres(gray, dark, options.circle_centre, &d.pixels, max_roi_px)) {
    d.status = DetectionStatus::kNotFound;
    d.message = what + " centres could not be measured (no contrast)";
    d.pixels.clear();
    return d;
  }
  d.status = DetectionStatus::kOk;
  d.method = options.circle_centre == CircleCentre::kCentroid ? DetectionMethod::kCentroid : DetectionMethod::kEllipseFit;
  d.circles = true;
  d.message = what + " centres by " + d.MethodText();
  return d;
}

}  // namespace p4pcal::internal
