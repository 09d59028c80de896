// SPDX-License-Identifier: Apache-2.0
// The geometry a coded target's markers and points share (coded_markers.h): homographies, and
// corners refined by cornerSubPix and by their edges.
#include <algorithm>
#include <cmath>
#include <vector>

#include <Eigen/Dense>

#include <opencv2/imgproc.hpp>

#include "vision/coded_markers.h"

namespace p4pcal::internal {

cv::Point2f ToCv(const Eigen::Vector2d& p) { return cv::Point2f(static_cast<float>(p(0)), static_cast<float>(p(1))); }

namespace {

// Hartley's normalisation: the points centred and scaled to a mean distance of sqrt(2).
Eigen::Matrix3d Normalisation(const std::vector<cv::Point2f>& p) {
  Eigen::Vector2d mean = Eigen::Vector2d::Zero();
  for (const cv::Point2f& q : p) mean += Eigen::Vector2d(q.x, q.y);
  mean /= static_cast<double>(p.size());
  double spread = 0;
  for (const cv::Point2f& q : p) spread += (Eigen::Vector2d(q.x, q.y) - mean).norm();
  const double s = spread > 0 ? std::sqrt(2.0) * p.size() / spread : 1.0;
  Eigen::Matrix3d t;
  t << s, 0, -s * mean(0), 0, s, -s * mean(1), 0, 0, 1;
  return t;
}

}  // namespace

bool FitHomography(const std::vector<cv::Point2f>& from, const std::vector<cv::Point2f>& to, cv::Matx33d* h) {
  if (from.size() < 4 || from.size() != to.size()) return false;
  const Eigen::Matrix3d tf = Normalisation(from), tt = Normalisation(to);
  // In Hartley's coordinates the centroid of `from` is the origin, which the homography takes to
  // a finite point: h33 != 0, so h33 = 1 and the other eight are the linear least squares
  // solution (8 x 8 normal equations, a fifth of the 9 x 9 eigen-decomposition's cost).
  Eigen::Matrix<double, 8, 8> ata = Eigen::Matrix<double, 8, 8>::Zero();
  Eigen::Matrix<double, 8, 1> atb = Eigen::Matrix<double, 8, 1>::Zero();
  for (size_t i = 0; i < from.size(); ++i) {
    const Eigen::Vector3d x = tf * Eigen::Vector3d(from[i].x, from[i].y, 1);
    const Eigen::Vector3d y = tt * Eigen::Vector3d(to[i].x, to[i].y, 1);
    Eigen::Matrix<double, 2, 8> a;
    a << x(0), x(1), 1, 0, 0, 0, -y(0) * x(0), -y(0) * x(1),  //
        0, 0, 0, x(0), x(1), 1, -y(1) * x(0), -y(1) * x(1);
    ata += a.transpose() * a;
    atb += a.transpose() * Eigen::Vector2d(y(0), y(1));
  }
  const Eigen::LDLT<Eigen::Matrix<double, 8, 8>> ldlt(ata);
  // A degenerate configuration (collinear points, coincident ones) leaves the equations singular.
  if (ldlt.info() != Eigen::Success || !(ldlt.rcond() > 1e-10)) return false;
  const Eigen::Matrix<double, 8, 1> v = ldlt.solve(atb);
  Eigen::Matrix3d hn;
  hn << v(0), v(1), v(2), v(3), v(4), v(5), v(6), v(7), 1.0;
  const Eigen::Matrix3d m = tt.inverse() * hn * tf;
  if (!m.allFinite() || std::abs(m(2, 2)) < 1e-12) return false;
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 3; ++c) (*h)(r, c) = m(r, c) / m(2, 2);
  }
  return true;
}

cv::Point2f Apply(const cv::Matx33d& h, const cv::Point2f& p) {
  const cv::Vec3d q = h * cv::Vec3d(p.x, p.y, 1.0);
  return cv::Point2f(static_cast<float>(q[0] / q[2]), static_cast<float>(q[1] / q[2]));
}

int HalfWindow(double distance_px, double fraction, const DetectOptions& options) {
  // (A distance from a point near the horizon can be huge or not finite: no window then.)
  if (!std::isfinite(distance_px)) return options.min_window_px;
  return std::max(options.min_window_px, static_cast<int>(std::min(fraction * distance_px, 1e4)));
}

bool Refine(const cv::Mat& gray, int half, cv::Point2f* p) {
  const cv::Point2f start = *p;
  if (!std::isfinite(start.x) || !std::isfinite(start.y)) return false;
  if (start.x < half + 1 || start.y < half + 1 || start.x > gray.cols - half - 2 || start.y > gray.rows - half - 2) return false;
  std::vector<cv::Point2f> one = {start};
  cv::cornerSubPix(gray, one, cv::Size(half, half), cv::Size(-1, -1),
                   cv::TermCriteria(cv::TermCriteria::EPS + cv::TermCriteria::COUNT, 50, 1e-4));
  // cornerSubPix leaves a point where its window holds no corner (the gradients' matrix is
  // singular): not moved at all is not refined.
  const double moved = cv::norm(one[0] - start);
  if (!(moved <= half) || moved == 0) return false;
  *p = one[0];
  return true;
}

double QuadWindowFraction(const PlanarTarget& t, const MarkerCodebook& codes) {
  const double border = static_cast<double>(codes.border_bits) / codes.cells();
  const double surround = (t.type == TargetType::kAprilGrid ? t.tag_spacing_ratio * t.marker_mm
                                                            : (t.spacing_mm - t.marker_mm) / 2) / t.marker_mm;
  return 0.8 * std::min(border, surround);
}

double CellHeight(const cv::Point2f& u, const cv::Point2f& v) {
  const double area = std::abs(static_cast<double>(u.x) * v.y - static_cast<double>(u.y) * v.x);
  return area / std::max({cv::norm(u), cv::norm(v), 1e-9});
}

namespace {

// Corner k's half-window in quad q: `fraction` of the marker's height there.
int QuadCornerWindow(const Quad& q, int k, double fraction, const DetectOptions& options) {
  return HalfWindow(CellHeight(q[(k + 1) % 4] - q[k], q[(k + 3) % 4] - q[k]), fraction, options);
}

}  // namespace

Quad RefineQuad(const cv::Mat& image, const Quad& q, double fraction, const DetectOptions& options,
                std::array<bool, 4>* refined) {
  Quad out = q;
  double height = 1e30;
  for (int k = 0; k < 4; ++k) {
    cv::Point2f p = q[k];
    (*refined)[k] = Refine(image, QuadCornerWindow(q, k, fraction, options), &p);
    if ((*refined)[k]) out[k] = p;
    height = std::min(height, CellHeight(q[(k + 1) % 4] - q[k], q[(k + 3) % 4] - q[k]));
  }
  // Then the edges' intersections, searched for within most of the corner window's reach.
  RefineMarkerEdges(image, std::clamp(0.6 * fraction * height, 1.0, 3.0), &out, refined);
  return out;
}

}  // namespace p4pcal::internal
