// SPDX-License-Identifier: Apache-2.0
// The splined model's grid rule and its start from a lean calibration (calibrate.h, model splined).
#include <algorithm>
#include <cmath>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Dense>

#include "p4pcal/base/camera.h"
#include "p4pcal/base/io.h"
#include "p4pcal/calibration/calibrate.h"
#include "base/statistics.h"
#include "calibration/calibrate_internal.h"

namespace p4pcal {
namespace {

constexpr double kKnotIntervalPx = 200.0;  // the default rule's knot spacing across the image

// The stereographic u of the image's boundary (16 pixels per side) as `camera` sees it: of each
// boundary pixel, or, where the lens model does not reach it (a fisheye's image circle), of the
// farthest pixel towards it from the principal point that it does (bisection to 1/256 of the way).
std::vector<Eigen::Vector2d> BoundaryU(const Intrinsics& camera) {
  const CameraProjection projection(camera);
  std::vector<Eigen::Vector2d> u;
  const double w = camera.width_px - 1.0, h = camera.height_px - 1.0;
  const Eigen::Vector2d c(camera.cx_px, camera.cy_px);
  auto u_of = [&](const Eigen::Vector2d& px) -> std::optional<Eigen::Vector2d> {
    const StatusOr<Eigen::Vector3d> b = projection.Bearing(px);
    if (!b.ok()) return std::nullopt;
    return Eigen::Vector2d(2.0 * b->head<2>() / (b->norm() + (*b)(2)));
  };
  for (int i = 0; i <= 16; ++i) {
    const double t = i / 16.0;
    for (const Eigen::Vector2d& px : {Eigen::Vector2d(t * w, 0), Eigen::Vector2d(t * w, h), Eigen::Vector2d(0, t * h),
                                      Eigen::Vector2d(w, t * h)}) {
      std::optional<Eigen::Vector2d> edge = u_of(px);
      double inside = 0, outside = 1;
      for (int step = 0; !edge && step < 8; ++step) {
        const double mid = 0.5 * (inside + outside);
        if (std::optional<Eigen::Vector2d> m = u_of(c + mid * (px - c))) {
          inside = mid;
        } else {
          outside = mid;
        }
      }
      if (!edge && inside > 0) edge = u_of(c + inside * (px - c));
      if (edge) u.push_back(*edge);
    }
  }
  return u;
}

}  // namespace

StatusOr<SplinedModel> DefaultSplinedGrid(const Intrinsics& camera) {
  const std::vector<Eigen::Vector2d> u = BoundaryU(camera);
  double ux = 0, uy = 0;
  for (const Eigen::Vector2d& v : u) {
    ux = std::max(ux, std::abs(v(0)));
    uy = std::max(uy, std::abs(v(1)));
  }
  if (!(ux > 0) || !(uy > 0)) {
    return Status::Error("the lean camera unprojects none of the image's edges: no field for the splined model");
  }
  SplinedModel m;
  m.order = 3;
  const double edge = 1.05 * ux;  // u_edge = 2 tan(F / 4)
  m.fov_x_deg = std::min(359.0, std::ceil(4.0 * std::atan(edge / 2.0) * 180.0 / M_PI));  // mrcal's: whole degrees
  const int margin = 2;  // order 3: one knot beyond each edge of the interior patches, and one more
  const int intervals = std::max(2, static_cast<int>(std::ceil(camera.width_px / kKnotIntervalPx)));
  m.nx = intervals + 1 + margin;
  const double spacing_u = 2.0 * (2.0 * std::tan(m.fov_x_deg * M_PI / 720.0)) / intervals;
  m.ny = std::max(2, static_cast<int>(std::ceil(2.0 * 1.05 * uy / spacing_u))) + 1 + margin;
  if (Status s = m.Validate(); !s.ok()) return s.WithContext("default splined grid");
  return m;
}

SplinedGridSupport SupportOfGrid(const Calibration& c, const SplinedModel& grid) {
  const CameraProjection projection(c.camera);
  const double s = grid.KnotsPerU();
  std::vector<int> count(static_cast<size_t>(grid.nx + 1) * (grid.ny + 1), 0);
  SplinedGridSupport support;
  support.knot_points.assign(static_cast<size_t>(grid.nx) * grid.ny, 0);
  for (const CalibratedView& v : c.views) {
    if (!v.used) continue;
    for (const Eigen::Vector2d& px : v.points_px) {
      if (!px.allFinite()) continue;
      const StatusOr<Eigen::Vector3d> b = projection.Bearing(px);
      SplinedPatch<double> patch;
      if (!b.ok() || !SplinedPatchOf(grid, *b, &patch)) continue;
      ForEachPatchKnot(grid, patch, [&](int knot, double) { ++support.knot_points[knot / 2]; });
      const double ix = patch.ux * s + (grid.nx - 1) / 2.0, iy = patch.uy * s + (grid.ny - 1) / 2.0;
      const int col = static_cast<int>(std::floor(std::clamp(ix, -1.0, grid.nx - 1.0))) + 1;
      const int row = static_cast<int>(std::floor(std::clamp(iy, -1.0, grid.ny - 1.0))) + 1;
      ++count[static_cast<size_t>(row) * (grid.nx + 1) + col];
    }
  }
  std::vector<double> held;
  for (int n : count) {
    if (n > 0) held.push_back(n);
  }
  support.cells_observed = static_cast<int>(held.size());
  support.points_per_cell = held.empty() ? 0.0 : internal::Median(held);
  return support;
}

namespace internal {

Calibration::LeanFit LeanFitOf(const Problem& problem, CameraModel model) {
  Calibration::LeanFit lean;
  lean.model = model;
  const std::vector<std::vector<double>> norms = ResidualNorms(problem);
  lean.ssr = SquaredSum(norms);
  lean.n_points = problem.NumPoints();
  lean.n_parameters = problem.NumGlobal() + kPose * static_cast<int>(problem.points.size());
  double ssr_px = 0;  // the norms are whitened: times s_i, px
  for (size_t v = 0; v < norms.size(); ++v) {
    for (size_t i = 0; i < norms[v].size(); ++i) ssr_px += std::pow(norms[v][i] / problem.points[v].inverse_sigma[i], 2);
  }
  lean.rms_px = std::sqrt(ssr_px / lean.n_points);
  return lean;
}

Status ConvertToSplined(const SplinedModel& grid, int width_px, int height_px, Problem* problem) {
  const Intrinsics lean = problem->Camera(width_px, height_px);
  SplinedModel model = grid;
  if (model.nx == 0) {
    StatusOr<SplinedModel> rule = DefaultSplinedGrid(lean);
    if (!rule.ok()) return rule.status();
    model = *rule;
  }
  // The knots that best reproduce the lean projection at the image's pixels (8 per knot interval):
  // Delta u = (q - c) / f - u at each pixel's lean bearing, linear in the knots through the B-spline
  // weights; a ridge of 1e-9 of the mean diagonal holds the knots no pixel reaches at 0.
  const CameraProjection projection(lean);
  const double core[4] = {lean.fx_px, lean.fy_px, lean.cx_px, lean.cy_px};
  const int knots = model.nx * model.ny;
  Eigen::MatrixXd ata = Eigen::MatrixXd::Zero(knots, knots);
  Eigen::MatrixXd atb = Eigen::MatrixXd::Zero(knots, 2);
  const double step = std::max(2.0, std::min(width_px, height_px) / (8.0 * std::max(model.nx, model.ny)));
  for (double y = 0; y <= height_px - 1; y += step) {
    for (double x = 0; x <= width_px - 1; x += step) {
      const StatusOr<Eigen::Vector3d> b = projection.Bearing(Eigen::Vector2d(x, y));
      SplinedPatch<double> patch;
      if (!b.ok() || !SplinedPatchOf(model, *b, &patch)) continue;
      const Eigen::Vector2d du((x - core[2]) / core[0] - patch.ux, (y - core[3]) / core[1] - patch.uy);
      std::vector<std::pair<int, double>> w;
      ForEachPatchKnot(model, patch, [&](int knot, double weight) { w.emplace_back(knot / 2, weight); });
      for (const auto& [i, wi] : w) {
        for (const auto& [j, wj] : w) ata(i, j) += wi * wj;
        atb.row(i) += wi * du.transpose();
      }
    }
  }
  ata.diagonal().array() += 1e-9 * std::max(ata.diagonal().mean(), 1e-300);
  const Eigen::MatrixXd c = ata.ldlt().solve(atb);
  if (!c.allFinite()) return Status::Error("cannot start the splined model's knots from the lean fit");
  problem->spline = model;
  problem->knots.assign(2 * knots, 0.0);
  for (int k = 0; k < knots; ++k) {
    problem->knots[2 * k] = c(k, 0);
    problem->knots[2 * k + 1] = c(k, 1);
  }
  problem->lens = LensModel::kSplined;
  for (int i = 4; i < kIntr; ++i) problem->intrinsics[i] = 0.0;
  problem->warp = {0.0, 0.0};
  problem->board_warp = false;
  return Status::Ok();
}

}  // namespace internal
}  // namespace p4pcal
