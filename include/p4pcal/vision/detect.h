// SPDX-License-Identifier: Apache-2.0
// Target detection in images: the pixels of a target's points, in the target's numbering.
//
// Checkerboards (inner corners, cols x rows): OpenCV's findChessboardCornersSB, or the classic
// findChessboardCorners followed by cornerSubPix with a window sized per corner from the
// local square size (a fraction of the distance to the nearest grid neighbour), so that no
// window reaches across the board's outer edge (one square beyond the outermost corners).
//
// Ordering: OpenCV returns a board's corners row by row but may start at either end (and, for
// a square board, run down the columns). p4pcal makes the order consistent: for square boards
// the target's axes are made right-handed in the image (x right, y down), and point 1 is the
// end of the sequence nearer the image's top-left corner (smaller x + y). A symmetric board
// seen from the front thus always gets the same numbering; its 180-degree twin pose is not
// distinguishable from the image and is not reported.
//
// Circle grids (dark disks on light; symmetric, or asymmetric in OpenCV's convention): the
// layout from cv::findCirclesGrid, then each centre measured by a grey-level centroid (the
// seed's "centroid method") or an ellipse fit to the sub-pixel iso-contour. The image of a
// circle's centre is not the centre of its image ellipse (perspective; OpenCV issue #7312):
// the pose-dependent offset is computed by projecting the circle's outline through the full
// camera model (CircleCentreBias, below) and added to the measured centres, iterating with the pose.
//
// The seed's square (light circular markers on a dark plate, section 4.3): bright blobs among
// clutter; of the convex quadrilaterals of blobs within 1.6x of one size, the one whose blobs
// are most alike and whose size best matches the side (when the marker diameter is known;
// otherwise the largest) is taken; numbered 1-4 from
// geometry: clockwise in the image (x right, y down) with point 1 the one nearest the
// top-left direction from their centre, which holds for in-plane rotations within +-45 deg.
#pragma once

#include <functional>
#include <string>
#include <utility>
#include <vector>

#include <Eigen/Core>
#include <opencv2/core.hpp>

#include "p4pcal/base/camera.h"
#include "p4pcal/base/error.h"
#include "p4pcal/base/option_fields.h"
#include "p4pcal/base/pose.h"
#include "p4pcal/base/run_control.h"
#include "p4pcal/base/target.h"
#include "p4pcal/vision/detection_status.h"

namespace p4pcal {

// kAuto: classic first, then SB. On the real set in data/opencv-chessboard-9x6-left the classic
// detector with per-corner windows fits its views to 0.15-0.23 px RMS against 0.20-0.36 px for
// findChessboardCornersSB (same camera file); SB finds boards the classic detector misses.
enum class ChessboardDetector { kAuto, kSectorBased, kClassic };
const char* ChessboardDetectorName(ChessboardDetector detector);  // auto, sb, classic
StatusOr<ChessboardDetector> ParseChessboardDetector(const std::string& name);

enum class CircleCentre { kCentroid, kEllipseFit };
const char* CircleCentreName(CircleCentre centre);  // centroid, ellipse_fit
StatusOr<CircleCentre> ParseCircleCentre(const std::string& name);

// How a detection's points were found and measured.
enum class DetectionMethod {
  kNone,         // nothing found
  kSectorBased,  // findChessboardCornersSB
  kClassic,      // findChessboardCorners, then cornerSubPix per corner
  kCentroid,     // circle and marker centres by grey-level centroid
  kEllipseFit,   // by an ellipse fit to the iso-contour
  kCharuco,      // coded targets: markers decoded, then their corners
  kAprilGrid,
  kCornersFile,  // read from a corners file (formats/corners_file.h)
};
const char* DetectionMethodName(DetectionMethod method);  // none, sb, classic, centroid, ellipse_fit, charuco, aprilgrid, corners_file

struct DetectOptions {
  ChessboardDetector detector = ChessboardDetector::kAuto;  // checkerboards
  // cornerSubPix half-window as a fraction of the local square size (classic detector). 0.3:
  // at 0.4 the outermost corner of the real view left02 (strong foreshortening) moved 2.3 px;
  // at 0.3 and below every corner is within 0.6 px of the sector-based detector's pose.
  double window_fraction = 0.3;
  int min_window_px = 2;
  // Ellipse fit by default: on rendered views (blur 0.7 px, noise 2 DN, 30-50 deg tilt) it is
  // 0.009 px RMS after the bias correction against 0.010-0.026 px for the centroid.
  CircleCentre circle_centre = CircleCentre::kEllipseFit;

  Status Validate() const;
};

// DetectOptions' fields as the CLI's flags and Python's keywords name them (option_fields.h).
const std::vector<OptionField<DetectOptions>>& DetectOptionFields();

struct Detection {
  DetectionStatus status = DetectionStatus::kNotFound;
  std::string message;
  // The points found: ids[k] (0-based target point id, ascending) is at pixels[k]. Whole-target
  // detectors (checkerboards, circle grids, the square) find every point, ids 0..n-1; coded
  // targets (ChArUco, AprilGrid) any subset.
  std::vector<int> ids;
  std::vector<Eigen::Vector2d> pixels;
  DetectionMethod method = DetectionMethod::kNone;
  // The reduced copy of the image the target was found in (its points then refined at full
  // resolution), px; 0: the image itself.
  int searched_cols = 0, searched_rows = 0;
  bool circles = false;                 // centres of circles: CircleCentreBias applies
  // Coded targets: markers decoded (those found by prediction included), and markers and points
  // dropped because they disagreed with the board's geometry.
  int markers_found = 0;
  int markers_predicted = 0;
  int dropped = 0;

  // The method's name, with the reduction searched: "sb on a 1024x768 reduction".
  std::string MethodText() const;
  // Every target point found, in target order (a detection made by hand with pixels and no ids,
  // one per target point, is taken as whole too).
  bool whole(int n_points) const {
    return static_cast<int>(ids.size()) == n_points || (ids.empty() && static_cast<int>(pixels.size()) == n_points);
  }
};

// One pixel per target point, in target order: the detection's, NaN where it has none (a whole
// detection without ids: its pixels as they are).
std::vector<Eigen::Vector2d> PixelsByTargetPoint(const Detection& detection, int n_points);

// Coded targets (ChArUco, AprilGrid): the markers by OpenCV's aruco detector (its 3 px threshold
// window; its 13 and 23 px windows too when a marker the found ones put in view is out of the
// prediction's reach, or fewer than 2 are found); where a marker the found ones put in view is
// still missing after the checks and predictions below, the quads it rejected read by p4pcal
// against the board's own markers (any rotation, within bits^2 / 10 cells, every other marker and
// rotation beyond that), and for an AprilGrid the same on the image with its dark parts thinned
// by a pixel (its tags and crossing squares touch at the tags' corners, and in a small or steep
// view blur joins them into one contour: OpenCV's readings there are not used, its quads are
// read by p4pcal on the image itself); each
// marker's corners refined (cornerSubPix with a window inside its border and surround, then the
// intersections of its four edges, each a line through sub-pixel edge points along the side);
// each marker checked against its decoded neighbours (the homography of each must put the other
// within a quarter of their distance; the largest agreeing group is kept, with every other group
// it connects); the board's missing markers predicted from at least two decoded neighbours and
// decoded at that place (the expected id, orientation and border, within bits^2 / 10 cells);
// then the points: ChArUco corners predicted from their two adjacent markers (both decoded, or
// the corner is not taken) and refined by cornerSubPix inside the markers' margins, AprilGrid
// points the tags' refined corners. A corner that cannot be refined is dropped, and so is a
// point that disagrees with where its neighbours within 1.5 pitches put it (a quadratic in the
// board's coordinates from 8 or more, which follows a fisheye's curve; else their homography;
// 0.5 px + 5 % of the pitch); `dropped` counts both. A marker id seen twice: kDuplicateIds, no
// points. Images over kMaxSearchPixels: markers on the reduction, points at full resolution.
//
// Detects `target` in an 8-bit grey or colour image.
Detection DetectTarget(const cv::Mat& image, const PlanarTarget& target,
                       const DetectOptions& options = {});

// The largest image DetectTargetInFile decodes: kMaxImagePixels (camera.h). PNG and JPEG headers
// are read first; other formats are decoded by OpenCV, whose own ceiling
// (OPENCV_IO_MAX_IMAGE_PIXELS, read once, when it decodes its first image) this sets to the same
// value unless the environment already sets it. The tool and the Python module call it first.
void LimitOpenCvImageSize();
// Every target is searched for in at most this many pixels (2^20, e.g. 1182 x 887): a larger
// image is reduced (area average) for the search, and the points found are then measured at full
// resolution (corner refinement, blob centres). The search's time so has a bound whatever the
// image, and the rest of detection is linear in the pixels (decoding, the reduction, the
// measurement's windows). On an image holding no target (uniform, or noise) it is at most a few
// seconds on this project's 2-core machine at 16384 x 16384 (docs/reliability.md has the figures;
// OpenCV's own chessboard call took 39 s on 1024 x 768 noise). A target must then be large
// enough to be found in the reduction: circles at least about 8 px across in it (16384 x 16384:
// 128 px in the image), a chessboard's squares a few px.
inline constexpr long long kMaxSearchPixels = 1ll << 20;

// Reads and decodes an image file (8-bit grey) and detects `target` in it. kUnreadable for a
// file that cannot be read or decoded (a truncated JPEG included; a PNG or JPEG whose header
// declares more than kMaxImagePixels, refused before decoding), kSizeMismatch when
// expected_width_px > 0 and the image is of another size (from the header when it says); the
// message says why. Nothing is thrown: an allocation that cannot be met (or any exception of a
// third-party library) is kFailed with its reason, so that a batch goes on.
Detection DetectTargetInFile(const std::string& path, const PlanarTarget& target,
                             const DetectOptions& options = {}, int expected_width_px = 0,
                             int expected_height_px = 0);

// An image file's (width, height) in px from its PNG or JPEG header, without decoding; an error
// naming the file for another format, or one that cannot be read.
StatusOr<std::pair<int, int>> ImageFileSize(const std::string& path);

// The same for many files on `run.threads` threads, one result per path in input order; progress
// after each image (run_control.h). `sizes`, when not null, receives each image's (width, height)
// (0, 0 when unreadable). With `run.cancel` set no further image is begun; the rest stay kNotFound.
std::vector<Detection> DetectTargetInFiles(const std::vector<std::string>& paths, const PlanarTarget& target,
                                           const DetectOptions& options, const RunControl& run = {},
                                           std::vector<std::pair<int, int>>* sizes = nullptr);

// The perspective bias of measured circle centres at `camera_from_target`: for each circle, the
// true image of its centre minus what the measurement method returns for the image of the
// whole disk (its area centroid, or the centre of the ellipse fitted to its outline), both
// through the full camera model. Add it to the measured centres.
StatusOr<std::vector<Eigen::Vector2d>> CircleCentreBias(const Intrinsics& camera, const PlanarTarget& target,
                                                        const Pose& camera_from_target, CircleCentre method);

}  // namespace p4pcal
