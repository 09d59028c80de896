// SPDX-License-Identifier: Apache-2.0
// Private: the detectors of detect.h, one file per target family (detect_chessboard.cc,
// detect_circles.cc, detect_square.cc, detect_coded.cc), and the blob-centre measurement the last two share
// (detect_blobs.cc). DetectTarget (detect.cc) dispatches on the target type.
#pragma once

#include <string>
#include <utility>
#include <vector>

#include <Eigen/Core>
#include <opencv2/core.hpp>
#include <opencv2/features2d.hpp>

#include "p4pcal/base/target.h"
#include "p4pcal/vision/detect.h"

namespace p4pcal::internal {

// The reason of a kFailed detection that ran out of memory.
inline constexpr const char* kOutOfMemory = "out of memory while decoding or detecting (free memory, or use fewer threads)";

// The detectors, on an 8-bit gray image.
Detection DetectChessboard(const cv::Mat& gray, const PlanarTarget& target, const DetectOptions& options);
Detection DetectCircleGrid(const cv::Mat& gray, const PlanarTarget& target, const DetectOptions& options);
Detection DetectSquareMarkers(const cv::Mat& gray, const PlanarTarget& target, const DetectOptions& options);
Detection DetectCodedTarget(const cv::Mat& gray, const PlanarTarget& target, const DetectOptions& options);

// The image a detector searches: `gray` itself up to kMaxSearchPixels (detect.h), else its
// area-averaged reduction to that many pixels; *scale = reduced / full size.
cv::Mat SearchImage(const cv::Mat& gray, double* scale);
// A point of the search image at full resolution (pixel centres: x + 0.5 scales).
cv::Point2f AtFullResolution(const cv::Point2f& reduced, double scale);

// cornerSubPix on each of a cols x rows grid of corners, with a half-window of
// options.window_fraction of the distance to its nearest grid neighbour (at least
// options.min_window_px): inside the board's outer squares for every corner.
void RefineChessboardCorners(const cv::Mat& gray, int cols, int rows, const DetectOptions& options,
                             std::vector<cv::Point2f>* corners);

// Consistent numbering (detect.h) of a cols x rows grid of points in row-major order.
void CanonicalOrder(int cols, int rows, std::vector<cv::Point2f>* corners);

// Blobs by one Otsu threshold and connected components (detect_blobs.cc), largest first, and
// the same as a detector for cv::findCirclesGrid.
std::vector<cv::KeyPoint> FastBlobs(const cv::Mat& gray, bool dark);
cv::Ptr<cv::Feature2D> FastBlobFeatureDetector(bool dark);
// `detector`'s blobs, or none when there are more than `max_blobs` (clutter or noise that would
// keep cv::findCirclesGrid searching for minutes).
cv::Ptr<cv::Feature2D> CappedBlobs(cv::Ptr<cv::Feature2D> detector, size_t max_blobs);

// OpenCV's blob detector for blobs up to 1/16 of the image; `strict` adds shape filters.
cv::Ptr<cv::SimpleBlobDetector> BlobDetector(const cv::Mat& image, bool dark, bool strict);

// The centres of blobs found at `coarse`, measured by options.circle_centre within a disc of
// 0.45 times the distance to the nearest neighbour (or `max_roi_px` per blob, if smaller), as a
// detection whose messages name the blobs `what`.
Detection MeasuredBlobs(const cv::Mat& gray, bool dark, const DetectOptions& options, std::vector<Eigen::Vector2d> coarse,
                        const std::vector<double>& max_roi_px, const std::string& what);

// Image files. The memory one thread's decoding keeps from image to image of a batch: a large
// image's buffers, allocated afresh for each, cost more in page faults than its decoding.
struct DecodeBuffers {
  cv::Mat png;   // the inflated PNG rows (png_gray.h)
  cv::Mat jpeg;  // the decoded JPEG
};
// DetectTargetInFile (detect.h) with the thread's buffers; *size (when not null) gets the decoded
// image's width and height.
Detection DetectTargetInFile(const std::string& path, const PlanarTarget& target, const DetectOptions& options,
                             int expected_width_px, int expected_height_px, DecodeBuffers* buffers,
                             std::pair<int, int>* size = nullptr);

}  // namespace p4pcal::internal
