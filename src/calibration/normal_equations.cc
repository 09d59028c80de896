// SPDX-License-Identifier: Apache-2.0
// The normal equations in Schur form, and from them every covariance of a calibration (calibrate.h).
#include "calibration/calibrate_internal.h"

#include <algorithm>
#include <cmath>
#include <functional>
#include <memory>
#include <numeric>
#include <set>
#include <string>
#include <thread>
#include <vector>

#include <Eigen/Dense>

#include "p4pcal/base/camera.h"
#include "p4pcal/base/io.h"
#include "p4pcal/base/pose.h"
#include "p4pcal/calibration/calibrate.h"

namespace p4pcal::internal {

// The global parameters g of the covariance: the free intrinsics, then the warp when fitted.
std::vector<int> GlobalColumns(const Problem& problem) {
  std::vector<int> columns;
  for (int i = 0; i < kIntr; ++i) {
    if (problem.free[i]) columns.push_back(i);
  }
  if (problem.board_warp) columns.insert(columns.end(), {kIntr, kIntr + 1});
  for (int k = 0; k < problem.NumKnots(); ++k) columns.push_back(kIntr + kWarp + k);
  return columns;
}

std::string ColumnName(int column, LensModel lens, int nx) {
  if (column < kIntr) return IntrinsicParameterName(column, lens);
  if (column < kIntr + kWarp) return column == kIntr ? "warp_x" : "warp_y";
  SplinedModel grid;
  grid.nx = nx;
  return grid.KnotName(column - kIntr - kWarp);
}

Eigen::MatrixXd GlobalJacobian(const ViewJacobian& j, const std::vector<int>& columns) {
  Eigen::MatrixXd jg(j.residuals.size(), columns.size());
  for (size_t c = 0; c < columns.size(); ++c) {
    const int column = columns[c];
    jg.col(c) = column < kIntr           ? Eigen::VectorXd(j.intrinsics.col(column))
                : column < kIntr + kWarp ? Eigen::VectorXd(j.warp.col(column - kIntr))
                                         : Eigen::VectorXd(j.knots.col(column - kIntr - kWarp));
  }
  return jg;
}

std::vector<Eigen::Matrix2d> SplineRegularization(const SplinedModel& model) {
  constexpr double kRadial = 0.01, kTangential = 0.1;  // mrcal's 0.1 px / 10 and ten times that across
  std::vector<Eigen::Matrix2d> blocks;
  for (int iy = 0; iy < model.ny; ++iy) {
    for (int ix = 0; ix < model.nx; ++ix) {
      Eigen::Vector2d radial(2 * ix - model.nx + 1, 2 * iy - model.ny + 1);
      const bool centre = radial.squaredNorm() == 0;
      radial = centre ? Eigen::Vector2d(1, 0) : Eigen::Vector2d(radial.normalized());
      const double across = centre ? kRadial : kTangential;
      Eigen::Matrix2d b;
      b.row(0) = kRadial * radial.transpose();
      b.row(1) = across * Eigen::Vector2d(radial(1), -radial(0)).transpose();
      blocks.push_back(b);
    }
  }
  return blocks;
}

std::vector<KnotRegularization> KnotRegularizationsOf(const SplinedModel& model, int first_column) {
  std::vector<KnotRegularization> out;
  const std::vector<Eigen::Matrix2d> blocks = SplineRegularization(model);
  for (size_t k = 0; k < blocks.size(); ++k) {
    out.push_back({first_column + 2 * static_cast<int>(k), blocks[k].transpose() * blocks[k]});
  }
  return out;
}

namespace {

// A splined lens's regularisation added to U and S (its rows touch the knots' columns, last in g);
// returns its blocks (none for any other lens).
std::vector<KnotRegularization> AddRegularization(const Problem& problem, Normal* normal) {
  if (problem.NumKnots() == 0) return {};
  const int first = static_cast<int>(normal->columns.size()) - problem.NumKnots();
  const std::vector<KnotRegularization> out = KnotRegularizationsOf(problem.spline, first);
  for (size_t knot = 0; knot < out.size(); ++knot) {
    const int c = out[knot].column;
    normal->u.block<2, 2>(c, c) += out[knot].information;
    normal->schur.block<2, 2>(c, c) += out[knot].information;
    const Eigen::Map<const Eigen::Vector2d> correction(&problem.knots[2 * knot]);
    normal->regularization_ssr += correction.dot(out[knot].information * correction);
  }
  return out;
}

// One view's share of U and S, and its W: the products over the columns the view touches (a
// splined lens's view sees a patch of the knots), the same sums at t^2 instead of g^2 per row.
void AccumulateView(const Eigen::MatrixXd& jg, const Eigen::Matrix<double, Eigen::Dynamic, kPose, Eigen::RowMajor>& pose,
                    const Eigen::Matrix<double, 6, 6>& vi, Normal* normal) {
  std::vector<int> touched;
  for (int c = 0; c < jg.cols(); ++c) {
    if (jg.col(c).squaredNorm() > 0) touched.push_back(c);
  }
  const Eigen::MatrixXd jt = jg(Eigen::all, touched), wt = jt.transpose() * pose, jtj = jt.transpose() * jt;
  normal->u(touched, touched) += jtj;
  normal->schur(touched, touched) += jtj - wt * vi * wt.transpose();
  Eigen::MatrixXd w = Eigen::MatrixXd::Zero(jg.cols(), kPose);
  w(touched, Eigen::all) = wt;
  normal->w.push_back(w);
}

// The largest eigenvalue of symmetric positive semi-definite m, and its eigenvector: power
// iteration until the Rayleigh quotient settles to 1e-9 (or 500 steps).
double LargestEigenvalue(const Eigen::MatrixXd& m, Eigen::VectorXd* vector) {
  Eigen::VectorXd x = Eigen::VectorXd::LinSpaced(m.rows(), 1.0, 2.0).normalized();
  double lambda = 0;
  for (int step = 0; step < 500; ++step) {
    const Eigen::VectorXd y = m * x;
    const double next = x.dot(y);
    x = y.normalized();
    if (std::abs(next - lambda) <= 1e-9 * std::abs(next)) break;
    lambda = next;
  }
  *vector = x;
  return x.dot(m * x);
}

}  // namespace

Observability Observe(const Eigen::MatrixXd& correlation) {
  constexpr double kFloor = 1e-13;
  const int g = static_cast<int>(correlation.rows());
  Observability o;
  if (g > 64) {
    const Eigen::LLT<Eigen::MatrixXd> llt(correlation);
    if (llt.info() == Eigen::Success) {
      Eigen::MatrixXd inverse = llt.solve(Eigen::MatrixXd::Identity(g, g));
      inverse = 0.5 * (inverse + inverse.transpose());
      Eigen::VectorXd largest;
      const double lambda_max = LargestEigenvalue(correlation, &largest);
      const double lambda_min = 1.0 / LargestEigenvalue(inverse, &o.weakest);
      o.conditioning = lambda_min / lambda_max;
      o.determined = inverse.allFinite() && o.conditioning > kFloor;
      o.inverse = std::move(inverse);
      if (o.determined) return o;
    }
  }
  const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eigen(correlation);
  o.weakest = eigen.eigenvectors().col(0);
  o.conditioning = eigen.eigenvalues()(0) / eigen.eigenvalues()(g - 1);
  o.determined = eigen.info() == Eigen::Success && o.conditioning > kFloor;
  o.inverse.resize(0, 0);
  return o;
}

double RegularizedShare(const Eigen::MatrixXd& inverse, const std::vector<KnotRegularization>& regularization) {
  const int g = static_cast<int>(inverse.rows());
  Eigen::MatrixXd m = Eigen::MatrixXd::Zero(g, g);  // S^-1 R, nonzero in R's columns
  for (const KnotRegularization& r : regularization) m.middleCols<2>(r.column) = inverse.middleCols<2>(r.column) * r.information;
  return m.cwiseProduct(m.transpose()).sum();
}

StatusOr<Normal> BuildNormal(const Problem& problem) {
  Normal normal;
  normal.columns = GlobalColumns(problem);
  const int g = static_cast<int>(normal.columns.size());
  normal.u = Eigen::MatrixXd::Zero(g, g);
  normal.schur = Eigen::MatrixXd::Zero(g, g);
  ViewJacobian j;
  for (size_t v = 0; v < problem.points.size(); ++v) {
    if (!Linearize(problem, v, &j)) {
      return Status::Error("a target point is behind the camera in view " + std::to_string(problem.view[v] + 1));
    }
    const Eigen::MatrixXd jg = GlobalJacobian(j, normal.columns);
    const Eigen::Matrix<double, 6, 6> vv = j.pose.transpose() * j.pose;
    Eigen::Matrix<double, 6, 6> vi = vv.inverse();
    if (!vi.allFinite()) return Status::Error("the pose of view " + std::to_string(problem.view[v] + 1) + " is not determined");
    AccumulateView(jg, j.pose, vi, &normal);
    normal.v_inverse.push_back(vi);
    normal.ssr += j.residuals.squaredNorm();
  }
  const std::vector<KnotRegularization> regularization = AddRegularization(problem, &normal);
  // Observability: S in correlation form (unit diagonal); an eigenvalue below 1e-13 of the
  // largest is a direction the data do not determine. Exactly degenerate sets (every view
  // parallel to the image plane: focal length against distance) leave rounding, ~1e-16;
  // determined but strongly correlated sets stay far above: the real 9x6 set gives 7e-4 with
  // opencv5 and 2.5e-10 with opencv8 (numerator and denominator of the rational model nearly
  // cancel), a 100-degree synthetic lens with opencv8 7e-11.
  // A zero diagonal: the poses take up every effect of that parameter (views that are exact
  // similarity images of the board leave cx and cy so).
  const Eigen::VectorXd d = normal.schur.diagonal();
  for (int c = 0; c < g; ++c) {
    if (!(d(c) > 0)) {
      return Status::Undetermined(std::string(kUndeterminedViews) + ": the views do not determine " +
                                  ColumnName(normal.columns[c], problem.lens, problem.spline.nx) +
                                  " (the views' poses take up all of its effect): " + kTiltAdvice);
    }
  }
  const Eigen::VectorXd scale = d.cwiseSqrt().cwiseInverse();
  const Observability o = Observe(scale.asDiagonal() * normal.schur * scale.asDiagonal());
  if (!o.determined) {
    std::string names;
    for (int c = 0; c < g; ++c) {
      if (std::abs(o.weakest(c)) > 0.25) names += (names.empty() ? "" : ", ") + ColumnName(normal.columns[c], problem.lens, problem.spline.nx);
    }
    return Status::Undetermined(std::string(kUndeterminedViews) + ": the views do not determine " + names +
                                " (e.g. every view parallel to the image plane leaves the focal length "
                                "unobservable): " + kTiltAdvice);
  }
  normal.conditioning = o.conditioning;
  for (int c = 0; c < g; ++c) {
    if (std::abs(o.weakest(c)) > 0.25) normal.weakest.push_back(ColumnName(normal.columns[c], problem.lens, problem.spline.nx));
  }
  normal.schur_inverse = o.inverse.size() == 0 ? SymmetricInverse(normal.schur)
                                               : Eigen::MatrixXd(scale.asDiagonal() * o.inverse * scale.asDiagonal());
  normal.effective_globals = g - RegularizedShare(normal.schur_inverse, regularization);
  return normal;
}

// Per view: pose, its covariance with the intrinsics' share, residuals in px; the RMS.
void FillViews(const Problem& problem, const Normal& normal, double s2, Calibration* result) {
  double ssr_px = 0;
  ViewJacobian j;
  for (size_t v = 0; v < problem.points.size(); ++v) {
    CalibratedView& out = result->views[problem.view[v]];
    const std::array<double, kPose>& x = problem.poses[v];
    const Eigen::Vector3d rvec(x[0], x[1], x[2]);
    out.camera_from_target = {RotationFromRvec(rvec), Eigen::Vector3d(x[3], x[4], x[5])};
    const Eigen::Matrix<double, 6, 6>& vi = normal.v_inverse[v];
    const Eigen::MatrixXd wv = normal.w[v].transpose();  // 6 x g
    const Matrix6d cov_pose = s2 * (vi + vi * wv * normal.schur_inverse * wv.transpose() * vi);
    const Matrix6d a = PoseQuantitiesJacobian(out.camera_from_target);
    out.covariance = a * cov_pose * a.transpose();
    Linearize(problem, v, &j);
    const ViewPoints& p = problem.points[v];
    double view_ssr = 0;
    for (int i = 0; i < p.size(); ++i) {
      const Eigen::Vector2d r = j.residuals.segment<2>(2 * i) / p.inverse_sigma[i];
      out.residuals_px[p.index[i]] = r;
      out.points_px[p.index[i]] = p.pixels_px[i];
      view_ssr += r.squaredNorm();
    }
    out.n_points = p.size();
    out.rms_px = std::sqrt(view_ssr / p.size());
    ssr_px += view_ssr;
    if (!out.outliers.empty()) {
      out.message = std::to_string(out.outliers.size()) + " outlier" + (out.outliers.size() == 1 ? "" : "s") + " dropped (points";
      for (int i : out.outliers) out.message += " " + std::to_string(i + 1);
      out.message += ")";
    }
  }
  result->rms_px = std::sqrt(ssr_px / result->n_points);

}

// sigma^2 S^-1 into the intrinsics' (camera.h order) and the warp's covariance.
void FillCovariance(const Problem& problem, const Normal& normal, double s2, Calibration* result) {
  const Eigen::MatrixXd cov_g = s2 * normal.schur_inverse;
  const std::vector<int>& columns = normal.columns;
  result->knots_covariance = Eigen::MatrixXd::Zero(problem.NumKnots(), problem.NumKnots());
  for (size_t a = 0; a < columns.size(); ++a) {
    for (size_t b = 0; b < columns.size(); ++b) {
      if (columns[a] < kIntr && columns[b] < kIntr) {
        result->covariance(columns[a], columns[b]) = cov_g(a, b);
      } else if (columns[a] >= kIntr + kWarp && columns[b] >= kIntr + kWarp) {
        result->knots_covariance(columns[a] - kIntr - kWarp, columns[b] - kIntr - kWarp) = cov_g(a, b);
      } else if (columns[a] >= kIntr && columns[b] >= kIntr && columns[a] < kIntr + kWarp && columns[b] < kIntr + kWarp) {
        result->board_warp_covariance(columns[a] - kIntr, columns[b] - kIntr) = cov_g(a, b);
      }
    }
  }
  if (problem.fix_aspect) {  // fy = aspect * fx
    result->covariance.row(1) = problem.aspect * result->covariance.row(0);
    result->covariance.col(1) = problem.aspect * result->covariance.col(0);
  }
  for (int i : result->parameters) result->free.push_back(problem.free[i]);
  if (problem.fix_aspect) result->free[1] = true;  // estimated, through fx
}

}  // namespace p4pcal::internal
