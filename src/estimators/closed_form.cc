// SPDX-License-Identifier: Apache-2.0
#include "p4pcal/estimators/closed_form.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <optional>
#include <string>
#include <utility>

#include <ceres/jet.h>
#include <Eigen/Dense>

#include "p4pcal/base/attitude.h"
#include "p4pcal/base/io.h"
#include "p4pcal/base/target.h"

namespace p4pcal {
namespace {

template <typename T>
using Mat3 = Eigen::Matrix<T, 3, 3>;

// Hartley normalisation: centroid to the origin, mean distance to sqrt(2): k' = s (k - c),
// returned as (s, c_x, c_y).
Eigen::Vector3d Normalization(const std::vector<Eigen::Vector2d>& points) {
  Eigen::Vector2d mean = Eigen::Vector2d::Zero();
  for (const auto& p : points) mean += p;
  mean /= static_cast<double>(points.size());
  double mean_distance = 0.0;
  for (const auto& p : points) mean_distance += (p - mean).norm();
  mean_distance /= static_cast<double>(points.size());
  return {std::sqrt(2.0) / mean_distance, mean(0), mean(1)};
}

// The rows of seed eq. 8 for one point: target point u (normalised), image point k, unknowns
// (r0, r1, r3, r4, r6, r7, Tx, Ty) / Tz in the seed's order.
void EquationRows(const Eigen::Vector2d& u, const Eigen::Vector2d& k, Eigen::Matrix<double, 8, 1>* row_x,
                  Eigen::Matrix<double, 8, 1>* row_y) {
  *row_x << u(0), u(1), 0.0, 0.0, -k(0) * u(0), -k(0) * u(1), 1.0, 0.0;
  *row_y << 0.0, 0.0, u(0), u(1), -k(1) * u(0), -k(1) * u(1), 0.0, 1.0;
}

using Vector8d = Eigen::Matrix<double, 8, 1>;

// The normal equations N h = r of seed eq. 8 over all points, from the rows' structure: with
// u = (x, y), k = (a, b), w = a^2 + b^2 and f = (x, y, 1) the rows are (x, y, 0, 0, -a x, -a y, 1, 0)
// and (0, 0, x, y, -b x, -b y, 0, 1). In the order X = (h0, h1, h6), Y = (h2, h3, h7),
// Z = (h4, h5) the x-rows touch X and Z only, the y-rows Y and Z only, so
//   N = [P 0 -Qa; 0 P -Qb; -Qa^T -Qb^T W],  P = sum f f^T (the same for both image axes),
//   Qa = sum a f (x, y), Qb = sum b f (x, y), W = sum w (x, y)^T (x, y),
//   r = (sum a f; sum b f; -sum w (x, y)),
// made of 22 sums of monomials (about twenty multiply-adds per point).
class NormalAccumulator {
 public:
  void Add(const Eigen::Vector2d& u, const Eigen::Vector2d& k) {
    const double x = u(0), y = u(1), a = k(0), b = k(1), w = a * a + b * b;
    const double xx = x * x, xy = x * y, yy = y * y;
    s_[0] += xx, s_[1] += xy, s_[2] += yy, s_[3] += x, s_[4] += y;
    s_[5] += a * xx, s_[6] += a * xy, s_[7] += a * yy, s_[8] += b * xx, s_[9] += b * xy, s_[10] += b * yy;
    s_[11] += w * xx, s_[12] += w * xy, s_[13] += w * yy, s_[14] += a * x, s_[15] += a * y;
    s_[16] += b * x, s_[17] += b * y, s_[18] += a, s_[19] += b, s_[20] += w * x, s_[21] += w * y;
    ++count_;
  }
  Eigen::Matrix3d P() const {
    Eigen::Matrix3d p;
    p << s_[0], s_[1], s_[3], s_[1], s_[2], s_[4], s_[3], s_[4], count_;
    return p;
  }
  // Qa and Qb side by side.
  Eigen::Matrix<double, 3, 4> Q() const {
    Eigen::Matrix<double, 3, 4> q;
    q << s_[5], s_[6], s_[8], s_[9], s_[6], s_[7], s_[9], s_[10], s_[14], s_[15], s_[16], s_[17];
    return q;
  }
  Eigen::Matrix2d W() const {
    Eigen::Matrix2d w;
    w << s_[11], s_[12], s_[12], s_[13];
    return w;
  }
  Vector8d R() const {
    Vector8d r;
    r << s_[14], s_[15], s_[16], s_[17], -s_[20], -s_[21], s_[18], s_[19];
    return r;
  }

 private:
  double s_[22] = {};
  double count_ = 0;
};

// N^-1 by block elimination of NormalAccumulator's structure: P inverted once (it serves both
// image axes), then the 2 x 2 Schur complement S = W - Qa^T P^-1 Qa - Qb^T P^-1 Qb inverted;
// both small inverses by their adjugates, so that a solve is products only. This is Gaussian
// elimination of N in the order (X, Y, Z); N is positive definite, so the order is stable. About
// a fifth of the work of the pivoted 8 x 8 LDL^T it replaced, which ignored the zero blocks
// (46 % of a `paper` Monte Carlo trial). A singular block leaves its inverse zero, and the
// condition estimate infinite.
class NormalSolver {
 public:
  explicit NormalSolver(const NormalAccumulator& sums) : q_(sums.Q()) {
    const Eigen::Matrix3d p = sums.P();
    Eigen::Matrix3d adjugate;
    adjugate(0, 0) = p(1, 1) * p(2, 2) - p(1, 2) * p(1, 2);
    adjugate(0, 1) = adjugate(1, 0) = p(0, 2) * p(1, 2) - p(0, 1) * p(2, 2);
    adjugate(0, 2) = adjugate(2, 0) = p(0, 1) * p(1, 2) - p(0, 2) * p(1, 1);
    adjugate(1, 1) = p(0, 0) * p(2, 2) - p(0, 2) * p(0, 2);
    adjugate(1, 2) = adjugate(2, 1) = p(0, 1) * p(0, 2) - p(0, 0) * p(1, 2);
    adjugate(2, 2) = p(0, 0) * p(1, 1) - p(0, 1) * p(0, 1);
    const double det_p = p(0, 0) * adjugate(0, 0) + p(0, 1) * adjugate(0, 1) + p(0, 2) * adjugate(0, 2);
    // The pivots of P's LDL^T pivoted on the largest remaining diagonal: the largest diagonal
    // p_ii, then the largest 2 x 2 minor containing it over p_ii (the next Schur complement's
    // diagonal), then det P over that minor.
    int i = 0;
    for (int k = 1; k < 3; ++k) i = p(k, k) > p(i, i) ? k : i;
    double minor = 0.0;
    for (int k = 0; k < 3; ++k) {
      if (k != i) minor = std::max(minor, adjugate(3 - i - k, 3 - i - k));  // the minor of rows {i, k}
    }
    pivots_ << p(i, i), minor / p(i, i), det_p / minor, 0.0, 0.0;
    p_inverse_ = Positive(pivots_.head<3>()) ? Eigen::Matrix3d(adjugate / det_p) : Eigen::Matrix3d::Zero();
    p_inverse_q_ = p_inverse_ * q_;
    const Eigen::Matrix2d s = sums.W() - q_.leftCols<2>().transpose() * p_inverse_q_.leftCols<2>() -
                              q_.rightCols<2>().transpose() * p_inverse_q_.rightCols<2>();
    const double det_s = s(0, 0) * s(1, 1) - s(0, 1) * s(1, 0);
    pivots_(3) = std::max(s(0, 0), s(1, 1));
    pivots_(4) = det_s / pivots_(3);
    s_inverse_ << s(1, 1), -s(0, 1), -s(1, 0), s(0, 0);
    s_inverse_ = Positive(pivots_) ? Eigen::Matrix2d(s_inverse_ / det_s) : Eigen::Matrix2d::Zero();
  }
  // sqrt(max / min) of the pivots of N's elimination (P's twice, then S's, each pivoted on its
  // largest remaining diagonal): for N = A^T A an estimate of cond(A) from below, as a pivoted
  // QR's |R_00 / R_77| is, enough to tell a well-posed system (~1-1e3) from a degenerate one (a
  // zero pivot: N singular).
  double ConditionEstimate() const {
    return Positive(pivots_) ? std::sqrt(pivots_.maxCoeff() / pivots_.minCoeff())
                             : std::numeric_limits<double>::infinity();
  }
  // N^-1 b, b in h's order.
  Vector8d Solve(const Vector8d& b) const {
    const Eigen::Vector3d y_x = p_inverse_ * Eigen::Vector3d(b(0), b(1), b(6));
    const Eigen::Vector3d y_y = p_inverse_ * Eigen::Vector3d(b(2), b(3), b(7));
    const Eigen::Vector2d z = s_inverse_ * (Eigen::Vector2d(b(4), b(5)) + q_.leftCols<2>().transpose() * y_x +
                                            q_.rightCols<2>().transpose() * y_y);
    const Eigen::Vector3d x = y_x + p_inverse_q_.leftCols<2>() * z;
    const Eigen::Vector3d y = y_y + p_inverse_q_.rightCols<2>() * z;
    Vector8d h;
    h << x(0), x(1), y(0), y(1), z(0), z(1), x(2), y(2);
    return h;
  }
  template <int C>
  Eigen::Matrix<double, 8, C> Solve(const Eigen::Matrix<double, 8, C>& b) const {
    Eigen::Matrix<double, 8, C> x;
    for (int c = 0; c < C; ++c) x.col(c) = Solve(Vector8d(b.col(c)));
    return x;
  }

 private:
  template <typename V>
  static bool Positive(const V& pivots) {
    return (pivots.array() > 0.0).all() && pivots.allFinite();
  }

  Eigen::Matrix<double, 3, 4> q_;            // Qa, Qb
  Eigen::Matrix3d p_inverse_;
  Eigen::Matrix<double, 3, 4> p_inverse_q_;  // P^-1 Qa, P^-1 Qb
  Eigen::Matrix2d s_inverse_;
  Eigen::Matrix<double, 5, 1> pivots_;       // P's three, S's two
};

// The homography of the unknowns h, image points in the frame of `image` (s, c): mapping the
// normalised target point u to k up to scale.
Eigen::Matrix3d HomographyOf(const Eigen::Matrix<double, 8, 1>& h) {
  Eigen::Matrix3d g;
  g << h(0), h(1), h(6), h(2), h(3), h(7), h(4), h(5), 1.0;
  return g;
}

// The least-squares solution of seed eq. 8 with both point sets normalised: G maps the
// normalised target point u to the raw normalized image coordinates k (up to scale). The
// image normalisation only rescales every residual by s (its rows' third element is
// unchanged), so G is also the least-squares solution in raw k, which the sensitivity uses.
// The 8 x 8 normal equations are accumulated without allocation and solved by block
// elimination (NormalSolver); when they are too ill-conditioned for that (cond(A) > 1e4,
// cond(A^T A) > 1e8: digits lost), the 2n x 8 system is solved again by column-pivoted QR.
struct LinearSolution {
  Eigen::Matrix3d image_from_target;  // G (raw k from normalised u)
  Eigen::Vector3d target_normalization;  // (s, c_x, c_y) of the target points
  double condition_number = 0.0;       // of the normalised design matrix A (an estimate)
};

LinearSolution SolveLinear(const PlanarTarget& target, const std::vector<Eigen::Vector2d>& normalized) {
  const int n = target.size();
  LinearSolution solution;
  solution.target_normalization = Normalization(target.points_mm);
  const Eigen::Vector3d image = Normalization(normalized);
  const Eigen::Vector3d& tn = solution.target_normalization;
  auto u_of = [&](int i) { return Eigen::Vector2d(tn(0) * (target.points_mm[i] - tn.tail<2>())); };
  auto k_of = [&](int i) { return Eigen::Vector2d(image(0) * (normalized[i] - image.tail<2>())); };
  NormalAccumulator accumulator;
  for (int i = 0; i < n; ++i) accumulator.Add(u_of(i), k_of(i));
  const NormalSolver solver(accumulator);
  solution.condition_number = solver.ConditionEstimate();
  Eigen::Matrix<double, 8, 1> h;
  if (solution.condition_number < 1e4) {
    h = solver.Solve(accumulator.R());
  } else {
    Eigen::Matrix<double, 8, 1> row_x, row_y;
    Eigen::Matrix<double, Eigen::Dynamic, 8> a(2 * n, 8);
    Eigen::VectorXd b(2 * n);
    for (int i = 0; i < n; ++i) {
      const Eigen::Vector2d k = k_of(i);
      EquationRows(u_of(i), k, &row_x, &row_y);
      a.row(2 * i) = row_x.transpose();
      a.row(2 * i + 1) = row_y.transpose();
      b.segment<2>(2 * i) = k;
    }
    const Eigen::ColPivHouseholderQR<Eigen::Matrix<double, Eigen::Dynamic, 8>> qr(a);
    const double r_first = std::abs(qr.matrixR()(0, 0)), r_last = std::abs(qr.matrixR()(7, 7));
    solution.condition_number = r_last > 0 ? r_first / r_last : std::numeric_limits<double>::infinity();
    h = qr.solve(b);
  }
  // G = T_image^-1 H_normalised: k = k'/s + c.
  Eigen::Matrix3d image_inverse = Eigen::Matrix3d::Identity();
  image_inverse(0, 0) = image_inverse(1, 1) = 1.0 / image(0);
  image_inverse(0, 2) = image(1);
  image_inverse(1, 2) = image(2);
  solution.image_from_target = image_inverse * HomographyOf(h);
  return solution;
}

// camera_from_target from G (for scalars or Jets): the homography mapped back to target
// millimetres, then the scale, third column and (optionally) the nearest rotation.
template <typename T>
void PoseFromHomography(ClosedFormVariant variant, const Mat3<T>& image_from_target,
                        const Eigen::Vector3d& target_normalization, Mat3<T>* rotation,
                        Eigen::Matrix<T, 3, 1>* translation) {
  Mat3<T> target_normalizing = Mat3<T>::Identity();
  target_normalizing(0, 0) = target_normalizing(1, 1) = T(target_normalization(0));
  target_normalizing(0, 2) = T(-target_normalization(0) * target_normalization(1));
  target_normalizing(1, 2) = T(-target_normalization(0) * target_normalization(2));
  const Mat3<T> homography = image_from_target * target_normalizing;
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
  if (Status s = CheckImagePointCount(target, normalized.size()); !s.ok()) return s;
  for (int i = 0; i < n; ++i) {
    if (!normalized[i].allFinite()) {
      return Status::Error("image point " + std::to_string(i + 1) + " is not finite");
    }
  }
  if (!options.target_checked) {
    if (Status s = CheckTargetGeometry(target, options.min_relative_separation); !s.ok()) return s;
  }
  const LinearSolution linear = SolveLinear(target, normalized);
  ClosedFormSolution solution;
  PoseFromHomography<double>(variant, linear.image_from_target, linear.target_normalization, &solution.camera_from_target.rotation,
                             &solution.camera_from_target.translation_mm);
  solution.condition_number = linear.condition_number;
  if (!(solution.condition_number <= options.max_condition_number) ||
      !solution.camera_from_target.rotation.allFinite() || !solution.camera_from_target.translation_mm.allFinite()) {
    return Status::Error("degenerate geometry: condition number " +
                         FormatNumber(solution.condition_number, 6) + " exceeds " +
                         FormatNumber(options.max_condition_number, 6) +
                         " (coincident or collinear image points, or a target seen edge-on)");
  }
  for (int i = 0; i < n; ++i) {
    const Eigen::Vector2d& p = target.points_mm[i];
    const double depth = solution.camera_from_target.rotation.row(2).head<2>().dot(p) + solution.camera_from_target.translation_mm(2);
    if (!(depth > 0)) {
      return Status::Error("target point " + std::to_string(i + 1) +
                           " is behind the camera in the solution (depth " +
                           FormatNumber(depth, 6) + " mm)");
    }
  }
  return solution;
}

Matrix6Xd ClosedFormSensitivity(ClosedFormVariant variant, const PlanarTarget& target,
                                const std::vector<Eigen::Vector2d>& normalized, const Eigen::Matrix3d& camera_from_frame) {
  // q = Phi(g) with g the 8 unknowns of G, which solves N g = sum_j a_j b_j in raw k
  // (SolveLinear). By the implicit-function theorem, with r_j = a_j . g - b_j and e = d a / d k
  // of one row, dg/dk = -N^-1 (e r + a (e . g - 1)) for that row's k: O(1) per point.
  const int n = target.size();
  const LinearSolution linear = SolveLinear(target, normalized);
  const Eigen::Matrix3d& g_matrix = linear.image_from_target;
  Eigen::Matrix<double, 8, 1> g;
  g << g_matrix(0, 0), g_matrix(0, 1), g_matrix(1, 0), g_matrix(1, 1), g_matrix(2, 0), g_matrix(2, 1),
      g_matrix(0, 2), g_matrix(1, 2);
  const Eigen::Vector3d& tn = linear.target_normalization;
  std::vector<Eigen::Vector2d> u(n);
  NormalAccumulator accumulator;
  for (int i = 0; i < n; ++i) {
    u[i] = tn(0) * (target.points_mm[i] - tn.tail<2>());
    accumulator.Add(u[i], normalized[i]);
  }
  const NormalSolver solver(accumulator);
  Eigen::Matrix<double, 8, 1> row_x, row_y;
  // d Phi / d g by forward-mode differentiation over the 8 unknowns.
  using Jet = ceres::Jet<double, 8>;
  Mat3<Jet> g_jet;
  g_jet << Jet(g(0), 0), Jet(g(1), 1), Jet(g(6), 6), Jet(g(2), 2), Jet(g(3), 3), Jet(g(7), 7), Jet(g(4), 4),
      Jet(g(5), 5), Jet(1.0);
  Mat3<Jet> rotation;
  Eigen::Matrix<Jet, 3, 1> translation;
  PoseFromHomography<Jet>(variant, g_jet, tn, &rotation, &translation);
  // Into the camera's frame (the identity's products are exact: a pinhole's numbers are unchanged).
  const Mat3<Jet> turn = camera_from_frame.cast<Jet>();
  rotation = (turn * rotation).eval();
  translation = (turn * translation).eval();
  const Eigen::Matrix<Jet, 3, 1> angles = AttitudeAnglesFromRotation(rotation);
  Eigen::Matrix<double, 6, 8> d_phi;
  for (int q = 0; q < 3; ++q) {
    d_phi.row(q) = angles(q).v.transpose();
    d_phi.row(3 + q) = translation(q).v.transpose();
  }
  // -dPhi/dg N^-1, once: each point then costs two 8-vectors.
  const Eigen::Matrix<double, 6, 8> response = -solver.Solve<6>(d_phi.transpose()).transpose();
  Matrix6Xd sensitivity(6, 2 * n);
  for (int i = 0; i < n; ++i) {
    EquationRows(u[i], normalized[i], &row_x, &row_y);
    for (int axis = 0; axis < 2; ++axis) {
      const Eigen::Matrix<double, 8, 1>& a = axis == 0 ? row_x : row_y;
      Eigen::Matrix<double, 8, 1> e = Eigen::Matrix<double, 8, 1>::Zero();
      e(4) = -u[i](0);
      e(5) = -u[i](1);
      const double r = a.dot(g) - normalized[i](axis);
      sensitivity.col(2 * i + axis) = response * (e * r + a * (e.dot(g) - 1.0));
    }
  }
  return sensitivity;
}

}  // namespace p4pcal
