// SPDX-License-Identifier: Apache-2.0
#include "p4pcal/vision/detect.h"

#include <algorithm>
#include <climits>
#include <cmath>
#include <new>

#include <opencv2/imgproc.hpp>

#include "p4pcal/base/camera.h"
#include "p4pcal/base/names.h"
#include "p4pcal/base/pose.h"
#include "p4pcal/base/target.h"
#include "vision/detect_internal.h"

namespace p4pcal {

namespace internal {

cv::Mat SearchImage(const cv::Mat& gray, double* scale) {
  const double pixels = static_cast<double>(gray.cols) * gray.rows;
  *scale = 1.0;
  if (pixels <= static_cast<double>(kMaxSearchPixels)) return gray;
  const double s = std::sqrt(static_cast<double>(kMaxSearchPixels) / pixels);
  cv::Mat reduced;
  cv::resize(gray, reduced, cv::Size(std::max(1, static_cast<int>(gray.cols * s)), std::max(1, static_cast<int>(gray.rows * s))),
             0, 0, cv::INTER_AREA);
  *scale = static_cast<double>(reduced.cols) / gray.cols;
  return reduced;
}

cv::Point2f AtFullResolution(const cv::Point2f& reduced, double scale) {
  const cv::Point2f half(0.5f, 0.5f);
  return (reduced + half) / static_cast<float>(scale) - half;
}

}  // namespace internal

using internal::DetectChessboard;
using internal::DetectCodedTarget;
using internal::DetectCircleGrid;
using internal::DetectSquareMarkers;

namespace {

Detection Unsupported(const PlanarTarget& target) {
  Detection d;
  d.status = DetectionStatus::kUnsupported;
  d.message = std::string("no detector for ") + TargetTypeName(target.type) + " targets";
  return d;
}

}  // namespace

constexpr NamedValue<ChessboardDetector> kChessboardDetectorNames[] = {
    {ChessboardDetector::kAuto, "auto"},
    {ChessboardDetector::kSectorBased, "sb"},
    {ChessboardDetector::kClassic, "classic"},
};

const char* ChessboardDetectorName(ChessboardDetector value) { return NameOf(kChessboardDetectorNames, value); }

StatusOr<ChessboardDetector> ParseChessboardDetector(const std::string& name) { return ParseName(kChessboardDetectorNames, name, "chessboard detector"); }

constexpr NamedValue<CircleCentre> kCircleCentreNames[] = {
    {CircleCentre::kCentroid, "centroid"},
    {CircleCentre::kEllipseFit, "ellipse_fit"},
};

const char* CircleCentreName(CircleCentre value) { return NameOf(kCircleCentreNames, value); }

StatusOr<CircleCentre> ParseCircleCentre(const std::string& name) { return ParseName(kCircleCentreNames, name, "circle centre"); }

constexpr NamedValue<DetectionMethod> kDetectionMethodNames[] = {
    {DetectionMethod::kNone, "none"},
    {DetectionMethod::kSectorBased, "sb"},
    {DetectionMethod::kClassic, "classic"},
    {DetectionMethod::kCentroid, "centroid"},
    {DetectionMethod::kEllipseFit, "ellipse_fit"},
    {DetectionMethod::kCharuco, "charuco"},
    {DetectionMethod::kAprilGrid, "aprilgrid"},
    {DetectionMethod::kCornersFile, "corners_file"},
};

const char* DetectionMethodName(DetectionMethod value) { return NameOf(kDetectionMethodNames, value); }

std::string Detection::MethodText() const {
  std::string text = DetectionMethodName(method);
  if (searched_cols > 0) text += " on a " + std::to_string(searched_cols) + "x" + std::to_string(searched_rows) + " reduction";
  return text;
}

constexpr NamedValue<DetectionStatus> kDetectionStatusNames[] = {
    {DetectionStatus::kOk, "ok"},
    {DetectionStatus::kNotFound, "not_found"},
    {DetectionStatus::kUnreadable, "unreadable"},
    {DetectionStatus::kTooFewPoints, "too_few_points"},
    {DetectionStatus::kSizeMismatch, "size_mismatch"},
    {DetectionStatus::kUnsupported, "unsupported"},
    {DetectionStatus::kFailed, "failed"},
    {DetectionStatus::kDuplicateIds, "duplicate_ids"},
};

const char* DetectionStatusName(DetectionStatus value) { return NameOf(kDetectionStatusNames, value); }

StatusOr<DetectionStatus> ParseDetectionStatus(const std::string& name) {
  return ParseName(kDetectionStatusNames, name, "detection status");
}

namespace {

Status ParseDetectorField(const std::string& text, DetectOptions* o) {
  StatusOr<ChessboardDetector> detector = ParseChessboardDetector(text);
  if (!detector.ok()) return detector.status().WithContext("detector");
  o->detector = *detector;
  return Status::Ok();
}
std::string FormatDetectorField(const DetectOptions& o) { return ChessboardDetectorName(o.detector); }
std::vector<std::string> DetectorChoices() { return NamesOf(kChessboardDetectorNames); }

Status ParseCircleCentreField(const std::string& text, DetectOptions* o) {
  StatusOr<CircleCentre> centre = ParseCircleCentre(text);
  if (!centre.ok()) return centre.status().WithContext("circle_centre");
  o->circle_centre = *centre;
  return Status::Ok();
}
std::string FormatCircleCentreField(const DetectOptions& o) { return CircleCentreName(o.circle_centre); }
std::vector<std::string> CircleCentreChoices() { return NamesOf(kCircleCentreNames); }

std::vector<OptionField<DetectOptions>> MakeDetectOptionFields() {
  using O = DetectOptions;
  return {
      TextField<O>("detector", ParseDetectorField, FormatDetectorField,
                   "checkerboard detector: auto (classic, then SB), sb or classic")
          .WithChoices(DetectorChoices),
      NumberField<O>("window_fraction", &O::window_fraction, std::nextafter(0.0, 1.0), std::nextafter(0.5, 0.0), "",
                     "a share in (0, 0.5) of the square (windows stay inside the board)",
                     "classic detector: each corner's cornerSubPix half-window, a share of its distance to the "
                     "nearest corner")
          .WithPlaceholder("SHARE"),
      IntField<O>("min_window_px", &O::min_window_px, 1, 1000, "a half-window of 1 to 1000 px",
                  "the smallest cornerSubPix half-window, px"),
      TextField<O>("circle_centre", ParseCircleCentreField, FormatCircleCentreField,
                   "circle grids and the square: each centre by centroid (grey-level) or ellipse_fit (the "
                   "iso-contour's ellipse)")
          .WithChoices(CircleCentreChoices),
  };
}

}  // namespace

const std::vector<OptionField<DetectOptions>>& DetectOptionFields() {
  static const std::vector<OptionField<DetectOptions>> fields = MakeDetectOptionFields();
  return fields;
}

Status DetectOptions::Validate() const { return CheckFields(DetectOptionFields(), *this); }

Detection DetectTarget(const cv::Mat& image, const PlanarTarget& target, const DetectOptions& options) {
  Detection d;
  if (Status s = options.Validate(); !s.ok()) {
    d.status = DetectionStatus::kUnsupported;
    d.message = s.message();
    return d;
  }
  if (image.empty() || image.depth() != CV_8U) {
    d.status = DetectionStatus::kUnreadable;
    d.message = "not an 8-bit image";
    return d;
  }
  // OpenCV's detectors index pixels in 16 bits (a 1 x 65535 image met an assertion on SHRT_MAX).
  if (image.cols > SHRT_MAX || image.rows > SHRT_MAX) {
    d.status = DetectionStatus::kUnsupported;
    d.message = std::to_string(image.cols) + " x " + std::to_string(image.rows) + " px: a side longer than " +
                std::to_string(SHRT_MAX) + " px, which OpenCV's detectors cannot index";
    return d;
  }
  // Nothing is thrown (detect.h): an allocation that cannot be met is kFailed, any other OpenCV
  // error on this image kNotFound with OpenCV's reason.
  try {
    cv::Mat gray;
    if (image.channels() == 1) {
      gray = image;
    } else {
      cv::cvtColor(image, gray, image.channels() == 4 ? cv::COLOR_BGRA2GRAY : cv::COLOR_BGR2GRAY);
    }
    if (target.coded()) return DetectCodedTarget(gray, target, options);
    Detection whole = target.type == TargetType::kCheckerboard ? DetectChessboard(gray, target, options)
                      : target.type == TargetType::kCircles || target.type == TargetType::kAsymmetricCircles
                          ? DetectCircleGrid(gray, target, options)
                      : target.type == TargetType::kSquare ? DetectSquareMarkers(gray, target, options)
                                                           : Unsupported(target);
    if (whole.status == DetectionStatus::kOk && whole.ids.empty()) {
      for (int i = 0; i < static_cast<int>(whole.pixels.size()); ++i) whole.ids.push_back(i);
    }
    return whole;
  } catch (const std::bad_alloc&) {
    d.status = DetectionStatus::kFailed;
    d.message = internal::kOutOfMemory;
    return d;
  } catch (const cv::Exception& e) {
    d.status = e.code == cv::Error::StsNoMem ? DetectionStatus::kFailed : DetectionStatus::kNotFound;
    d.message = e.code == cv::Error::StsNoMem ? std::string(internal::kOutOfMemory) : std::string("OpenCV: ") + e.err;
    return d;
  }
}

std::vector<Eigen::Vector2d> PixelsByTargetPoint(const Detection& detection, int n_points) {
  if (detection.ids.empty() && detection.whole(n_points)) return detection.pixels;
  std::vector<Eigen::Vector2d> all(std::max(n_points, 0), Eigen::Vector2d::Constant(std::nan("")));
  for (size_t k = 0; k < detection.ids.size() && k < detection.pixels.size(); ++k) {
    if (detection.ids[k] >= 0 && detection.ids[k] < n_points) all[detection.ids[k]] = detection.pixels[k];
  }
  return all;
}

StatusOr<std::vector<Eigen::Vector2d>> CircleCentreBias(const Intrinsics& camera, const PlanarTarget& target,
                                                        const Pose& camera_from_target, CircleCentre method) {
  const double radius = MarkerRadiusMm(target);
  if (!(radius > 0)) return Status::Error("the target has no circles");
  constexpr int kOutline = 360;
  std::vector<Eigen::Vector2d> bias;
  for (int i = 0; i < target.size(); ++i) {
    const Eigen::Vector2d& c = target.points_mm[i];
    std::vector<Eigen::Vector2d> outline;
    for (int k = 0; k < kOutline; ++k) {
      const double theta = 2 * kPi * k / kOutline;
      const Eigen::Vector3d x = camera_from_target.Apply({c(0) + radius * std::cos(theta), c(1) + radius * std::sin(theta), 0});
      if (!(x(2) > 0)) return Status::Error("circle " + std::to_string(i + 1) + " is not in front of the camera");
      outline.push_back(PixelFromNormalized(camera, Eigen::Vector2d(x.head<2>() / x(2))));
    }
    const Eigen::Vector3d xc = camera_from_target.Apply({c(0), c(1), 0});
    const Eigen::Vector2d centre_image = PixelFromNormalized(camera, Eigen::Vector2d(xc.head<2>() / xc(2)));
    Eigen::Vector2d measured;
    if (method == CircleCentre::kCentroid) {  // area centroid of the outline polygon
      double area = 0;
      Eigen::Vector2d sum = Eigen::Vector2d::Zero();
      for (int k = 0; k < kOutline; ++k) {
        const Eigen::Vector2d& p = outline[k];
        const Eigen::Vector2d& q = outline[(k + 1) % kOutline];
        const double cross = p(0) * q(1) - q(0) * p(1);
        area += cross;
        sum += (p + q) * cross;
      }
      measured = sum / (3.0 * area);
    } else {
      std::vector<cv::Point2f> points;
      for (const auto& p : outline) points.emplace_back(static_cast<float>(p(0)), static_cast<float>(p(1)));
      // Centre relative to the first point keeps float precision for large images.
      const cv::Point2f origin = points.front();
      for (auto& p : points) p -= origin;
      const cv::RotatedRect e = cv::fitEllipseDirect(points);
      measured = Eigen::Vector2d(e.center.x + origin.x, e.center.y + origin.y);
    }
    bias.push_back(centre_image - measured);
  }
  return bias;
}

}  // namespace p4pcal
