// SPDX-License-Identifier: Apache-2.0
#include "p4pcal/estimators/covariance.h"

#include <algorithm>
#include <cmath>
#include <memory>
#include <string>

#include <ceres/ceres.h>
#include <Eigen/Dense>

#include "p4pcal/base/attitude.h"
#include "p4pcal/base/camera.h"
#include "p4pcal/base/io.h"
#include "p4pcal/base/pose.h"
#include "p4pcal/base/target.h"
#include "p4pcal/estimators/sensitivity.h"
#include "base/projection.h"
#include "base/statistics.h"

namespace p4pcal {
namespace {

using internal::kNumPoseParameters;
using internal::ReprojectionResidual;
constexpr auto Parameters = internal::PoseParameters;

}  // namespace

Matrix6d PoseCovariance::Correlation() const {
  const Vector6d s = Sigmas();
  Matrix6d c;
  for (int i = 0; i < 6; ++i) {
    for (int j = 0; j < 6; ++j) c(i, j) = quantities(i, j) / (s(i) * s(j));
  }
  return c;
}

Status CovarianceOptions::Validate(int n_points) const {
  if (Status s = CheckPixelSigma(pixel_sigma_px, "pixel sigma"); !s.ok()) return s;
  if (!point_sigmas_px.empty()) {
    if (pixel_sigma_px > 0) return Status::Error("give one pixel sigma or per-point sigmas, not both");
    if (static_cast<int>(point_sigmas_px.size()) != n_points) {
      return Status::Error("need one sigma per point: " + std::to_string(point_sigmas_px.size()) +
                           " given for " + std::to_string(n_points) + " points");
    }
    for (int i = 0; i < n_points; ++i) {
      if (Status s = CheckPixelSigma(point_sigmas_px[i], "sigma of point " + std::to_string(i + 1), false); !s.ok()) {
        return s;
      }
    }
  }
  if (!(loss_scale_px > 0) || !std::isfinite(loss_scale_px)) return Status::Error("loss scale must be positive");
  return Status::Ok();
}

CovarianceOptions CovarianceOptionsFor(const RefineOptions& refine, const std::vector<double>* point_sigmas_px) {
  CovarianceOptions options;
  options.loss = refine.loss;
  options.loss_scale_px = refine.loss_scale_px;
  if (point_sigmas_px != nullptr) {
    options.point_sigmas_px = *point_sigmas_px;
  } else {
    options.pixel_sigma_px = refine.pixel_sigma_px;
  }
  return options;
}

StatusOr<PoseCovariance> ComputePoseCovariance(const Intrinsics& camera, const PlanarTarget& target,
                                               const std::vector<Eigen::Vector2d>& pixels,
                                               const Pose& optimum, double pixel_sigma_px,
                                               CovarianceMethod method) {
  CovarianceOptions options;
  options.pixel_sigma_px = pixel_sigma_px;
  options.method = method;
  return ComputePoseCovariance(camera, target, pixels, optimum, options);
}

namespace {

Status CheckCovarianceInputs(const Intrinsics& camera, const PlanarTarget& target,
                             const std::vector<Eigen::Vector2d>& pixels, const Pose& optimum,
                             const CovarianceOptions& options) {
  const int n = target.size();
  if (Status s = CheckImagePointCount(target, pixels.size()); !s.ok()) return s;
  if (Status s = options.Validate(n); !s.ok()) return s;
  for (int i = 0; i < n; ++i) {
    if (!pixels[i].allFinite()) return Status::Error("image point " + std::to_string(i + 1) + " is not finite");
    if (!target.points_mm[i].allFinite()) return Status::Error("target point " + std::to_string(i + 1) + " is not finite");
  }
  if (Status s = optimum.Validate(); !s.ok()) return s;
  return camera.Validate();
}

// Each point's sigma: given per point, the one given sigma, or 1 px until s is estimated.
double PointSigma(const CovarianceOptions& options, int i) {
  if (!options.point_sigmas_px.empty()) return options.point_sigmas_px[i];
  return options.pixel_sigma_px > 0 ? options.pixel_sigma_px : 1.0;
}

// s: 1 with known sigmas, else estimated from the residuals (px) of the n points; fills
// cov->sigma_px and sigma_estimated.
StatusOr<double> PixelScale(const Eigen::VectorXd& residuals, int n, const CovarianceOptions& options,
                            PoseCovariance* cov) {
  const bool per_point = !options.point_sigmas_px.empty();
  if (per_point || options.pixel_sigma_px > 0) {
    cov->sigma_px = per_point ? 0.0 : options.pixel_sigma_px;
    return 1.0;
  }
  if (cov->degrees_of_freedom <= 0) {
    return Status::Error("cannot estimate the pixel sigma with " + std::to_string(cov->degrees_of_freedom) +
                         " degrees of freedom");
  }
  double scale = 0.0;
  if (options.loss == RobustLoss::kNone) {
    scale = std::sqrt(residuals.squaredNorm() / cov->degrees_of_freedom);
  } else {
    // A robust scale: 1.4826 x the median absolute residual coordinate is sigma for Gaussian
    // noise whatever the outliers (up to half), with the least-squares dof correction.
    std::vector<double> absolute(residuals.data(), residuals.data() + residuals.size());
    for (double& a : absolute) a = std::abs(a);
    scale = 1.4826 * internal::Median(std::move(absolute)) * std::sqrt(2.0 * n / cov->degrees_of_freedom);
  }
  // No noise at all (a noise-free render, or points computed by projection): the covariance would
  // be 0, which is no standard deviation; the sigma must be given.
  if (!(scale >= kMinPixelSigmaPx)) {
    return Status::Error("the residuals are " + FormatNumber(scale, 2) +
                         " px (noise-free input?): no pixel sigma can be estimated from them; give the pixel sigma");
  }
  cov->sigma_px = scale;
  cov->sigma_estimated = true;
  return scale;
}

// H and B with J whitened by each point's sigma times s: s^2 H^-1 B H^-1 = h^-1 b h^-1.
void SandwichTerms(const Eigen::Matrix<double, Eigen::Dynamic, kNumPoseParameters, Eigen::RowMajor>& jacobian,
                   const Eigen::VectorXd& residuals, double scale, const CovarianceOptions& options, Matrix6d* h,
                   Matrix6d* b) {
  std::unique_ptr<ceres::LossFunction> loss;
  h->setZero();
  b->setZero();
  for (int i = 0; i < static_cast<int>(residuals.size() / 2); ++i) {
    const double sigma = PointSigma(options, i) * scale;
    const Eigen::Matrix<double, 2, 6> j = jacobian.middleRows<2>(2 * i) / sigma;
    Eigen::Matrix2d m = Eigen::Matrix2d::Identity();
    if (options.loss != RobustLoss::kNone) {
      // The refinement's loss on residuals in units of PointSigma (refine.cc), here of sigma.
      const double loss_scale = options.loss_scale_px / PointSigma(options, i);
      loss.reset(options.loss == RobustLoss::kHuber ? static_cast<ceres::LossFunction*>(new ceres::HuberLoss(loss_scale))
                                                    : new ceres::CauchyLoss(loss_scale));
      const Eigen::Vector2d z = residuals.segment<2>(2 * i) / PointSigma(options, i);
      double rho[3];
      loss->Evaluate(z.squaredNorm(), rho);
      m = rho[1] * Eigen::Matrix2d::Identity() + 2.0 * rho[2] * z * z.transpose();  // d(rho' z) / dz
    }
    *h += j.transpose() * m * j;
    *b += j.transpose() * m * m * j;
  }
}

// ceres::Covariance on the same cost with residuals whitened by each point's sigma times s.
Status CeresCovariance(internal::AllPointsResiduals all, std::array<double, kNumPoseParameters> x, double scale,
                       const CovarianceOptions& options, PoseCovariance* cov) {
  for (size_t i = 0; i < all.points().size(); ++i) {
    all.points()[i].inverse_sigma = 1.0 / (PointSigma(options, static_cast<int>(i)) * scale);
  }
  ceres::Problem problem;
  problem.AddResidualBlock(new internal::AllPointsCost(std::move(all)), nullptr, x.data());
  ceres::Covariance::Options ceres_options;
  ceres_options.algorithm_type = ceres::DENSE_SVD;
  ceres_options.null_space_rank = 0;
  ceres_options.min_reciprocal_condition_number = 1e-14;
  ceres_options.num_threads = 1;
  ceres::Covariance covariance(ceres_options);
  const std::vector<std::pair<const double*, const double*>> blocks = {{x.data(), x.data()}};
  if (!covariance.Compute(blocks, &problem)) {
    return Status::Error("degenerate geometry: covariance is rank-deficient (condition number " +
                         FormatNumber(cov->condition_number, 6) + ")");
  }
  Eigen::Matrix<double, 6, 6, Eigen::RowMajor> c;
  covariance.GetCovarianceBlock(x.data(), x.data(), c.data());
  cov->parameters = c;
  return Status::Ok();
}

}  // namespace

StatusOr<PoseCovariance> ComputePoseCovariance(const Intrinsics& camera, const PlanarTarget& target,
                                               const std::vector<Eigen::Vector2d>& pixels,
                                               const Pose& optimum, const CovarianceOptions& options) {
  if (Status s = CheckCovarianceInputs(camera, target, pixels, optimum, options); !s.ok()) return s;
  const int n = target.size();
  // Residuals (px) and J = d residual / d(rvec, t) at the optimum, from the cost the
  // refinement minimises.
  std::vector<ReprojectionResidual> points;
  for (int i = 0; i < n; ++i) points.emplace_back(camera, target.points_mm[i], pixels[i], 1.0);
  std::array<double, kNumPoseParameters> x = Parameters(optimum);
  Eigen::VectorXd residuals(2 * n);
  Eigen::Matrix<double, Eigen::Dynamic, kNumPoseParameters, Eigen::RowMajor> jacobian(2 * n, kNumPoseParameters);
  internal::AllPointsResiduals all(std::move(points));
  if (!all.Evaluate(x.data(), residuals.data(), jacobian.data(), true)) {
    return Status::Error("a target point is behind the camera at the given pose");
  }
  PoseCovariance cov;
  cov.degrees_of_freedom = 2 * n - 6;
  const StatusOr<double> scale = PixelScale(residuals, n, options, &cov);
  if (!scale.ok()) return scale.status();
  Matrix6d h, b;
  SandwichTerms(jacobian, residuals, *scale, options, &h, &b);
  const Eigen::SelfAdjointEigenSolver<Matrix6d> eigen(h);
  cov.condition_number = eigen.eigenvalues()(5) / eigen.eigenvalues()(0);
  if (!(eigen.eigenvalues()(0) > 0) || !(cov.condition_number < 1e14)) {
    return Status::Error(internal::DegenerateMessage(eigen.eigenvalues()(0), cov.condition_number));
  }
  if (options.loss != RobustLoss::kNone || options.method == CovarianceMethod::kEigen) {
    const Matrix6d h_inverse = h.inverse();
    cov.parameters = options.loss == RobustLoss::kNone ? h_inverse : Matrix6d(h_inverse * b * h_inverse);
  } else if (Status s = CeresCovariance(std::move(all), x, *scale, options, &cov); !s.ok()) {
    return s;
  }
  const Matrix6d a = PoseQuantitiesJacobian(optimum);
  cov.quantities = a * cov.parameters * a.transpose();
  return cov;
}

StatusOr<Matrix6d> PropagateIntrinsicsCovariance(
    const Intrinsics& camera, const PlanarTarget& target, const Pose& optimum,
    const IntrinsicsCovariance& intrinsics_covariance) {
  if (!intrinsics_covariance.allFinite()) return Status::Error("intrinsics covariance is not finite");
  if (!optimum.rotation.allFinite() || !optimum.translation_mm.allFinite()) return Status::Error("the pose is not finite");
  for (int i = 0; i < target.size(); ++i) {
    if (!target.points_mm[i].allFinite()) return Status::Error("target point " + std::to_string(i + 1) + " is not finite");
  }
  StatusOr<RefinedSensitivity> lin = LinearizeRefinedPose(camera, target, optimum);
  if (!lin.ok()) return lin.status();
  return Matrix6d(lin->intrinsics * intrinsics_covariance * lin->intrinsics.transpose());
}

}  // namespace p4pcal
