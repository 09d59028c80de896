// SPDX-License-Identifier: Apache-2.0
#include "p4pcal/base/target.h"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <optional>
#include <sstream>
#include <utility>

#include <Eigen/Dense>

#include "p4pcal/base/io.h"
#include "p4pcal/base/names.h"

namespace p4pcal {
namespace {

void Center(std::vector<Eigen::Vector2d>* points) {
  Eigen::Vector2d mean = Eigen::Vector2d::Zero();
  for (const auto& p : *points) mean += p;
  mean /= static_cast<double>(points->size());
  for (auto& p : *points) p -= mean;
}

Status CheckGrid(int cols, int rows, double spacing_mm) {
  if (cols < 2 || rows < 2) return Status::Error("a grid needs at least 2 columns and 2 rows");
  const long long points = static_cast<long long>(cols) * rows;
  if (points > kMaxTargetPoints) {
    return Status::Error(std::to_string(cols) + " x " + std::to_string(rows) + " = " + std::to_string(points) +
                         " points is more than the largest supported target (" + std::to_string(kMaxTargetPoints) +
                         " points)");
  }
  if (!std::isfinite(spacing_mm) || spacing_mm <= 0) {
    return Status::Error("grid spacing must be positive and finite");
  }
  return Status::Ok();
}

// Row-major grid: point (row i, col j) at position(i, j).
template <typename Position>
PlanarTarget MakeGrid(TargetType type, int cols, int rows, double spacing_mm, bool centered,
                      Position position) {
  PlanarTarget target;
  target.type = type;
  target.cols = cols;
  target.rows = rows;
  target.spacing_mm = spacing_mm;
  for (int i = 0; i < rows; ++i) {
    for (int j = 0; j < cols; ++j) target.points_mm.push_back(position(i, j) * spacing_mm);
  }
  if (centered) Center(&target.points_mm);
  return target;
}


// Target points closer than `separation` to another: the first such pair found (1-based), or
// none. The points sorted by cell of a grid `separation` wide: a close pair lies in the same or
// adjacent cells, found by three binary searches per point, O(n log n) for any target with
// one allocation (up to 16 points, all pairs).
std::optional<std::pair<int, int>> CoincidentPoints(const std::vector<Eigen::Vector2d>& points, double separation) {
  struct Cell {
    long long x, y;
    int index;
    bool operator<(const Cell& o) const { return x != o.x ? x < o.x : y < o.y; }
  };
  // Few points (the 4-point square): every pair directly, without allocating.
  if (points.size() <= 16) {
    for (size_t i = 0; i < points.size(); ++i) {
      for (size_t j = i + 1; j < points.size(); ++j) {
        if ((points[i] - points[j]).norm() < separation) return std::pair{static_cast<int>(i) + 1, static_cast<int>(j) + 1};
      }
    }
    return std::nullopt;
  }
  std::vector<Cell> cells(points.size());
  for (size_t i = 0; i < points.size(); ++i) {
    cells[i] = {static_cast<long long>(std::floor(points[i](0) / separation)),
                static_cast<long long>(std::floor(points[i](1) / separation)), static_cast<int>(i)};
  }
  std::sort(cells.begin(), cells.end());
  for (const Cell& c : cells) {
    for (long long dx = -1; dx <= 1; ++dx) {
      for (auto it = std::lower_bound(cells.begin(), cells.end(), Cell{c.x + dx, c.y - 1, 0});
           it != cells.end() && it->x == c.x + dx && it->y <= c.y + 1; ++it) {
        if (it->index > c.index && (points[it->index] - points[c.index]).norm() < separation) {
          return std::pair{c.index + 1, it->index + 1};
        }
      }
    }
  }
  return std::nullopt;
}

}  // namespace

constexpr NamedValue<TargetType> kTargetTypeNames[] = {
    {TargetType::kSquare, "square"},
    {TargetType::kCheckerboard, "checkerboard"},
    {TargetType::kCircles, "circles"},
    {TargetType::kAsymmetricCircles, "acircles"},
    {TargetType::kPoints, "points"},
    {TargetType::kCharuco, "charuco"},
    {TargetType::kAprilGrid, "aprilgrid"},
};

const char* TargetTypeName(TargetType value) { return NameOf(kTargetTypeNames, value); }

// "type": the key a target file names it by (target.type).
StatusOr<TargetType> ParseTargetType(const std::string& name) { return ParseName(kTargetTypeNames, name, "type"); }

double MarkerRadiusMm(const PlanarTarget& target) {
  switch (target.type) {
    case TargetType::kCircles:
    case TargetType::kAsymmetricCircles:
      return target.marker_diameter_mm > 0 ? target.marker_diameter_mm / 2 : target.spacing_mm / 4;
    case TargetType::kSquare:
      return target.marker_diameter_mm > 0 ? target.marker_diameter_mm / 2 : target.spacing_mm / 20;
    default:
      return 0.0;
  }
}

std::string PlanarTarget::Describe() const {
  std::ostringstream out;
  out << TargetTypeName(type);
  if (type == TargetType::kSquare) {
    out << ", side " << spacing_mm << " mm";
  } else if (type == TargetType::kPoints) {
    out << ", " << size() << " points";
  } else if (type == TargetType::kCharuco) {
    out << " " << board_cols << "x" << board_rows << " squares of " << spacing_mm << " mm, markers " << marker_mm
        << " mm, " << dictionary << (legacy_layout ? ", legacy layout" : "") << ", " << size() << " corners";
  } else if (type == TargetType::kAprilGrid) {
    out << " " << board_cols << "x" << board_rows << " tags of " << marker_mm << " mm, spacing " << tag_spacing_ratio
        << ", " << size() << " corners";
  } else {
    out << " " << cols << "x" << rows << ", pitch " << spacing_mm << " mm";
  }
  return out.str();
}

StatusOr<PlanarTarget> MakeSquareTarget(double side_mm, double marker_diameter_mm) {
  if (!std::isfinite(side_mm) || side_mm <= 0) {
    return Status::Error("side_mm must be positive and finite");
  }
  if (!std::isfinite(marker_diameter_mm) || marker_diameter_mm < 0) {
    return Status::Error("marker diameter must be non-negative and finite");
  }
  const double a = side_mm / 2.0;
  PlanarTarget target;
  target.type = TargetType::kSquare;
  target.spacing_mm = side_mm;
  target.marker_diameter_mm = marker_diameter_mm;
  target.points_mm = {{-a, -a}, {a, -a}, {a, a}, {-a, a}};
  return target;
}

StatusOr<PlanarTarget> MakeCheckerboardTarget(int cols, int rows, double spacing_mm,
                                              bool centered) {
  if (Status s = CheckGrid(cols, rows, spacing_mm); !s.ok()) return s;
  return MakeGrid(TargetType::kCheckerboard, cols, rows, spacing_mm, centered,
                  [](int i, int j) { return Eigen::Vector2d(j, i); });
}

StatusOr<PlanarTarget> MakeCirclesTarget(int cols, int rows, double spacing_mm, bool centered) {
  if (Status s = CheckGrid(cols, rows, spacing_mm); !s.ok()) return s;
  return MakeGrid(TargetType::kCircles, cols, rows, spacing_mm, centered,
                  [](int i, int j) { return Eigen::Vector2d(j, i); });
}

StatusOr<PlanarTarget> MakeAsymmetricCirclesTarget(int cols, int rows, double spacing_mm,
                                                   bool centered) {
  if (Status s = CheckGrid(cols, rows, spacing_mm); !s.ok()) return s;
  return MakeGrid(TargetType::kAsymmetricCircles, cols, rows, spacing_mm, centered,
                  [](int i, int j) { return Eigen::Vector2d(2 * j + i % 2, i); });
}

StatusOr<PlanarTarget> MakePointsTarget(std::vector<Eigen::Vector2d> points_mm) {
  if (points_mm.size() < 4) return Status::Error("a target needs at least 4 points");
  if (static_cast<long long>(points_mm.size()) > kMaxTargetPoints) {
    return Status::Error(std::to_string(points_mm.size()) + " points is more than the largest supported target (" +
                         std::to_string(kMaxTargetPoints) + " points)");
  }
  for (size_t i = 0; i < points_mm.size(); ++i) {
    if (!points_mm[i].allFinite()) {
      return Status::Error("target point " + std::to_string(i + 1) + " is not finite");
    }
  }
  PlanarTarget target;
  target.type = TargetType::kPoints;
  target.points_mm = std::move(points_mm);
  return target;
}

Status CheckTargetGeometry(const PlanarTarget& target, double min_relative_separation) {
  const int n = target.size();
  if (n < 4) return Status::Error("need at least 4 target points, got " + std::to_string(n));
  for (int i = 0; i < n; ++i) {
    if (!target.points_mm[i].allFinite()) return Status::Error("target point " + std::to_string(i + 1) + " is not finite");
  }
  // Target geometry: extent from the principal axes of the centred points.
  Eigen::Vector2d mean = Eigen::Vector2d::Zero();
  for (const auto& p : target.points_mm) mean += p;
  mean /= n;
  Eigen::Matrix2d scatter = Eigen::Matrix2d::Zero();
  for (const auto& p : target.points_mm) scatter += (p - mean) * (p - mean).transpose();
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d> principal(scatter / n);
  const double major = std::sqrt(std::max(principal.eigenvalues()(1), 0.0));
  const double minor = std::sqrt(std::max(principal.eigenvalues()(0), 0.0));
  if (!(major > 0)) return Status::Error("all target points coincide");
  const double min_separation = min_relative_separation * major;
  // Relative to the centroid, so that the grid's cell indices stay small.
  std::vector<Eigen::Vector2d> centred(n);
  for (int i = 0; i < n; ++i) centred[i] = target.points_mm[i] - mean;
  if (const auto pair = CoincidentPoints(centred, min_separation)) {
    return Status::Error("target points " + std::to_string(pair->first) + " and " + std::to_string(pair->second) +
                         " coincide");
  }
  if (minor < min_separation) {
    return Status::Error("target points are collinear (extent ratio " +
                         FormatNumber(minor / major, 6) + ")");
  }
  return Status::Ok();
}

StatusOr<PlanarTarget> SubTarget(const PlanarTarget& target, const std::vector<int>& ids) {
  std::vector<Eigen::Vector2d> points;
  std::vector<bool> seen(target.points_mm.size(), false);
  for (int id : ids) {
    if (id < 0 || id >= target.size()) {
      return Status::Error("point id " + std::to_string(id) + " is not on the target (ids 0.." + std::to_string(target.size() - 1) + ")");
    }
    if (seen[id]) return Status::Error("point id " + std::to_string(id) + " is given twice");
    seen[id] = true;
    points.push_back(target.points_mm[id]);
  }
  PlanarTarget sub;
  sub.type = TargetType::kPoints;
  sub.points_mm = std::move(points);
  sub.spacing_mm = target.spacing_mm;
  return sub;
}

Status CheckImagePointCount(const PlanarTarget& target, size_t n_image_points) {
  if (n_image_points == static_cast<size_t>(target.size())) return Status::Ok();
  return Status::Error("the target has " + std::to_string(target.size()) + " points but " +
                       std::to_string(n_image_points) + " image points were given");
}

}  // namespace p4pcal
