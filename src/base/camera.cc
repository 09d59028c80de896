// SPDX-License-Identifier: Apache-2.0
#include "p4pcal/base/camera.h"

#include <algorithm>
#include <cmath>
#include <string>

#include <ceres/jet.h>
#include <Eigen/LU>

#include "p4pcal/base/io.h"

namespace p4pcal {
namespace {

bool Finite(double x) { return std::isfinite(x); }

constexpr const char* kParameterNames[kNumIntrinsicParameters] = {
    "fx", "fy", "cx", "cy", "k1", "k2", "p1", "p2", "k3", "k4", "k5", "k6"};

}  // namespace

const char* IntrinsicParameterName(int index, LensModel lens) {
  if (lens == LensModel::kDoubleSphere && (index == 4 || index == 5)) return index == 4 ? "xi" : "alpha";
  return index >= 0 && index < kNumIntrinsicParameters ? kParameterNames[index] : "?";
}

int IntrinsicParameterIndex(const std::string& name) {
  for (int i = 0; i < kNumIntrinsicParameters; ++i) {
    if (name == IntrinsicParameterName(i) || name == IntrinsicParameterName(i, LensModel::kDoubleSphere)) return i;
  }
  return -1;
}

Intrinsics Intrinsics::FromFocalLength(double focal_length_mm, double pixel_width_um,
                                       double pixel_height_um, double cx_px, double cy_px,
                                       int width_px, int height_px) {
  Intrinsics camera;
  camera.fx_px = focal_length_mm * 1000.0 / pixel_width_um;
  camera.fy_px = focal_length_mm * 1000.0 / pixel_height_um;
  camera.cx_px = cx_px;
  camera.cy_px = cy_px;
  camera.width_px = width_px;
  camera.height_px = height_px;
  return camera;
}

Status Intrinsics::Validate() const {
  // A focal length below one pixel is no camera: a pixel would span more than 45 deg.
  if (!Finite(fx_px) || !(fx_px >= 1)) return Status::Error("fx " + FormatNumber(fx_px, 6) + " px: must be at least 1 px and finite");
  if (!Finite(fy_px) || !(fy_px >= 1)) return Status::Error("fy " + FormatNumber(fy_px, 6) + " px: must be at least 1 px and finite");
  if (!Finite(cx_px) || !Finite(cy_px)) return Status::Error("principal point must be finite");
  if (width_px <= 0 || height_px <= 0 || static_cast<long long>(width_px) * height_px > kMaxImagePixels) {
    return Status::Error("image size " + std::to_string(width_px) + "x" + std::to_string(height_px) +
                         " px: each side must be positive and the image at most " + std::to_string(kMaxImagePixels) + " px");
  }
  const Distortion& d = distortion;
  if (!Finite(d.k1) || !Finite(d.k2) || !Finite(d.p1) || !Finite(d.p2) || !Finite(d.k3) ||
      !Finite(d.k4) || !Finite(d.k5) || !Finite(d.k6) || !Finite(d.xi) || !Finite(d.alpha)) {
    return Status::Error("distortion coefficients must be finite");
  }
  if (lens == LensModel::kKannalaBrandt && (d.p1 != 0 || d.p2 != 0 || d.k5 != 0 || d.k6 != 0)) {
    return Status::Error("a Kannala-Brandt lens has k1 k2 k3 k4 only: p1, p2, k5 and k6 must be zero");
  }
  if (lens == LensModel::kDoubleSphere) {
    if (!(d.k1 == 0 && d.k2 == 0 && d.p1 == 0 && d.p2 == 0 && d.k3 == 0 && d.k4 == 0 && d.k5 == 0 && d.k6 == 0)) {
      return Status::Error("a double sphere lens has xi and alpha only: k1..k6, p1 and p2 must be zero");
    }
    // The paper's ranges: alpha in [0, 1]; xi in [-1, 1] (the model's two spheres).
    if (!(d.alpha >= 0 && d.alpha <= 1)) return Status::Error("double sphere alpha " + FormatNumber(d.alpha, 6) + ": must be in [0, 1]");
    if (!(d.xi >= -1 && d.xi <= 1)) return Status::Error("double sphere xi " + FormatNumber(d.xi, 6) + ": must be in [-1, 1]");
  } else if (lens == LensModel::kSplined) {
    if (!d.IsZero()) return Status::Error("a splined lens has knots, not distortion coefficients: they must be zero");
    if (!spline) return Status::Error("a splined lens needs its knot grid and knots");
    if (Status s = spline->model.Validate(); !s.ok()) return s.WithContext("splined model");
    const size_t n = spline->model.NumParameters() - 4;
    if (spline->knots.size() != n) {
      return Status::Error("a " + spline->model.Name() + " lens has " + std::to_string(n) + " knot values (2 per knot), got " +
                           std::to_string(spline->knots.size()));
    }
    for (size_t i = 0; i < n; ++i) {
      if (!Finite(spline->knots[i])) return Status::Error("knot " + std::to_string(i) + " is not finite");
    }
  } else if (d.xi != 0 || d.alpha != 0) {
    return Status::Error(std::string("xi and alpha are double sphere parameters: a ") + LensModelName(lens) +
                         " lens has none");
  }
  return Status::Ok();
}

const char* LensModelName(LensModel lens) {
  switch (lens) {
    case LensModel::kKannalaBrandt: return "kannala_brandt";
    case LensModel::kDoubleSphere: return "double_sphere";
    case LensModel::kSplined: return "splined_stereographic";
    case LensModel::kBrownConrady: break;
  }
  return "brown_conrady";
}

IntrinsicParameters Intrinsics::Parameters() const {
  const Distortion& d = distortion;
  if (lens == LensModel::kDoubleSphere) return {fx_px, fy_px, cx_px, cy_px, d.xi, d.alpha, 0, 0, 0, 0, 0, 0};
  if (lens == LensModel::kSplined) return {fx_px, fy_px, cx_px, cy_px, 0, 0, 0, 0, 0, 0, 0, 0};
  return {fx_px, fy_px, cx_px, cy_px, d.k1, d.k2, d.p1, d.p2, d.k3, d.k4, d.k5, d.k6};
}

void Intrinsics::SetParameters(const IntrinsicParameters& p) {
  fx_px = p[0];
  fy_px = p[1];
  cx_px = p[2];
  cy_px = p[3];
  distortion = Distortion{};
  if (lens == LensModel::kDoubleSphere) {
    distortion.xi = p[4];
    distortion.alpha = p[5];
  } else if (lens != LensModel::kSplined) {
    distortion = {p[4], p[5], p[6], p[7], p[8], p[9], p[10], p[11]};
  }
}

Eigen::VectorXd CameraParameterVector(const Intrinsics& camera) {
  const size_t knots = camera.spline ? camera.spline->knots.size() : 0;
  Eigen::VectorXd v(kNumIntrinsicParameters + knots);
  const IntrinsicParameters p = camera.Parameters();
  for (int i = 0; i < kNumIntrinsicParameters; ++i) v(i) = p[i];
  for (size_t i = 0; i < knots; ++i) v(kNumIntrinsicParameters + i) = camera.spline->knots[i];
  return v;
}

void SetCameraParameterVector(const Eigen::VectorXd& v, Intrinsics* camera) {
  IntrinsicParameters p;
  for (int i = 0; i < kNumIntrinsicParameters; ++i) p[i] = v(i);
  camera->SetParameters(p);
  if (!camera->spline) return;
  SplineSurface surface{camera->spline->model, std::vector<double>(v.data() + kNumIntrinsicParameters, v.data() + v.size())};
  camera->spline = std::make_shared<const SplineSurface>(std::move(surface));
}

Eigen::Vector2d PixelFromNormalized(const Intrinsics& camera, const Eigen::Vector2d& k) {
  if (camera.lens == LensModel::kSplined) {
    Eigen::Vector2d pixel = Eigen::Vector2d::Constant(std::numeric_limits<double>::quiet_NaN());
    PixelFromCamera(camera, Eigen::Vector3d(k(0), k(1), 1.0), &pixel);
    return pixel;
  }
  const IntrinsicParameters p = camera.Parameters();
  return PixelFromNormalized(p.data(), k, camera.lens);
}

Eigen::Matrix2d PixelFromNormalizedJacobian(const Intrinsics& camera, const Eigen::Vector2d& k) {
  using Jet = ceres::Jet<double, 2>;
  const IntrinsicParameters p = camera.Parameters();
  Jet pj[kNumIntrinsicParameters];
  for (int i = 0; i < kNumIntrinsicParameters; ++i) pj[i] = Jet(p[i]);
  const Eigen::Matrix<Jet, 2, 1> kj(Jet(k(0), 0), Jet(k(1), 1));
  Eigen::Matrix<Jet, 2, 1> pixel = PixelFromNormalized(pj, kj, camera.lens);
  if (camera.lens == LensModel::kSplined) {
    PixelFromCamera<Jet, Jet>(pj, Eigen::Matrix<Jet, 3, 1>(kj(0), kj(1), Jet(1.0)), camera.lens, &pixel, M_PI,
                              camera.spline.get());
  }
  Eigen::Matrix2d jacobian;
  jacobian.row(0) = pixel(0).v.transpose();
  jacobian.row(1) = pixel(1).v.transpose();
  return jacobian;
}

CameraProjection::CameraProjection(const Intrinsics& camera)
    : camera_(camera), parameters_(camera.Parameters()), max_theta_(M_PI) {
  if (camera.lens == LensModel::kKannalaBrandt) {
    const IntrinsicParameters& p = parameters_;
    const double kb4[kKb4Parameters] = {p[0], p[1], p[2], p[3], p[4], p[5], p[8], p[9]};
    max_theta_ = Kb4MaxTheta(kb4);
  }
}

bool CameraProjection::Project(const Eigen::Vector3d& x, Eigen::Vector2d* pixel) const {
  return PixelFromCamera<double, double>(parameters_.data(), x, camera_.lens, pixel, max_theta_, camera_.spline.get());
}

StatusOr<Eigen::Vector3d> CameraProjection::Bearing(const Eigen::Vector2d& pixel) const {
  if (!pixel.allFinite()) return Status::Error("pixel coordinate is not finite");
  const IntrinsicParameters& p = parameters_;
  Eigen::Vector3d bearing;
  bool ok = false;
  if (camera_.lens == LensModel::kKannalaBrandt) {
    const double kb4[kKb4Parameters] = {p[0], p[1], p[2], p[3], p[4], p[5], p[8], p[9]};
    ok = UnprojectKb4(kb4, pixel, max_theta_, &bearing);
  } else if (camera_.lens == LensModel::kDoubleSphere) {
    ok = UnprojectDs(p.data(), pixel, &bearing);
  } else if (camera_.lens == LensModel::kSplined) {
    if (!camera_.spline) return Status::Error("a splined lens without its knots cannot unproject");
    return UnprojectSplined(camera_.spline->model, p.data(), camera_.spline->knots.data(), pixel);
  } else {
    StatusOr<Eigen::Vector2d> k = NormalizedFromPixel(camera_, pixel);
    if (!k.ok()) return k.status();
    return Eigen::Vector3d(k->x(), k->y(), 1.0).normalized();
  }
  if (!ok) {
    return Status::Error("cannot unproject pixel (" + FormatNumber(pixel(0), 6) + ", " + FormatNumber(pixel(1), 6) +
                         "): beyond the " + LensModelName(camera_.lens) + " model's field");
  }
  return bearing;
}

bool PixelFromCamera(const Intrinsics& camera, const Eigen::Vector3d& x, Eigen::Vector2d* pixel) {
  return CameraProjection(camera).Project(x, pixel);
}

StatusOr<Eigen::Vector3d> BearingFromPixel(const Intrinsics& camera, const Eigen::Vector2d& pixel) {
  return CameraProjection(camera).Bearing(pixel);
}

StatusOr<Eigen::Vector2d> NormalizedFromPixel(const Intrinsics& camera,
                                              const Eigen::Vector2d& pixel) {
  if (!pixel.allFinite()) return Status::Error("pixel coordinate is not finite");
  const Eigen::Vector2d distorted((pixel(0) - camera.cx_px) / camera.fx_px,
                                  (pixel(1) - camera.cy_px) / camera.fy_px);
  if (camera.lens != LensModel::kBrownConrady) {
    StatusOr<Eigen::Vector3d> b = BearingFromPixel(camera, pixel);
    if (!b.ok()) return b.status();
    const Eigen::Vector3d& bearing = *b;
    if (!(bearing(2) > 1e-9)) {
      return Status::Error("pixel (" + FormatNumber(pixel(0), 6) + ", " + FormatNumber(pixel(1), 6) +
                           ") looks 90 deg or more off the axis: no normalized coordinate");
    }
    return Eigen::Vector2d(bearing(0) / bearing(2), bearing(1) / bearing(2));
  }
  if (camera.distortion.IsZero()) return distorted;
  // Newton's method on distort(k) = distorted, from k = distorted. Converges quadratically in
  // the model's invertible region; the tolerance is far below any pixel noise (1e-14 in k is
  // < 1e-10 px for any focal length under 1e4 px).
  Eigen::Vector2d k = distorted;
  const IntrinsicParameters p = camera.Parameters();
  for (int iteration = 0; iteration < 50; ++iteration) {
    const Eigen::Vector2d residual = Distort(p.data(), k) - distorted;
    Eigen::Matrix2d jacobian = PixelFromNormalizedJacobian(camera, k);
    jacobian.row(0) /= camera.fx_px;
    jacobian.row(1) /= camera.fy_px;
    const double det = jacobian.determinant();
    if (residual.norm() < 1e-14 * (1.0 + distorted.norm())) {
      // A root where the model folds over (det <= 0) or points the other way is spurious:
      // the pixel lies beyond the radius the distortion model can reach.
      if (det > 0 && k.dot(distorted) >= 0) return k;
      break;
    }
    if (!(std::abs(det) > 1e-12)) break;
    k -= jacobian.inverse() * residual;
    if (!k.allFinite()) break;
  }
  return Status::Error("cannot undistort pixel (" + FormatNumber(pixel(0), 6) + ", " +
                       FormatNumber(pixel(1), 6) + "): outside the distortion model's range");
}

int ImageCell(const Eigen::Vector2d& px, int width_px, int height_px, int cols, int rows) {
  const int col = std::clamp(static_cast<int>(px(0) / width_px * cols), 0, cols - 1);
  const int row = std::clamp(static_cast<int>(px(1) / height_px * rows), 0, rows - 1);
  return row * cols + col;
}

Eigen::Vector2d ImageCellCentre(int cell, int width_px, int height_px, int cols, int rows) {
  return Eigen::Vector2d((cell % cols + 0.5) * width_px / cols, (cell / cols + 0.5) * height_px / rows);
}

}  // namespace p4pcal
