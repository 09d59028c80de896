// SPDX-License-Identifier: Apache-2.0
// Planar targets: numbered points in the target's Z = 0 plane, in mm (or the target's length
// unit). Point i of the list is target point number i + 1; its id (detections, corners files,
// overlays) is i, as OpenCV numbers ChArUco corners and Kalibr numbers AprilGrid corners.
#pragma once

#include <array>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "p4pcal/base/error.h"

namespace p4pcal {

enum class TargetType { kSquare, kCheckerboard, kCircles, kAsymmetricCircles, kPoints, kCharuco, kAprilGrid };

// A coded marker of a ChArUco board or an AprilGrid (coded_target.h): its id in the target's
// dictionary and its outer corners in the target plane, in the order OpenCV's marker detector
// returns them (the marker image's top-left, top-right, bottom-right, bottom-left as drawn).
struct TargetMarker {
  int id = 0;
  std::array<Eigen::Vector2d, 4> corners_mm;
};

// The largest target p4pcal supports, in points: every constructor and reader refuses more
// (the first-order budget's cost grows with the square of the count).
inline constexpr long long kMaxTargetPoints = 10000;

struct PlanarTarget {
  TargetType type = TargetType::kPoints;
  std::vector<Eigen::Vector2d> points_mm;  // (X, Y) in the target plane; Z = 0
  int cols = 0, rows = 0;                  // grids only
  double spacing_mm = 0.0;                 // point spacing of a grid (a design's pitch_mm); the side for kSquare
  double marker_diameter_mm = 0.0;         // circles and the square's markers; 0 if unknown
  // Coded targets (coded_target.h) only: squares (ChArUco) or tags (AprilGrid) across and down,
  // the side of a marker or tag (its outer black edge), the dictionary (OpenCV's name), the
  // marker's black border in bits, Kalibr's tagSpacing, the ChArUco colouring, the markers.
  int board_cols = 0, board_rows = 0;
  double marker_mm = 0.0;
  std::string dictionary;
  int marker_border_bits = 1;
  double tag_spacing_ratio = 0.0;
  bool legacy_layout = false;
  std::vector<TargetMarker> markers;

  int size() const { return static_cast<int>(points_mm.size()); }
  // Coded targets: a view may show any subset of the points (partial views); the other targets
  // are detected whole or not at all.
  bool coded() const { return !markers.empty(); }
  // A short human-readable description, e.g. "checkerboard 9x6, pitch 25 mm".
  std::string Describe() const;
};

// The seed's 4-point square (Table 1): 1 (-a,-a), 2 (+a,-a), 3 (+a,+a), 4 (-a,+a), a = side/2.
StatusOr<PlanarTarget> MakeSquareTarget(double side_mm, double marker_diameter_mm = 0.0);

// Grids in OpenCV's point order (row-major: point (row i, col j) is number i * cols + j + 1).
// Checkerboard inner corners and symmetric circles at (j * pitch, i * pitch); asymmetric
// circles at ((2 j + i mod 2) * pitch, i * pitch), as OpenCV's calibration sample. With
// `centered` the grid is shifted so that its points' centroid is the target origin.
StatusOr<PlanarTarget> MakeCheckerboardTarget(int cols, int rows, double spacing_mm,
                                              bool centered = true);
StatusOr<PlanarTarget> MakeCirclesTarget(int cols, int rows, double spacing_mm,
                                         bool centered = true);
StatusOr<PlanarTarget> MakeAsymmetricCirclesTarget(int cols, int rows, double spacing_mm,
                                                   bool centered = true);
// Arbitrary points, taken as given (not re-centred). At least 4, all finite.
StatusOr<PlanarTarget> MakePointsTarget(std::vector<Eigen::Vector2d> points_mm);

const char* TargetTypeName(TargetType type);  // square, checkerboard, circles, acircles, points, charuco, aprilgrid
StatusOr<TargetType> ParseTargetType(const std::string& name);

// The radius of a circle-grid circle or of the square's markers, mm: half marker_diameter_mm,
// or by default a quarter of the pitch (grids) or a twentieth of the side (square). 0 for
// checkerboards and point lists.
double MarkerRadiusMm(const PlanarTarget& target);

// The target's own geometry, as every closed-form solve checks it unless told it
// is checked (closed_form.h): at least 4
// finite points, none coinciding with another and not all collinear (relative to its extent).
Status CheckTargetGeometry(const PlanarTarget& target, double min_relative_separation = 1e-6);

// The points `ids` (0-based, each at most once) of `target` as a kPoints target in that order:
// what a partial view's pose is estimated on. An error names an id outside the target.
StatusOr<PlanarTarget> SubTarget(const PlanarTarget& target, const std::vector<int>& ids);

// One image point per target point: an error naming both counts otherwise.
Status CheckImagePointCount(const PlanarTarget& target, size_t n_image_points);

}  // namespace p4pcal
