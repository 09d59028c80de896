#include "p4pcal/target.h"

#include <cmath>
#include <sstream>
#include <utility>

namespace p4pcal {
namespace {

void Center(std::vector<Eigen::Vector2d>* points) {
  Eigen::Vector2d mean = Eigen::Vector2d::Zero();
  for (const auto& p : *points) mean += p;
  mean /= static_cast<double>(points->size());
  for (auto& p : *points) p -= mean;
}

Status CheckGrid(int cols, int rows, double pitch_mm) {
  if (cols < 2 || rows < 2) return Status::Error("a grid needs at least 2 columns and 2 rows");
  if (cols * rows < 4) return Status::Error("a grid needs at least 4 points");
  if (!std::isfinite(pitch_mm) || pitch_mm <= 0) {
    return Status::Error("pitch_mm must be positive and finite");
  }
  return Status::Ok();
}

// Row-major grid: point (row i, col j) at position(i, j).
template <typename Position>
PlanarTarget MakeGrid(TargetType type, int cols, int rows, double pitch_mm, bool centered,
                      Position position) {
  PlanarTarget target;
  target.type = type;
  target.cols = cols;
  target.rows = rows;
  target.pitch_mm = pitch_mm;
  for (int i = 0; i < rows; ++i) {
    for (int j = 0; j < cols; ++j) target.points_mm.push_back(position(i, j) * pitch_mm);
  }
  if (centered) Center(&target.points_mm);
  return target;
}

}  // namespace

const char* TargetTypeName(TargetType type) {
  switch (type) {
    case TargetType::kSquare: return "square";
    case TargetType::kCheckerboard: return "checkerboard";
    case TargetType::kCircles: return "circles";
    case TargetType::kAsymmetricCircles: return "acircles";
    case TargetType::kPoints: return "points";
  }
  return "points";
}

std::string PlanarTarget::Describe() const {
  std::ostringstream out;
  out << TargetTypeName(type);
  if (type == TargetType::kSquare) {
    out << ", side " << pitch_mm << " mm";
  } else if (type == TargetType::kPoints) {
    out << ", " << size() << " points";
  } else {
    out << " " << cols << "x" << rows << ", pitch " << pitch_mm << " mm";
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
  target.pitch_mm = side_mm;
  target.marker_diameter_mm = marker_diameter_mm;
  target.points_mm = {{-a, -a}, {a, -a}, {a, a}, {-a, a}};
  return target;
}

StatusOr<PlanarTarget> MakeCheckerboardTarget(int cols, int rows, double pitch_mm,
                                              bool centered) {
  if (Status s = CheckGrid(cols, rows, pitch_mm); !s.ok()) return s;
  return MakeGrid(TargetType::kCheckerboard, cols, rows, pitch_mm, centered,
                  [](int i, int j) { return Eigen::Vector2d(j, i); });
}

StatusOr<PlanarTarget> MakeCirclesTarget(int cols, int rows, double pitch_mm, bool centered) {
  if (Status s = CheckGrid(cols, rows, pitch_mm); !s.ok()) return s;
  return MakeGrid(TargetType::kCircles, cols, rows, pitch_mm, centered,
                  [](int i, int j) { return Eigen::Vector2d(j, i); });
}

StatusOr<PlanarTarget> MakeAsymmetricCirclesTarget(int cols, int rows, double pitch_mm,
                                                   bool centered) {
  if (Status s = CheckGrid(cols, rows, pitch_mm); !s.ok()) return s;
  return MakeGrid(TargetType::kAsymmetricCircles, cols, rows, pitch_mm, centered,
                  [](int i, int j) { return Eigen::Vector2d(2 * j + i % 2, i); });
}

StatusOr<PlanarTarget> MakePointsTarget(std::vector<Eigen::Vector2d> points_mm) {
  if (points_mm.size() < 4) return Status::Error("a target needs at least 4 points");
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

}  // namespace p4pcal
