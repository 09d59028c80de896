// SPDX-License-Identifier: Apache-2.0
#include "estimators/levenberg_marquardt.h"

#include <algorithm>
#include <cmath>
#include <utility>

namespace p4pcal::internal {

const char* LmStatusName(LmStatus status) {
  switch (status) {
    case LmStatus::kGradientTooSmall: return "gradient tolerance reached";
    case LmStatus::kStepTooSmall: return "parameter tolerance reached";
    case LmStatus::kCostTooSmall: return "cost below threshold";
    case LmStatus::kCostChangeTooSmall: return "function tolerance reached";
    case LmStatus::kMaxIterations: return "maximum number of iterations reached";
    case LmStatus::kNotEvaluated: return "a target point is behind the camera at the start";
  }
  return "unknown";
}

namespace {

// x = A^-1 b for a symmetric positive definite 6 x 6 A, by an unpivoted LDL^T in fixed-size
// loops unrolled in full (Eigen's LLT runs dynamic-size blocks here, 15 % of a refined Monte
// Carlo trial; GCC left these loops rolled, 98 ns a solve against 33 ns unrolled); false when A
// is not positive definite.
bool SolveLdlt6(const Matrix6d& a, const Vector6d& b, Vector6d* x) {
  // A = L D L^T with unit L: no square roots, one division per column.
  double l[6][6], d[6], inverse_d[6];
#pragma GCC unroll 6
  for (int j = 0; j < 6; ++j) {
    double ld[6];  // row j of L D
    double dj = a(j, j);
#pragma GCC unroll 6
    for (int k = 0; k < j; ++k) {
      ld[k] = l[j][k] * d[k];
      dj -= l[j][k] * ld[k];
    }
    if (!(dj > 0)) return false;
    d[j] = dj;
    inverse_d[j] = 1.0 / dj;
#pragma GCC unroll 6
    for (int i = j + 1; i < 6; ++i) {
      double v = a(i, j);
#pragma GCC unroll 6
      for (int k = 0; k < j; ++k) v -= l[i][k] * ld[k];
      l[i][j] = v * inverse_d[j];
    }
  }
  double y[6];
#pragma GCC unroll 6
  for (int i = 0; i < 6; ++i) {
    double v = b(i);
#pragma GCC unroll 6
    for (int k = 0; k < i; ++k) v -= l[i][k] * y[k];
    y[i] = v;
  }
  double z[6];  // x, in locals the compiler keeps in registers
#pragma GCC unroll 6
  for (int i = 5; i >= 0; --i) {
    double v = y[i] * inverse_d[i];
#pragma GCC unroll 6
    for (int k = i + 1; k < 6; ++k) v -= l[k][i] * z[k];
    z[i] = v;
  }
  *x = Eigen::Map<const Vector6d>(z);
  return true;
}


// The system in scaled parameters: jtj = D J^T J D and g = -D J^T r, D = diag(scaling).
inline void ScaledSystem(const NormalEquations& normal, const Vector6d& scaling, Matrix6d* jtj, Vector6d* g) {
  *jtj = scaling.asDiagonal() * normal.jtj * scaling.asDiagonal();
  *g = -(scaling.array() * normal.jtr.array()).matrix();
}

// The damped step: (jtj + u clamp(diag jtj)) step = g. TinySolver adds the square of
// sqrt(u clamp(diagonal)): the same to an ulp, without the root. The damped matrix is positive
// definite by the damping; TinySolver factors it by a pivoting LDLT, the same solution to
// rounding. False (a rejected step) when the factorisation fails.
inline bool DampedStep(const Matrix6d& jtj, const Vector6d& g, double u, Vector6d* step) {
  Matrix6d damped = jtj;
  for (int i = 0; i < 6; ++i) damped(i, i) += u * std::min(std::max(jtj(i, i), 1e-6), 1e32);
  return SolveLdlt6(damped, g, step);
}

// TinySolver's damping update: a step taken with gain ratio rho lowers u (at most 3x), a
// rejected one raises it geometrically.
inline void StepTaken(double rho, double* u, double* v) {
  const double t = 2 * rho - 1;
  *u *= std::max(1.0 / 3.0, 1.0 - t * t * t);
  *v = 2;
}
inline void StepRejected(double* u, double* v) {
  *u *= *v;
  *v *= 2;
}

LmSummary Finished(LmSummary summary, LmStatus status, const NormalEquations& normal) {
  summary.status = status;
  summary.final_cost = normal.cost;
  summary.final_pixel_squared_error = normal.pixel_squared_error;
  return summary;
}

}  // namespace

LmSummary LevenbergMarquardt(const AllPointsResiduals& residuals, const LmTolerances& options, Vector6d* x) {
  constexpr double kCostThreshold = std::numeric_limits<double>::epsilon();  // TinySolver's default
  LmSummary summary;
  // The normal equations at x and at the trial point, swapped (not copied) when a step is taken.
  NormalEquations buffers[2];
  NormalEquations* normal = &buffers[0];
  NormalEquations* at_new = &buffers[1];
  if (!residuals.Accumulate(x->data(), normal)) {
    summary.status = LmStatus::kNotEvaluated;
    return summary;
  }
  // Column norms of J are the square roots of J^T J's diagonal.
  const Vector6d scaling = (1.0 + normal->jtj.diagonal().array().sqrt()).inverse();
  Matrix6d jtj;  // of the scaled Jacobian
  Vector6d g;    // -J^T r, scaled
  ScaledSystem(*normal, scaling, &jtj, &g);
  double cost = normal->cost;
  summary.initial_cost = cost;
  if (g.cwiseAbs().maxCoeff() < options.gradient_tolerance) return Finished(summary, LmStatus::kGradientTooSmall, *normal);
  double u = 1.0 / 1e4, v = 2;  // 1 / TinySolver's initial trust-region radius
  for (summary.iterations = 1; summary.iterations < options.max_iterations; ++summary.iterations) {
    Vector6d step;
    if (!DampedStep(jtj, g, u, &step)) {
      StepRejected(&u, &v);
      continue;
    }
    const Vector6d dx = scaling.asDiagonal() * step;
    if (dx.norm() < options.parameter_tolerance * (x->norm() + options.parameter_tolerance)) {
      return Finished(summary, LmStatus::kStepTooSmall, *normal);
    }
    const Vector6d x_new = *x + dx;
    // The normal equations at the new point with its cost, in one pass: steps are rarely
    // rejected near the optimum, where the refinement starts.
    const double cost_new =
        residuals.Accumulate(x_new.data(), at_new) ? at_new->cost : std::numeric_limits<double>::infinity();
    const double cost_change = 2 * cost - 2 * cost_new;
    const double rho = cost_change / step.dot(2 * g - jtj * step);  // actual / model cost change
    if (rho > 0) {
      *x = x_new;
      std::swap(normal, at_new);
      if (std::abs(cost_change) < options.function_tolerance) return Finished(summary, LmStatus::kCostChangeTooSmall, *normal);
      ScaledSystem(*normal, scaling, &jtj, &g);
      cost = normal->cost;
      if (g.cwiseAbs().maxCoeff() < options.gradient_tolerance) return Finished(summary, LmStatus::kGradientTooSmall, *normal);
      if (cost < kCostThreshold) return Finished(summary, LmStatus::kCostTooSmall, *normal);
      StepTaken(rho, &u, &v);
    } else {
      if (std::abs(cost_change) < options.function_tolerance) return Finished(summary, LmStatus::kCostChangeTooSmall, *normal);
      StepRejected(&u, &v);
    }
  }
  return Finished(summary, LmStatus::kMaxIterations, *normal);
}

}  // namespace p4pcal::internal
