// SPDX-License-Identifier: Apache-2.0
// The projection difference of two calibrations (projection_diff.h says the method).
#include "p4pcal/analysis/projection_diff.h"

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include <Eigen/Dense>
#include <Eigen/Geometry>

#include "p4pcal/base/camera.h"
#include "p4pcal/base/io.h"
#include "analysis/verdict_internal.h"
#include "base/statistics.h"

namespace p4pcal {

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

// The point A sees at pixel p (range along the ray; infinity: the unit direction), or NaN.
Eigen::Vector3d PointOf(const CameraProjection& a, const Eigen::Vector2d& p, double range_mm) {
  const StatusOr<Eigen::Vector3d> ray = a.Bearing(p);  // a fisheye's rays pass 90 deg
  if (!ray.ok()) return Eigen::Vector3d::Constant(kNaN);
  return std::isfinite(range_mm) ? Eigen::Vector3d(range_mm * *ray) : *ray;
}

// B's pixel of a point in B's frame minus p, or NaN where B does not image it.
Eigen::Vector2d Difference(const CameraProjection& b, const Eigen::Vector3d& x_b, const Eigen::Vector2d& p) {
  Eigen::Vector2d pixel;
  if (!b.Project(x_b, &pixel)) return Eigen::Vector2d::Constant(kNaN);
  return pixel - p;
}

// Whether B images the direction of x_b one to one: its pixel's bearing is x_b's. Beyond the
// radius where a distortion polynomial folds back, the formula still gives a pixel (1e21 px off
// for an opencv5 fit of a fisheye's field), which is not where the lens puts the point: such a
// cell is left out, as visibility.h leaves such points out. 1e-6 rad is 1e-3 px at 1000 px focal
// length, far above the bearing's Newton tolerance and far below any fold.
bool OneToOne(const CameraProjection& b, const Eigen::Vector3d& x_b) {
  Eigen::Vector2d pixel;
  if (!x_b.allFinite() || !b.Project(x_b, &pixel)) return false;
  const StatusOr<Eigen::Vector3d> back = b.Bearing(pixel);
  return back.ok() && (*back - x_b.normalized()).norm() <= 1e-6;
}

struct Transform {
  Eigen::Matrix3d rotation = Eigen::Matrix3d::Identity();
  Eigen::Vector3d translation = Eigen::Vector3d::Zero();
  Eigen::Vector3d Apply(const Eigen::Vector3d& x) const { return rotation * x + translation; }
  Transform Moved(const Eigen::Matrix<double, 6, 1>& step) const {
    Transform t = *this;
    const double angle = step.head<3>().norm();
    if (angle > 0) t.rotation = Eigen::AngleAxisd(angle, step.head<3>() / angle).toRotationMatrix() * rotation;
    t.translation += step.tail<3>();
    return t;
  }
};

// Gauss-Newton on the weighted squared differences over the cells (central differences).
Transform FitTransform(const CameraProjection& b, const std::vector<Eigen::Vector3d>& points,
                       const std::vector<Eigen::Vector2d>& pixels, const std::vector<double>& weights, bool translation) {
  Transform t;
  const int n = translation ? 6 : 3;
  for (int iteration = 0; iteration < 10; ++iteration) {
    Eigen::MatrixXd jtj = Eigen::MatrixXd::Zero(n, n);
    Eigen::VectorXd jtr = Eigen::VectorXd::Zero(n);
    for (size_t i = 0; i < points.size(); ++i) {
      if (!(weights[i] > 0)) continue;
      const Eigen::Vector2d d = Difference(b, t.Apply(points[i]), pixels[i]);
      if (!d.allFinite()) continue;
      Eigen::Matrix<double, 2, Eigen::Dynamic> j(2, n);
      for (int k = 0; k < n; ++k) {
        Eigen::Matrix<double, 6, 1> h = Eigen::Matrix<double, 6, 1>::Zero();
        h(k) = k < 3 ? 1e-7 : 1e-4;
        j.col(k) = (Difference(b, t.Moved(h).Apply(points[i]), pixels[i]) -
                    Difference(b, t.Moved(-h).Apply(points[i]), pixels[i])) / (2 * h(k));
      }
      if (!j.allFinite()) continue;
      jtj += weights[i] * j.transpose() * j;
      jtr += weights[i] * j.transpose() * d;
    }
    const Eigen::VectorXd step = -jtj.ldlt().solve(jtr);
    if (!step.allFinite()) break;
    Eigen::Matrix<double, 6, 1> full = Eigen::Matrix<double, 6, 1>::Zero();
    full.head(n) = step;
    t = t.Moved(full);
    if (step.head<3>().norm() < 1e-13 && (!translation || step.tail<3>().norm() < 1e-10)) break;
  }
  return t;
}

// The cells' differences at transform t, stacked (2 per cell; NaN where a cell cannot project).
Eigen::VectorXd Differences(const Intrinsics& a, const Intrinsics& b, const Transform& t,
                            const std::vector<Eigen::Vector2d>& pixels, double range_mm) {
  Eigen::VectorXd d(2 * pixels.size());
  const CameraProjection pa(a), pb(b);
  for (size_t i = 0; i < pixels.size(); ++i) d.segment<2>(2 * i) = Difference(pb, t.Apply(PointOf(pa, pixels[i], range_mm)), pixels[i]);
  return d;
}

// The intrinsics' share of the differences' uncertainty: G = d(differences) / d(the parameters of
// A, then of B, that have a variance), by central differences at 1e-3 of each one's sigma, and
// their covariance (A's and B's blocks; the calibrations are independent).
struct ParameterSensitivity {
  Eigen::MatrixXd g, covariance;
};

ParameterSensitivity Sensitivity(const Intrinsics& a, const Eigen::MatrixXd& ca, const Intrinsics& b,
                                 const Eigen::MatrixXd& cb, const Transform& t,
                                 const std::vector<Eigen::Vector2d>& pixels, double range_mm) {
  std::vector<std::pair<int, int>> columns;  // (calibration, parameter)
  for (int which = 0; which < 2; ++which) {
    const Eigen::MatrixXd& cov = which == 0 ? ca : cb;
    for (int k = 0; k < cov.rows(); ++k) {
      if (cov(k, k) > 0) columns.emplace_back(which, k);
    }
  }
  ParameterSensitivity s;
  s.g.resize(2 * pixels.size(), columns.size());
  s.covariance = Eigen::MatrixXd::Zero(columns.size(), columns.size());
  const Eigen::VectorXd parameters[2] = {CameraParameterVector(a), CameraParameterVector(b)};
  for (size_t c = 0; c < columns.size(); ++c) {
    const int which = columns[c].first, k = columns[c].second;  // not a structured binding: the lambda captures them
    const Eigen::MatrixXd& cov = which == 0 ? ca : cb;
    auto derivative = [&](double h) {
      Eigen::VectorXd side[2];
      for (int sign = 0; sign < 2; ++sign) {
        Intrinsics aa = a, bb = b;
        Eigen::VectorXd q = parameters[which];
        q(k) += sign == 0 ? h : -h;
        SetCameraParameterVector(q, which == 0 ? &aa : &bb);
        side[sign] = Differences(aa, bb, t, pixels, range_mm);
      }
      return Eigen::VectorXd((side[0] - side[1]) / (2 * h));
    };
    // A step of 1e-3 sigma can leave a model's field at the rim where a parameter is poorly
    // determined (an unobserved knot's sigma is the regularisation's, tens of pixels): those cells
    // again at 1e-6 sigma (the derivative of a smooth model, to ~1e-6 relative in double).
    s.g.col(c) = derivative(1e-3 * std::sqrt(cov(k, k)));
    if (!s.g.col(c).allFinite()) {
      const Eigen::VectorXd fine = derivative(1e-6 * std::sqrt(cov(k, k)));
      for (int r = 0; r < fine.size(); ++r) {
        if (!std::isfinite(s.g(r, c))) s.g(r, c) = fine(r);
      }
    }
    for (size_t e = 0; e < columns.size(); ++e) {
      if (columns[e].first == which) s.covariance(c, e) = cov(k, columns[e].second);
    }
  }
  return s;
}

// Each cell's 2 x 2 covariance of the difference. With `fit` (the fitted transform's Jacobian
// over the cells, and their weights) the parameters' effect is taken after the refit: the part
// of G the transform absorbs, J (J^T W J)^-1 J^T W G, is removed first.
std::vector<Eigen::Matrix2d> CellCovariances(ParameterSensitivity s, const Eigen::MatrixXd* fit_jacobian,
                                             const Eigen::VectorXd* weights) {
  std::vector<bool> unknown(s.g.rows() / 2, false);  // a cell a parameter's step takes out of a model's field
  for (int r = 0; r < s.g.rows(); ++r) {
    if (s.g.row(r).allFinite()) continue;
    unknown[r / 2] = true;
    s.g.row(r).setZero();  // out of the transform's refit too
  }
  if (fit_jacobian != nullptr) {
    const Eigen::MatrixXd wj = weights->asDiagonal() * *fit_jacobian;
    s.g -= *fit_jacobian * (fit_jacobian->transpose() * wj).ldlt().solve(wj.transpose() * s.g);
  }
  std::vector<Eigen::Matrix2d> c(s.g.rows() / 2);
  for (size_t i = 0; i < c.size(); ++i) {
    const Eigen::MatrixXd gi = s.g.middleRows(2 * i, 2);
    c[i] = unknown[i] ? Eigen::Matrix2d::Constant(kNaN) : Eigen::Matrix2d(gi * s.covariance * gi.transpose());
  }
  return c;
}

// The transform's Jacobian over the cells (rows as Differences, columns rotation then
// translation), zero where a cell cannot project.
Eigen::MatrixXd TransformJacobian(const Intrinsics& a, const Intrinsics& b, const Transform& t,
                                  const std::vector<Eigen::Vector2d>& pixels, double range_mm, int n) {
  Eigen::MatrixXd j(2 * pixels.size(), n);
  for (int k = 0; k < n; ++k) {
    Eigen::Matrix<double, 6, 1> h = Eigen::Matrix<double, 6, 1>::Zero();
    h(k) = k < 3 ? 1e-7 : 1e-4;
    j.col(k) = (Differences(a, b, t.Moved(h), pixels, range_mm) - Differences(a, b, t.Moved(-h), pixels, range_mm)) / (2 * h(k));
  }
  for (int r = 0; r < j.rows(); ++r) {
    if (!j.row(r).allFinite()) j.row(r).setZero();
  }
  return j;
}

}  // namespace

Status ProjectionDiffOptions::Validate() const {
  if (!(range_mm >= 0) || std::isinf(range_mm) || std::isnan(range_mm)) {
    return Status::Error("range_mm: must be >= 0 mm (0: infinity only)");
  }
  if (cols < 2 || rows < 2 || cols > 1000 || rows > 1000) return Status::Error("grid: 2..1000 cells per axis");
  if (!(max_sigmas > 0) || !std::isfinite(max_sigmas)) return Status::Error("max_sigmas: the consistency limit must be > 0 sigma");
  return Status::Ok();
}

namespace {

// The centres of a cols x rows grid of cells over the camera's image, row-major.
std::vector<Eigen::Vector2d> CellCentres(const Intrinsics& a, int cols, int rows) {
  std::vector<Eigen::Vector2d> centres;
  for (int r = 0; r < rows; ++r) {
    for (int c = 0; c < cols; ++c) centres.emplace_back((c + 0.5) * a.width_px / cols - 0.5, (r + 0.5) * a.height_px / rows - 0.5);
  }
  return centres;
}

void FillDifferences(const CameraProjection& pb, const Transform& t, const std::vector<Eigen::Vector3d>& points,
                     const std::vector<Eigen::Matrix2d>* after, ProjectionDiffMap* out);

// One map: the cells, the fitted transform, the differences and their uncertainty.
ProjectionDiffMap MakeMap(const Intrinsics& a, const Eigen::MatrixXd* ca, const Intrinsics& b,
                          const Eigen::MatrixXd* cb, double range_mm, const ProjectionDiffOptions& options) {
  ProjectionDiffMap map;
  map.range_mm = range_mm;
  map.cols = options.cols;
  map.rows = options.rows;
  map.pixels_px = CellCentres(a, map.cols, map.rows);
  const bool uncertain = ca != nullptr && cb != nullptr;
  std::vector<Eigen::Vector3d> points;
  const CameraProjection pa(a), pb(b);
  for (const Eigen::Vector2d& p : map.pixels_px) {
    points.push_back(PointOf(pa, p, range_mm));
    if (!OneToOne(pb, points.back())) points.back().setConstant(kNaN);  // B folds back there
  }
  // The fit's weights: 1 / variance before the fit (from the identity), else equal; 0 where the
  // cell's variance is unknown (CellCovariances).
  if (Cancelled(options.cancel)) return map;
  std::vector<Eigen::Matrix2d> before;
  if (uncertain) before = CellCovariances(Sensitivity(a, *ca, b, *cb, {}, map.pixels_px, range_mm), nullptr, nullptr);
  std::vector<double> weights;
  for (size_t i = 0; i < points.size(); ++i) {
    const bool known = !uncertain || before[i].allFinite();
    const double w = !points[i].allFinite() || !known ? 0.0 : uncertain ? 1.0 / std::max(1e-12, before[i].trace()) : 1.0;
    weights.push_back(std::isfinite(w) ? w : 0.0);
  }
  const bool translation = std::isfinite(range_mm);
  if (Cancelled(options.cancel)) return map;
  const Transform t = FitTransform(pb, points, map.pixels_px, weights, translation);
  if (Cancelled(options.cancel)) return map;
  map.b_from_a_rotation = t.rotation;
  map.b_from_a_translation_mm = t.translation;
  std::vector<Eigen::Matrix2d> after;
  if (uncertain) {
    const Eigen::MatrixXd j = TransformJacobian(a, b, t, map.pixels_px, range_mm, translation ? 6 : 3);
    Eigen::VectorXd w(2 * weights.size());
    for (size_t i = 0; i < weights.size(); ++i) w.segment<2>(2 * i).setConstant(weights[i]);
    after = CellCovariances(Sensitivity(a, *ca, b, *cb, t, map.pixels_px, range_mm), &j, &w);
  }
  FillDifferences(pb, t, points, uncertain ? &after : nullptr, &map);
  return map;
}

// The map's differences at the fitted transform, their sizes in px and, with the cells'
// covariances `after`, in sigma; the median, the largest and the 95th percentile.
void FillDifferences(const CameraProjection& pb, const Transform& t, const std::vector<Eigen::Vector3d>& points,
                     const std::vector<Eigen::Matrix2d>* after, ProjectionDiffMap* out) {
  ProjectionDiffMap& map = *out;
  std::vector<double> sizes, sigmas;
  for (size_t i = 0; i < points.size(); ++i) {
    const Eigen::Vector2d& p = map.pixels_px[i];
    const bool seen = points[i].allFinite() && OneToOne(pb, t.Apply(points[i]));
    const Eigen::Vector2d d = seen ? Difference(pb, t.Apply(points[i]), p) : Eigen::Vector2d::Constant(kNaN);
    map.difference_px.push_back(d);
    map.sigma_px.push_back(kNaN);
    map.sigmas.push_back(kNaN);
    if (!d.allFinite()) continue;
    sizes.push_back(d.norm());
    if (d.norm() > map.max_px) {
      map.max_px = d.norm();
      map.max_at_px = p;
    }
    if (after == nullptr || !(*after)[i].allFinite()) continue;  // no uncertainty: not judged
    const Eigen::Matrix2d c = (*after)[i] + 1e-18 * Eigen::Matrix2d::Identity();
    const Eigen::Vector2d u = d.norm() > 0 ? Eigen::Vector2d(d.normalized()) : Eigen::Vector2d(1, 0);
    map.sigma_px.back() = std::sqrt(u.dot(c * u));
    map.sigmas.back() = std::sqrt(d.dot(c.ldlt().solve(d)));
    sigmas.push_back(map.sigmas.back());
    if (!(map.sigmas.back() <= map.max_sigmas)) {
      map.max_sigmas = map.sigmas.back();
      map.max_sigmas_at_px = p;
    }
  }
  map.median_px = internal::Median(sizes);
  map.sigmas_p95 = internal::Percentile(sigmas, 0.95);
}

std::string Where(const ProjectionDiffMap& m) {
  return std::isfinite(m.range_mm) ? "at " + FormatNumber(m.range_mm, 4) + " mm" : "at infinity";
}

std::string MapSummary(const ProjectionDiffMap& m, const Intrinsics& a, bool uncertain) {
  std::string text = Where(m) + " the projections differ by " + FormatNumber(m.median_px, 2) + " px (median), " +
                     FormatNumber(m.max_px, 2) + " px at most, in the " + internal::ImageRegion(m.max_at_px, a.width_px, a.height_px);
  if (uncertain) {
    text += "; 95 % of the image within " + FormatNumber(m.sigmas_p95, 2) + " sigma (at most " +
            FormatNumber(m.max_sigmas, 2) + " sigma, in the " +
            internal::ImageRegion(m.max_sigmas_at_px, a.width_px, a.height_px) + ")";
  }
  return text;
}

}  // namespace

StatusOr<ProjectionDiff> DiffProjections(const Intrinsics& a, const Eigen::MatrixXd* a_covariance,
                                         const Intrinsics& b, const Eigen::MatrixXd* b_covariance,
                                         const ProjectionDiffOptions& options) {
  if (Status s = options.Validate(); !s.ok()) return s;
  if (Status s = a.Validate(); !s.ok()) return s.WithContext("A");
  if (Status s = b.Validate(); !s.ok()) return s.WithContext("B");
  if (a.width_px != b.width_px || a.height_px != b.height_px) {
    return Status::Error("the calibrations are of different image sizes: A " + std::to_string(a.width_px) + "x" +
                         std::to_string(a.height_px) + " px, B " + std::to_string(b.width_px) + "x" +
                         std::to_string(b.height_px) + " px");
  }
  ProjectionDiff diff;
  // A splined camera's covariance must span its knots (a camera file's 12 x 12 holds its core only,
  // which the calibration held): without them it has none.
  auto spanned = [](const Intrinsics& c, const Eigen::MatrixXd* m) {
    return m != nullptr && (!c.spline || m->rows() == kNumIntrinsicParameters + static_cast<int>(c.spline->knots.size())) ? m : nullptr;
  };
  a_covariance = spanned(a, a_covariance);
  b_covariance = spanned(b, b_covariance);
  // One side without a covariance (OpenCV's or mrcal's file): the other side's uncertainty alone.
  const Eigen::MatrixXd zero = Eigen::MatrixXd::Zero(1, 1);
  const char* missing = a_covariance == nullptr && b_covariance != nullptr   ? "A"
                        : b_covariance == nullptr && a_covariance != nullptr ? "B"
                                                                             : nullptr;
  if (missing != nullptr) (a_covariance == nullptr ? a_covariance : b_covariance) = &zero;
  diff.with_uncertainty = a_covariance != nullptr && b_covariance != nullptr;
  std::vector<double> ranges = {std::numeric_limits<double>::infinity()};
  if (options.range_mm > 0) ranges.insert(ranges.begin(), options.range_mm);
  std::string details;
  for (double range : ranges) {
    diff.maps.push_back(MakeMap(a, a_covariance, b, b_covariance, range, options));
    if (Cancelled(options.cancel)) return Status::Interrupted("diff: interrupted");
    const ProjectionDiffMap& m = diff.maps.back();
    if (m.median_px != m.median_px) return Status::Error("the calibrations share no cell where both project " + Where(m));
    if (diff.with_uncertainty && !(m.sigmas_p95 <= options.max_sigmas)) diff.consistent = false;
    details += (details.empty() ? "" : "; ") + MapSummary(m, a, diff.with_uncertainty);
  }
  if (!diff.with_uncertainty) {
    diff.summary = details + "; no covariance in either calibration: the significance is unknown";
  } else {
    diff.summary = std::string(diff.consistent ? "consistent within uncertainty (95 % of the image within " :
                                                 "the calibrations differ beyond their uncertainty (limit: 95 % of the image within ") +
                   FormatNumber(options.max_sigmas, 3) + " sigma): " + details;
    if (missing != nullptr) {
      diff.summary += std::string("; no covariance in ") + missing + ": " + (missing[0] == 'A' ? "B" : "A") +
                      "'s uncertainty alone is used";
    }
  }
  return diff;
}

}  // namespace p4pcal
