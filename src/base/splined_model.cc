// SPDX-License-Identifier: Apache-2.0
// The splined stereographic model's name, limits and unprojection (splined_model.h).
#include "p4pcal/base/splined_model.h"

#include <cmath>
#include <cstdio>
#include <optional>
#include <string>

#include <Eigen/Dense>
#include <ceres/jet.h>

#include "p4pcal/base/io.h"

namespace p4pcal {

namespace {

constexpr const char* kPrefix = "LENSMODEL_SPLINED_STEREOGRAPHIC_";

// The unit point whose stereographic projection is u: (4 u, 4 - |u|^2) / (4 + |u|^2).
Eigen::Vector3d PointOfStereographic(const Eigen::Vector2d& u) {
  const double n2 = u.squaredNorm();
  return Eigen::Vector3d(4 * u(0), 4 * u(1), 4 - n2) / (4 + n2);
}

// The pixel at stereographic coordinate u and dq/du: a Jet of u through the inverse stereographic
// projection and the model (one evaluation where central differences took four more).
Eigen::Vector2d PixelOfU(const SplinedModel& model, const double* core, const double* knots, const Eigen::Vector2d& u,
                         Eigen::Matrix2d* dq_du) {
  using Jet = ceres::Jet<double, 2>;
  const Jet ux(u(0), 0), uy(u(1), 1);
  const Jet n2 = ux * ux + uy * uy, scale = Jet(1.0) / (4.0 + n2);
  const Eigen::Matrix<Jet, 3, 1> x(4.0 * ux * scale, 4.0 * uy * scale, (4.0 - n2) * scale);
  Eigen::Matrix<Jet, 2, 1> q;
  if (!ProjectSplined<Jet, double, double>(model, core, knots, x, &q)) return Eigen::Vector2d::Constant(std::nan(""));
  dq_du->row(0) = q(0).v.transpose();
  dq_du->row(1) = q(1).v.transpose();
  return Eigen::Vector2d(q(0).a, q(1).a);
}

// Newton's method on q(u) = pixel from `u`, to |r| < 1e-10 px; nullopt where it does not converge.
// Damped: each step halved until it lessens |r| (at most 20 times). From the stereographic base a
// fisheye's correction is 100 px and more, and a full step can land where the spline's slope differs:
// of the 1728 pixels of the fisheye set's 18 x 18 model's correction figure the full steps alone
// failed at 204, the damped ones alone at 113, the full then the damped at 90 (its folds: where the
// correction falls from the observed knots' 100 px to the regularised ones' 0). The full steps are
// tried first (they reach a far pixel's extrapolated patch, where the damped ones stop at a local
// minimum of |r|).
std::optional<Eigen::Vector2d> NewtonU(const SplinedModel& model, const double* p, const double* knots,
                                       const Eigen::Vector2d& pixel, Eigen::Vector2d u, bool damped) {
  Eigen::Matrix2d j;
  Eigen::Vector2d r = PixelOfU(model, p, knots, u, &j) - pixel;
  for (int iteration = 0; iteration < (damped ? 100 : 50) && r.allFinite(); ++iteration) {
    if (r.norm() < 1e-10) return u;
    Eigen::Vector2d step = j.partialPivLu().solve(r);
    if (!step.allFinite()) return std::nullopt;
    Eigen::Matrix2d j_next;
    Eigen::Vector2d r_next = PixelOfU(model, p, knots, u - step, &j_next) - pixel;
    for (int halving = 0; damped && halving < 20 && !(r_next.norm() < r.norm()); ++halving) {
      step *= 0.5;
      r_next = PixelOfU(model, p, knots, u - step, &j_next) - pixel;
    }
    if (damped && !(r_next.norm() < r.norm())) return std::nullopt;
    u -= step;
    r = r_next;
    j = j_next;
  }
  return std::nullopt;
}

}  // namespace

std::string SplinedModel::Name() const {
  return std::string(kPrefix) + "order=" + std::to_string(order) + "_Nx=" + std::to_string(nx) + "_Ny=" +
         std::to_string(ny) + "_fov_x_deg=" + FormatNumber(fov_x_deg, 12);
}

StatusOr<SplinedModel> SplinedModel::Parse(const std::string& name) {
  SplinedModel m;
  char tail = 0;
  if (name.rfind(kPrefix, 0) != 0 ||
      std::sscanf(name.c_str() + std::string(kPrefix).size(), "order=%d_Nx=%d_Ny=%d_fov_x_deg=%lf%c", &m.order, &m.nx, &m.ny,
                  &m.fov_x_deg, &tail) != 4) {
    return Status::Error("'" + name + "' is not a splined model (LENSMODEL_SPLINED_STEREOGRAPHIC_order=O_Nx=X_Ny=Y_fov_x_deg=F)");
  }
  if (Status s = m.Validate(); !s.ok()) return s.WithContext(name);
  return m;
}

Status SplinedModel::Validate() const {
  if (order != 2 && order != 3) return Status::Error("order: must be 2 or 3, got " + std::to_string(order));
  if (nx < order + 1 || ny < order + 1 || nx > 1000 || ny > 1000) {
    return Status::Error("Nx, Ny: must be " + std::to_string(order + 1) + "..1000 for order " + std::to_string(order) +
                         ", got " + std::to_string(nx) + " x " + std::to_string(ny));
  }
  if (!(fov_x_deg > 0 && fov_x_deg < 360) || fov_x_deg != std::floor(fov_x_deg)) {
    return Status::Error("fov_x_deg: must be a whole number of degrees (mrcal's) in 1..359, got " + FormatNumber(fov_x_deg));
  }
  return Status::Ok();
}

StatusOr<Eigen::Vector3d> UnprojectSplined(const SplinedModel& model, const double* p, const double* knots,
                                           const Eigen::Vector2d& pixel) {
  auto where = [&] { return "pixel (" + FormatNumber(pixel(0), 6) + ", " + FormatNumber(pixel(1), 6) + ")"; };
  const Eigen::Vector2d base((pixel(0) - p[2]) / p[0], (pixel(1) - p[3]) / p[1]);  // the stereographic base's u
  std::optional<Eigen::Vector2d> u = NewtonU(model, p, knots, pixel, base, false);
  if (!u) u = NewtonU(model, p, knots, pixel, base, true);
  if (!u) return Status::Error(where() + ": the splined model's unprojection does not converge (a pixel its model folds)");
  // Inside the knots: the patch the ray falls on must be the one at its own position.
  const double s = model.KnotsPerU(), ix = (*u)(0) * s + (model.nx - 1) / 2.0, iy = (*u)(1) * s + (model.ny - 1) / 2.0;
  const double margin = model.order == 3 ? 1.0 : 0.5;
  if (ix < margin || iy < margin || ix > model.nx - 1 - margin || iy > model.ny - 1 - margin) {
    return Status::Error(where() + " is outside the splined model's knots (" + model.Name() + "): extrapolated there");
  }
  return PointOfStereographic(*u);
}

}  // namespace p4pcal
