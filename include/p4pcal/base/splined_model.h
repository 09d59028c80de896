// SPDX-License-Identifier: Apache-2.0
// mrcal's splined stereographic lens model (LENSMODEL_SPLINED_STEREOGRAPHIC_order=O_Nx=X_Ny=Y_fov_x_deg=F,
// mrcal's doc/splined-models.org), projected as mrcal 2.2 projects it. A point p in the camera frame:
//   u = 2 p_xy / (|p| + p_z)                      the stereographic projection, 2 tan(theta / 2) along p_xy
//   i = u s + ((X - 1) / 2, (Y - 1) / 2)           its position on the knot grid, s = (X - 1 - m) / (2 u_edge)
//                                                  knots per unit of u, u_edge = 2 tan(F / 4) (the field's
//                                                  edge), m = 2 for order 3 and 1 for order 2; one spacing
//                                                  in x and y
//   Delta u = sum_jk B_j(i_x - i_x0) B_k(i_y - i_y0) c_jk   two uniform B-spline surfaces (x and y) of order
//                                                  O over the X x Y control points c (interleaved (x, y),
//                                                  row by row): order 3, the 4 x 4 from (i_x0 - 1, i_y0 - 1)
//                                                  with i_0 = trunc(i) clamped to [1, X - 3]; order 2, the
//                                                  3 x 3 with i_0 = trunc(i + 1/2) clamped to [1, X - 2]
//   q = f (u + Delta u) + c                        (fx, fy, cx, cy) first in the parameters, then the knots
// Beyond the knots the nearest patch is extrapolated (continuous, soon meaningless): unprojection
// refuses a pixel whose ray is outside them. Pixels are OpenCV's and mrcal's (camera.h).
#pragma once

#include <algorithm>
#include <cmath>
#include <string>

#include <Eigen/Core>

#include "p4pcal/base/error.h"

namespace p4pcal {

struct SplinedModel {
  int order = 3;       // 2 or 3
  int nx = 0, ny = 0;  // knots across and down
  double fov_x_deg = 0;

  // mrcal's name, LENSMODEL_SPLINED_STEREOGRAPHIC_order=3_Nx=30_Ny=20_fov_x_deg=170.
  std::string Name() const;
  static StatusOr<SplinedModel> Parse(const std::string& mrcal_name);
  // Order 2 or 3, at least order + 1 knots each way (mrcal's minimum) and at most 1000, a field of
  // whole number of degrees in 1..359 (mrcal's names hold an integer). Names the field.
  Status Validate() const;
  int NumParameters() const { return 4 + 2 * nx * ny; }
  // The name of entry k of the knots (2 nx ny, interleaved (x, y), row by row): knot(ix,iy).du_x or
  // .du_y, as covariances name it.
  std::string KnotName(int k) const {
    const int knot = k / 2, width = nx > 0 ? nx : 1;
    return "knot(" + std::to_string(knot % width) + "," + std::to_string(knot / width) + (k % 2 == 0 ? ").du_x" : ").du_y");
  }
  double KnotsPerU() const {
    return (nx - 1 - (order == 3 ? 2 : 1)) / (4 * std::tan(fov_x_deg * M_PI / 720));
  }
};

namespace internal {

inline double ScalarOf(double x) { return x; }
template <typename Jet>
double ScalarOf(const Jet& x) {
  return x.a;  // a Ceres Jet's value
}

// The uniform B-spline weights of order 3 at t in [0, 1) (control points i0 - 1 .. i0 + 2) or of
// order 2 at t in [-1/2, 1/2) (i0 - 1 .. i0 + 1).
template <typename T>
void BsplineWeights(int order, const T& t, T* w) {
  const T t2 = t * t;
  if (order == 3) {
    const T t3 = t2 * t;
    w[0] = (-t3 + T(3.0) * t2 - T(3.0) * t + T(1.0)) / T(6.0);
    w[1] = (T(1.5) * t3 - T(3.0) * t2 + T(2.0)) / T(3.0);
    w[2] = (T(-3.0) * t3 + T(3.0) * t2 + T(3.0) * t + T(1.0)) / T(6.0);
    w[3] = t3 / T(6.0);
  } else {
    w[0] = (T(4.0) * t2 - T(4.0) * t + T(1.0)) / T(8.0);
    w[1] = (T(3.0) - T(4.0) * t2) / T(4.0);
    w[2] = (T(4.0) * t2 + T(4.0) * t + T(1.0)) / T(8.0);
  }
}

// The first control point of the patch and the position in it, for one axis of `n` knots.
inline int PatchStart(int order, double i, int n) {
  const double clamped = std::min(std::max(i, -1e6), 1e6);  // a cast beyond int is undefined
  const int i0 = order == 3 ? static_cast<int>(clamped) : static_cast<int>(clamped + 0.5);
  return std::min(std::max(i0, 1), n - (order == 3 ? 3 : 2));
}

}  // namespace internal

// Where camera-frame point `x` falls on the knot grid: its stereographic u, the patch's first control
// point (x0 - 1, y0 - 1) and the B-spline weights along x and y (order + 1 each). False at the back
// pole |p| + p_z = 0. Templated so that Ceres Jets pass through.
template <typename T>
struct SplinedPatch {
  T ux, uy;
  int x0 = 0, y0 = 0;
  T wx[4], wy[4];
};

template <typename T>
bool SplinedPatchOf(const SplinedModel& model, const Eigen::Matrix<T, 3, 1>& x, SplinedPatch<T>* patch) {
  using std::sqrt;
  const T denominator = sqrt(x.squaredNorm()) + x(2);
  if (!(internal::ScalarOf(denominator) > 0)) return false;
  patch->ux = T(2.0) * x(0) / denominator;
  patch->uy = T(2.0) * x(1) / denominator;
  const double s = model.KnotsPerU();
  const T ix = patch->ux * s + T((model.nx - 1) / 2.0), iy = patch->uy * s + T((model.ny - 1) / 2.0);
  patch->x0 = internal::PatchStart(model.order, internal::ScalarOf(ix), model.nx);
  patch->y0 = internal::PatchStart(model.order, internal::ScalarOf(iy), model.ny);
  internal::BsplineWeights(model.order, T(ix - T(patch->x0)), patch->wx);
  internal::BsplineWeights(model.order, T(iy - T(patch->y0)), patch->wy);
  return true;
}

// The index in the knots (2 nx ny, interleaved (x, y), row by row) of the x correction of the patch's
// control point (col, row); the y correction follows it. d q_x / d knot = fx wy[row] wx[col] there.
inline int SplinedKnotIndex(const SplinedModel& model, int x0, int y0, int col, int row) {
  return 2 * ((y0 - 1 + row) * model.nx + (x0 - 1 + col));
}

// f(k, w) for each control point of `patch`: k its x correction's index in the knots
// (SplinedKnotIndex; its y correction's k + 1) and w = wx[col] wy[row], the weight of both
// (d q_x / d knot k = fx w, d q_y / d knot k + 1 = fy w).
template <typename F>
void ForEachPatchKnot(const SplinedModel& model, const SplinedPatch<double>& patch, F&& f) {
  for (int row = 0; row <= model.order; ++row) {
    for (int col = 0; col <= model.order; ++col) f(SplinedKnotIndex(model, patch.x0, patch.y0, col, row), patch.wx[col] * patch.wy[row]);
  }
}

// The pixel of camera-frame point `x` (false, pixel untouched, at the back pole |p| + p_z = 0) with
// the core (fx, fy, cx, cy) and the knots apart. Templated so that Ceres Jets pass through (T carries
// the derivatives of P or K when they are Jets; plain-double knots are constants).
template <typename T, typename P, typename K>
bool ProjectSplined(const SplinedModel& model, const P* core, const K* knots, const Eigen::Matrix<T, 3, 1>& x,
                    Eigen::Matrix<T, 2, 1>* pixel) {
  SplinedPatch<T> patch;
  if (!SplinedPatchOf(model, x, &patch)) return false;
  const int n = model.order + 1;
  T du[2] = {T(0.0), T(0.0)};
  for (int row = 0; row < n; ++row) {
    const K* c = knots + SplinedKnotIndex(model, patch.x0, patch.y0, 0, row);
    T along[2] = {T(0.0), T(0.0)};
    for (int col = 0; col < n; ++col) {
      along[0] += patch.wx[col] * c[2 * col];
      along[1] += patch.wx[col] * c[2 * col + 1];
    }
    du[0] += patch.wy[row] * along[0];
    du[1] += patch.wy[row] * along[1];
  }
  *pixel << core[0] * (patch.ux + du[0]) + core[2], core[1] * (patch.uy + du[1]) + core[3];
  return true;
}

// The same with mrcal's parameter vector: (fx, fy, cx, cy) then the knots.
template <typename T, typename P = T>
bool ProjectSplined(const SplinedModel& model, const P* parameters, const Eigen::Matrix<T, 3, 1>& x,
                    Eigen::Matrix<T, 2, 1>* pixel) {
  return ProjectSplined<T, P, P>(model, parameters, parameters + 4, x, pixel);
}

// The unit bearing of `pixel`: Newton's method on q(u) = f (u + Delta u(u)) + c from the
// stereographic u of the pixel, then the inverse stereographic projection. Fails, naming the pixel,
// where the iteration does not converge or its ray lies outside the knots (extrapolated there).
StatusOr<Eigen::Vector3d> UnprojectSplined(const SplinedModel& model, const double* core, const double* knots,
                                           const Eigen::Vector2d& pixel);
// The same with mrcal's parameter vector: (fx, fy, cx, cy) then the knots.
inline StatusOr<Eigen::Vector3d> UnprojectSplined(const SplinedModel& model, const double* parameters,
                                                  const Eigen::Vector2d& pixel) {
  return UnprojectSplined(model, parameters, parameters + 4, pixel);
}

}  // namespace p4pcal
