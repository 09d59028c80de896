#include "p4pcal/closed_form.h"

#include <cmath>
#include <limits>
#include <string>

#include <ceres/jet.h>
#include <Eigen/Dense>

#include "p4pcal/attitude.h"
#include "p4pcal/io.h"

namespace p4pcal {
namespace {

template <typename T>
using Vec2 = Eigen::Matrix<T, 2, 1>;
template <typename T>
using Mat3 = Eigen::Matrix<T, 3, 3>;

// |v|, with a zero derivative at v = 0 (where sqrt's is infinite) so Jets stay finite when a
// point sits exactly at the centroid.
template <typename T>
T SafeNorm(const Vec2<T>& v) {
  using std::sqrt;
  const T squared = v.squaredNorm();
  return ScalarPart(squared) > 0.0 ? sqrt(squared) : T(0.0);
}

// Hartley normalisation: centroid to the origin, mean distance to sqrt(2).
template <typename T>
Mat3<T> NormalizingTransform(const std::vector<Vec2<T>>& points) {
  Vec2<T> mean = Vec2<T>::Zero();
  for (const auto& p : points) mean += p;
  mean /= T(static_cast<double>(points.size()));
  T mean_distance(0.0);
  for (const auto& p : points) mean_distance += SafeNorm<T>(p - mean);
  mean_distance /= T(static_cast<double>(points.size()));
  const T scale = T(std::sqrt(2.0)) / mean_distance;
  Mat3<T> transform = Mat3<T>::Identity();
  transform(0, 0) = scale;
  transform(1, 1) = scale;
  transform(0, 2) = -scale * mean(0);
  transform(1, 2) = -scale * mean(1);
  return transform;
}

template <typename T>
Vec2<T> Apply(const Mat3<T>& transform, const Vec2<T>& p) {
  return Vec2<T>(transform(0, 0) * p(0) + transform(0, 2), transform(1, 1) * p(1) + transform(1, 2));
}

template <typename T>
Mat3<T> InverseOfNormalizing(const Mat3<T>& transform) {
  Mat3<T> inverse = Mat3<T>::Identity();
  inverse(0, 0) = T(1.0) / transform(0, 0);
  inverse(1, 1) = T(1.0) / transform(1, 1);
  inverse(0, 2) = -transform(0, 2) / transform(0, 0);
  inverse(1, 2) = -transform(1, 2) / transform(1, 1);
  return inverse;
}

// The solver of closed_form.h for scalars or Jets: the least-squares solution of seed eq. 8 in
// normalised coordinates, mapped back, then scale, third column and (optionally) the nearest
// rotation. `condition_number` (if given) is that of the normalised design matrix.
template <typename T>
void Solve(ClosedFormVariant variant, const PlanarTarget& target,
           const std::vector<Vec2<T>>& normalized, Mat3<T>* rotation,
           Eigen::Matrix<T, 3, 1>* translation, double* condition_number) {
  const int n = target.size();
  std::vector<Vec2<T>> target_points(n);
  for (int i = 0; i < n; ++i) target_points[i] = target.points_mm[i].cast<T>();
  const Mat3<T> target_normalizing = NormalizingTransform(target_points);
  const Mat3<T> image_normalizing = NormalizingTransform(normalized);

  // Unknowns in the seed's order (r0, r1, r3, r4, r6, r7, Tx, Ty) / Tz, in normalised frames.
  Eigen::Matrix<T, Eigen::Dynamic, 8> a(2 * n, 8);
  Eigen::Matrix<T, Eigen::Dynamic, 1> b(2 * n);
  for (int i = 0; i < n; ++i) {
    const Vec2<T> u = Apply(target_normalizing, target_points[i]);
    const Vec2<T> k = Apply(image_normalizing, normalized[i]);
    a.row(2 * i) << u(0), u(1), T(0.0), T(0.0), -k(0) * u(0), -k(0) * u(1), T(1.0), T(0.0);
    a.row(2 * i + 1) << T(0.0), T(0.0), u(0), u(1), -k(1) * u(0), -k(1) * u(1), T(0.0), T(1.0);
    b(2 * i) = k(0);
    b(2 * i + 1) = k(1);
  }
  // Column-pivoted Householder QR; its R's diagonal ratio |r_00| / |r_77| estimates the
  // condition number of the design matrix (rank-revealing, within a modest factor of the
  // SVD's ratio), enough to tell a well-posed system (~10-1e3) from a degenerate one.
  const Eigen::ColPivHouseholderQR<Eigen::Matrix<T, Eigen::Dynamic, 8>> qr(a);
  if (condition_number != nullptr) {
    const double r_first = std::abs(ScalarPart(qr.matrixR()(0, 0)));
    const double r_last = std::abs(ScalarPart(qr.matrixR()(7, 7)));
    *condition_number = r_last > 0 ? r_first / r_last : std::numeric_limits<double>::infinity();
  }
  const Eigen::Matrix<T, 8, 1> h = qr.solve(b);
  Mat3<T> homography_normalized;
  homography_normalized << h(0), h(1), h(6), h(2), h(3), h(7), h(4), h(5), T(1.0);
  const Mat3<T> homography =
      InverseOfNormalizing(image_normalizing) * homography_normalized * target_normalizing;

  // homography ~ [r_col0, r_col1, t] up to a positive scale: its (3,3)-normalised form maps the
  // target centroid to depth ratio 1 > 0, the seed's choice of dividing by Tz for a centred
  // target.
  using std::sqrt;
  const Eigen::Matrix<T, 3, 1> c0 = homography.col(0), c1 = homography.col(1);
  const T scale = sqrt(c0.norm() * c1.norm());
  Mat3<T> m;
  m.col(0) = c0 / scale;
  m.col(1) = c1 / scale;
  m.col(2) = m.col(0).cross(m.col(1));  // seed eq. 10
  *translation = homography.col(2) / scale;
  *rotation = variant == ClosedFormVariant::kPaper ? m : NearestRotation(m);
}

}  // namespace

Status ClosedFormOptions::Validate() const {
  if (!(max_condition_number > 1.0)) return Status::Error("max_condition_number must be > 1");
  if (!(min_relative_separation > 0.0 && min_relative_separation < 1.0)) {
    return Status::Error("min_relative_separation must be in (0, 1)");
  }
  return Status::Ok();
}

StatusOr<ClosedFormSolution> SolveClosedForm(ClosedFormVariant variant,
                                             const PlanarTarget& target,
                                             const std::vector<Eigen::Vector2d>& normalized,
                                             const ClosedFormOptions& options) {
  if (Status s = options.Validate(); !s.ok()) return s;
  const int n = target.size();
  if (n < 4) {
    return Status::Error("need at least 4 target points, got " + std::to_string(n));
  }
  if (static_cast<int>(normalized.size()) != n) {
    return Status::Error("the target has " + std::to_string(n) + " points but " +
                         std::to_string(normalized.size()) + " image points were given");
  }
  for (int i = 0; i < n; ++i) {
    if (!target.points_mm[i].allFinite()) {
      return Status::Error("target point " + std::to_string(i + 1) + " is not finite");
    }
    if (!normalized[i].allFinite()) {
      return Status::Error("image point " + std::to_string(i + 1) + " is not finite");
    }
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
  const double min_separation = options.min_relative_separation * major;
  for (int i = 0; i < n; ++i) {
    for (int j = i + 1; j < n; ++j) {
      if ((target.points_mm[i] - target.points_mm[j]).norm() < min_separation) {
        return Status::Error("target points " + std::to_string(i + 1) + " and " +
                             std::to_string(j + 1) + " coincide");
      }
    }
  }
  if (minor < min_separation) {
    return Status::Error("target points are collinear (extent ratio " +
                         FormatNumber(minor / major, 6) + ")");
  }

  ClosedFormSolution solution;
  Solve(variant, target, normalized, &solution.rotation, &solution.translation_mm,
        &solution.condition_number);
  if (!(solution.condition_number <= options.max_condition_number) ||
      !solution.rotation.allFinite() || !solution.translation_mm.allFinite()) {
    return Status::Error("degenerate geometry: condition number " +
                         FormatNumber(solution.condition_number, 6) + " exceeds " +
                         FormatNumber(options.max_condition_number, 6) +
                         " (coincident or collinear image points, or a target seen edge-on)");
  }
  for (int i = 0; i < n; ++i) {
    const Eigen::Vector2d& p = target.points_mm[i];
    const double depth = solution.rotation.row(2).head<2>().dot(p) + solution.translation_mm(2);
    if (!(depth > 0)) {
      return Status::Error("target point " + std::to_string(i + 1) +
                           " is behind the camera in the solution (depth " +
                           FormatNumber(depth, 6) + " mm)");
    }
  }
  return solution;
}

Eigen::Matrix<double, 6, Eigen::Dynamic> ClosedFormSensitivity(
    ClosedFormVariant variant, const PlanarTarget& target,
    const std::vector<Eigen::Vector2d>& normalized) {
  // Forward-mode differentiation in chunks of kStride inputs.
  constexpr int kStride = 8;
  using Jet = ceres::Jet<double, kStride>;
  const int n = target.size();
  const int inputs = 2 * n;
  Eigen::Matrix<double, 6, Eigen::Dynamic> sensitivity(6, inputs);
  for (int start = 0; start < inputs; start += kStride) {
    std::vector<Vec2<Jet>> k(n);
    for (int i = 0; i < n; ++i) {
      for (int axis = 0; axis < 2; ++axis) {
        k[i](axis) = Jet(normalized[i](axis));
        const int input = 2 * i + axis;
        if (input >= start && input < start + kStride) k[i](axis).v(input - start) = 1.0;
      }
    }
    Mat3<Jet> rotation;
    Eigen::Matrix<Jet, 3, 1> translation;
    Solve(variant, target, k, &rotation, &translation, nullptr);
    const Eigen::Matrix<Jet, 3, 1> angles = AttitudeAnglesFromRotation(rotation);
    for (int d = 0; d < kStride && start + d < inputs; ++d) {
      for (int q = 0; q < 3; ++q) {
        sensitivity(q, start + d) = angles(q).v(d);
        sensitivity(3 + q, start + d) = translation(q).v(d);
      }
    }
  }
  return sensitivity;
}

}  // namespace p4pcal
