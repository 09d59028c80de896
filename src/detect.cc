#include "p4pcal/detect.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <optional>

#include <opencv2/features2d.hpp>

#include <opencv2/calib3d.hpp>
#include <opencv2/imgproc.hpp>

namespace p4pcal {
namespace {

// Consistent numbering (detect.h): right-handed axes for square boards, point 1 nearer the
// image's top-left.
void CanonicalOrder(int cols, int rows, std::vector<cv::Point2f>* corners) {
  auto at = [&](int i, int j) { return (*corners)[i * cols + j]; };
  if (cols == rows) {
    const cv::Point2f x = at(0, 1) - at(0, 0), y = at(1, 0) - at(0, 0);
    if (x.x * y.y - x.y * y.x < 0) {  // transpose: run along the other axis
      std::vector<cv::Point2f> t(corners->size());
      for (int i = 0; i < rows; ++i) {
        for (int j = 0; j < cols; ++j) t[i * cols + j] = at(j, i);
      }
      *corners = t;
    }
  }
  const cv::Point2f first = corners->front(), last = corners->back();
  if (first.x + first.y > last.x + last.y) std::reverse(corners->begin(), corners->end());
}

// cornerSubPix per corner with a half-window of `fraction` of the distance to its nearest grid
// neighbour: inside the board's outer squares for every corner.
void RefineCorners(const cv::Mat& gray, int cols, int rows, const DetectOptions& options,
                   std::vector<cv::Point2f>* corners) {
  const std::vector<cv::Point2f> coarse = *corners;
  for (int i = 0; i < rows; ++i) {
    for (int j = 0; j < cols; ++j) {
      double nearest = 1e30;
      const cv::Point2f p = coarse[i * cols + j];
      const int di[4] = {-1, 1, 0, 0}, dj[4] = {0, 0, -1, 1};
      for (int k = 0; k < 4; ++k) {
        const int ii = i + di[k], jj = j + dj[k];
        if (ii < 0 || jj < 0 || ii >= rows || jj >= cols) continue;
        nearest = std::min(nearest, cv::norm(coarse[ii * cols + jj] - p));
      }
      const int half = std::max(options.min_window_px, static_cast<int>(options.window_fraction * nearest));
      std::vector<cv::Point2f> one = {p};
      cv::cornerSubPix(gray, one, cv::Size(half, half), cv::Size(-1, -1),
                       cv::TermCriteria(cv::TermCriteria::EPS + cv::TermCriteria::COUNT, 50, 1e-4));
      (*corners)[i * cols + j] = one[0];
    }
  }
}

Detection DetectChessboard(const cv::Mat& gray, const PlanarTarget& target, const DetectOptions& options) {
  Detection d;
  const cv::Size size(target.cols, target.rows);
  std::vector<cv::Point2f> corners;
  bool found = false;
  // kAuto: classic first (more accurate where it finds the board, see detect.h), then SB.
  if (options.chessboard != ChessboardDetector::kSectorBased) {
    found = cv::findChessboardCorners(gray, size, corners,
                                      cv::CALIB_CB_ADAPTIVE_THRESH | cv::CALIB_CB_NORMALIZE_IMAGE);
    if (found) {
      RefineCorners(gray, target.cols, target.rows, options, &corners);
      d.method = "classic";
    }
  }
  if (!found && options.chessboard != ChessboardDetector::kClassic) {
    corners.clear();
    found = cv::findChessboardCornersSB(
        gray, size, corners, cv::CALIB_CB_NORMALIZE_IMAGE | cv::CALIB_CB_EXHAUSTIVE | cv::CALIB_CB_ACCURACY);
    if (found) d.method = "sb";
  }
  if (!found) {
    d.status = DetectionStatus::kNotFound;
    d.message = "no " + std::to_string(target.cols) + "x" + std::to_string(target.rows) +
                " checkerboard found";
    return d;
  }
  if (static_cast<int>(corners.size()) != target.size()) {
    d.status = DetectionStatus::kTooFewPoints;
    d.message = "found " + std::to_string(corners.size()) + " of " + std::to_string(target.size()) + " corners";
    return d;
  }
  CanonicalOrder(target.cols, target.rows, &corners);
  for (const cv::Point2f& c : corners) d.pixels.emplace_back(c.x, c.y);
  d.status = DetectionStatus::kOk;
  d.message = "checkerboard corners by " + d.method;
  return d;
}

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

// OpenCV's blob detector for blobs up to 1/16 of the image (larger "blobs" are the background
// around the plate, which would confuse the layout); `strict` (the square's markers among
// clutter) adds a circularity filter. Stricter filters for the grids lost views at 35-50 deg
// tilt that OpenCV's defaults find.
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

const char* CentreMethodName(CircleCentre m) { return m == CircleCentre::kCentroid ? "centroid" : "ellipse_fit"; }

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
  d.method = CentreMethodName(options.circle_centre);
  d.circles = true;
  d.message = what + " centres by " + d.method;
  return d;
}

Detection DetectCircleGrid(const cv::Mat& gray, const PlanarTarget& target, const DetectOptions& options) {
  Detection d;
  const bool asymmetric = target.type == TargetType::kAsymmetricCircles;
  std::vector<cv::Point2f> centres;
  const cv::Size size(target.cols, target.rows);
  const int flags = asymmetric ? cv::CALIB_CB_ASYMMETRIC_GRID : cv::CALIB_CB_SYMMETRIC_GRID;
  bool found = cv::findCirclesGrid(gray, size, centres, flags, BlobDetector(gray, true, false));
  // Then OpenCV's own default blob detector: p4pcal never finds fewer grids than the bare call.
  // On the real 4x11 set in data/circles-asym-4x11-left (dark background, hands on the plate) the
  // tuned detector's small-blob noise broke the layout of 8 of 25 views that the default finds.
  if (!found || static_cast<int>(centres.size()) != target.size()) {
    centres.clear();
    found = cv::findCirclesGrid(gray, size, centres, flags);
  }
  if (!found || static_cast<int>(centres.size()) != target.size()) {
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

// Bright blobs found fast: one Otsu threshold of the image reduced to at most 1024 px on its long
// side (INTER_AREA), its 8-connected components kept when they fill at least 40 % of their box
// (an ellipse fills pi/4 = 79 % aligned, 47 % at 45 deg with aspect 3), do not touch the border,
// and are between 8 px (full resolution) and 1/16 of the image. SimpleBlobDetector thresholds
// the full image at 18 levels instead (300 ms at 4096 x 4096); the centres are measured at full
// resolution afterwards either way.
std::vector<cv::KeyPoint> FastBrightBlobs(const cv::Mat& gray) {
  const double scale = std::min(1.0, 1024.0 / std::max(gray.cols, gray.rows));
  cv::Mat small = gray;
  if (scale < 1.0) cv::resize(gray, small, cv::Size(), scale, scale, cv::INTER_AREA);
  cv::Mat mask, labels, stats, centroids;
  cv::threshold(small, mask, 0, 255, cv::THRESH_BINARY | cv::THRESH_OTSU);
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
  // The largest first, as the search below looks at the first 40.
  std::sort(blobs.begin(), blobs.end(), [](const cv::KeyPoint& a, const cv::KeyPoint& b) { return a.size > b.size; });
  return blobs;
}

// Among the convex quadrilaterals of similar blobs (the first 40), the one whose blobs are most
// alike and whose blob size best matches the side (when `expected_ratio`, the marker diameter
// over the side, is known), else the largest; in clockwise image order.
std::optional<std::array<int, 4>> FindSquare(const std::vector<cv::KeyPoint>& blobs, double expected_ratio) {
  double best_score = 1e30;
  std::optional<std::array<int, 4>> best;
  const int n = static_cast<int>(std::min<size_t>(blobs.size(), 40));
  for (int a = 0; a < n; ++a) {
    for (int b = a + 1; b < n; ++b) {
      for (int c = b + 1; c < n; ++c) {
        for (int e = c + 1; e < n; ++e) {
          const int idx[4] = {a, b, c, e};
          double smin = 1e30, smax = 0;
          cv::Point2f mean(0, 0);
          for (int i : idx) {
            smin = std::min<double>(smin, blobs[i].size);
            smax = std::max<double>(smax, blobs[i].size);
            mean += blobs[i].pt * 0.25f;
          }
          if (smax > 1.6 * smin) continue;  // markers of one size (foreshortening < 1.6x)
          std::array<int, 4> order = {a, b, c, e};
          std::sort(order.begin(), order.end(), [&](int i, int j) {
            const cv::Point2f u = blobs[i].pt - mean, v = blobs[j].pt - mean;
            return std::atan2(u.y, u.x) < std::atan2(v.y, v.x);
          });
          // Convex, clockwise in the image (angles increase with y down).
          bool convex = true;
          double area = 0, side = 0;
          for (int k = 0; k < 4; ++k) {
            const cv::Point2f p = blobs[order[k]].pt, q = blobs[order[(k + 1) % 4]].pt, r = blobs[order[(k + 2) % 4]].pt;
            const cv::Point2f u = q - p, v = r - q;
            if (u.x * v.y - u.y * v.x <= 0) convex = false;
            area += 0.5 * (p.x * q.y - q.x * p.y);
            side += 0.25 * cv::norm(u);
          }
          if (!convex || !(area > 0)) continue;
          double score = -area;
          if (expected_ratio > 0) {
            const double ratio = 0.5 * (smin + smax) / side;
            if (ratio < 0.6 * expected_ratio || ratio > 1.6 * expected_ratio) continue;
            score = std::abs(std::log(ratio / expected_ratio)) + std::log(smax / smin);
          }
          if (score < best_score) {
            best_score = score;
            best = order;
          }
        }
      }
    }
  }
  return best;
}

// The seed's 4-marker square among clutter (detect.h): the fast blobs first, OpenCV's
// multi-threshold blob detector when they hold no square (uneven light that one threshold
// cannot split), so the square is found whenever SimpleBlobDetector finds it.
Detection DetectSquareMarkers(const cv::Mat& gray, const PlanarTarget& target, const DetectOptions& options) {
  const double expected_ratio =
      target.marker_diameter_mm > 0 ? target.marker_diameter_mm / target.pitch_mm : 0.0;  // diameter / side
  std::vector<cv::KeyPoint> blobs = FastBrightBlobs(gray);
  std::optional<std::array<int, 4>> square = FindSquare(blobs, expected_ratio);
  if (!square) {
    blobs.clear();
    BlobDetector(gray, false, true)->detect(gray, blobs);
    square = FindSquare(blobs, expected_ratio);
  }
  if (!square) {
    Detection d;
    d.status = blobs.size() < 4 ? DetectionStatus::kTooFewPoints : DetectionStatus::kNotFound;
    d.message = "no four markers forming the square (" + std::to_string(blobs.size()) + " bright blobs)";
    return d;
  }
  // Point 1 nearest the top-left direction (-135 deg with y down), then clockwise.
  const std::array<int, 4>& best = *square;
  cv::Point2f mean(0, 0);
  for (int i : best) mean += blobs[i].pt * 0.25f;
  int first = 0;
  double best_angle = 1e30;
  for (int k = 0; k < 4; ++k) {
    const cv::Point2f u = blobs[best[k]].pt - mean;
    const double diff = std::abs(std::remainder(std::atan2(u.y, u.x) + 0.75 * kPi, 2 * kPi));
    if (diff < best_angle) {
      best_angle = diff;
      first = k;
    }
  }
  std::vector<double> roi;
  std::vector<Eigen::Vector2d> coarse;
  for (int k = 0; k < 4; ++k) {
    const cv::KeyPoint& blob = blobs[best[(first + k) % 4]];
    coarse.emplace_back(blob.pt.x, blob.pt.y);
    roi.push_back(1.0 * blob.size);  // twice the blob's radius
  }
  return MeasuredBlobs(gray, false, options, std::move(coarse), roi, "marker");
}

}  // namespace

const char* DetectionStatusName(DetectionStatus status) {
  switch (status) {
    case DetectionStatus::kOk: return "ok";
    case DetectionStatus::kNotFound: return "not_found";
    case DetectionStatus::kUnreadable: return "unreadable";
    case DetectionStatus::kTooFewPoints: return "too_few_points";
    case DetectionStatus::kSizeMismatch: return "size_mismatch";
    case DetectionStatus::kUnsupported: return "unsupported";
    case DetectionStatus::kEstimationFailed: return "estimation_failed";
  }
  return "unknown";
}

Status DetectOptions::Validate() const {
  if (!(window_fraction > 0 && window_fraction < 0.5)) {
    return Status::Error("window_fraction must be in (0, 0.5) so windows stay inside the board");
  }
  if (min_window_px < 1) return Status::Error("min_window_px must be at least 1");
  return Status::Ok();
}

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
  cv::Mat gray;
  if (image.channels() == 1) {
    gray = image;
  } else {
    cv::cvtColor(image, gray, image.channels() == 4 ? cv::COLOR_BGRA2GRAY : cv::COLOR_BGR2GRAY);
  }
  try {
    if (target.type == TargetType::kCheckerboard) return DetectChessboard(gray, target, options);
    if (target.type == TargetType::kCircles || target.type == TargetType::kAsymmetricCircles) {
      return DetectCircleGrid(gray, target, options);
    }
    if (target.type == TargetType::kSquare) return DetectSquareMarkers(gray, target, options);
  } catch (const cv::Exception& e) {
    d.status = DetectionStatus::kNotFound;
    d.message = std::string("OpenCV: ") + e.err;
    return d;
  }
  d.status = DetectionStatus::kUnsupported;
  d.message = std::string("no detector for ") + TargetTypeName(target.type) + " targets yet";
  return d;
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
