// SPDX-License-Identifier: Apache-2.0
// Camera intrinsics and the projection model (seed eq. 1-2 plus Brown-Conrady distortion).
//
//   k = (X_c / Z_c, Y_c / Z_c)                     normalized image coordinate (seed eq. 2)
//   d = distort(k)                                  OpenCV's model, coefficients
//                                                   (k1 k2 p1 p2 k3 k4 k5 k6): radial
//                                                   (1 + k1 r^2 + k2 r^4 + k3 r^6) /
//                                                   (1 + k4 r^2 + k5 r^4 + k6 r^6), tangential p1 p2
//   pixel = (fx * d_x + cx, fy * d_y + cy)          OpenCV pixel convention: integer
//                                                   coordinates are pixel centres, origin at
//                                                   the top-left pixel, x right, y down.
#pragma once

#include <array>
#include <limits>
#include <memory>
#include <string>
#include <vector>
#include <type_traits>

#include <Eigen/Core>

#include "p4pcal/base/error.h"
#include "p4pcal/base/lens_models.h"
#include "p4pcal/base/splined_model.h"

namespace p4pcal {

// Brown-Conrady distortion in OpenCV's coefficient order, with OpenCV's rational model
// (k4 k5 k6 in the denominator; all zero for the usual five-coefficient model).
// The double sphere lens (LensModel::kDoubleSphere) has xi and alpha instead (slots 4 and 5 of the
// parameter order below); they are zero for the other lenses.
struct Distortion {
  double k1 = 0.0, k2 = 0.0, p1 = 0.0, p2 = 0.0, k3 = 0.0;
  double k4 = 0.0, k5 = 0.0, k6 = 0.0;
  double xi = 0.0, alpha = 0.0;
  bool IsZero() const {
    return k1 == 0 && k2 == 0 && p1 == 0 && p2 == 0 && k3 == 0 && k4 == 0 && k5 == 0 && k6 == 0 && xi == 0 &&
           alpha == 0;
  }
  bool IsRational() const { return k4 != 0 || k5 != 0 || k6 != 0; }
};

// The number of intrinsic parameters and their order in every parameter vector and
// covariance: fx, fy, cx, cy (px), k1, k2, p1, p2, k3, k4, k5, k6 (OpenCV's order); for the
// double sphere lens xi, alpha in slots 4 and 5 (the rest zero).
inline constexpr int kNumIntrinsicParameters = 12;
using IntrinsicParameters = std::array<double, kNumIntrinsicParameters>;
using IntrinsicsCovariance = Eigen::Matrix<double, kNumIntrinsicParameters, kNumIntrinsicParameters>;


// The largest image p4pcal takes, px (2^28, e.g. 16384 x 16384): a camera's image size, an image
// decoded for detection, a calibration's image size.
inline constexpr long long kMaxImagePixels = 1ll << 28;

// The lens model the coefficients belong to. kBrownConrady: OpenCV's model above.
// kKannalaBrandt: OpenCV's cv::fisheye (lens_models.h kb4), its k1 k2 k3 k4 in the Distortion
// fields of those names (slots 4, 5, 8, 9 of the parameter order below; p1 p2 k5 k6 zero). For
// kKannalaBrandt zero coefficients are the equidistant lens (r = f theta), not the pinhole.
// kDoubleSphere: lens_models.h ds, xi and alpha in slots 4 and 5 (Distortion::xi, alpha).
// kSplined: mrcal's splined stereographic model (splined_model.h), its core (fx, fy, cx, cy) in
// slots 0-3 (the rest zero) and its knot grid and knots in Intrinsics::spline.
enum class LensModel { kBrownConrady, kKannalaBrandt, kDoubleSphere, kSplined };
// brown_conrady, kannala_brandt, double_sphere, splined_stereographic
const char* LensModelName(LensModel lens);

// A splined lens's knot grid and its 2 nx ny knots (Delta u_x, Delta u_y interleaved, row by row:
// mrcal's order), shared by the copies of a camera (a camera is copied often; 1200 knots are not).
struct SplineSurface {
  SplinedModel model;
  std::vector<double> knots;
};

// "fx", "fy", "cx", "cy", "k1", "k2", "p1", "p2", "k3", "k4", "k5", "k6" (index in the order
// above); for the double sphere lens "xi" and "alpha" at 4 and 5.
const char* IntrinsicParameterName(int index, LensModel lens = LensModel::kBrownConrady);
// The index of a name above, of any lens ("xi" is 4, as "k1" is); -1 when it is none of them.
int IntrinsicParameterIndex(const std::string& name);

struct Intrinsics {
  LensModel lens = LensModel::kBrownConrady;
  double fx_px = 0.0;
  double fy_px = 0.0;
  double cx_px = 0.0;
  double cy_px = 0.0;
  int width_px = 0;
  int height_px = 0;
  Distortion distortion;
  std::shared_ptr<const SplineSurface> spline;  // kSplined only

  // From the lens focal length and the pixel pitch: fx = f / pixel_width.
  static Intrinsics FromFocalLength(double focal_length_mm, double pixel_width_um,
                                    double pixel_height_um, double cx_px, double cy_px,
                                    int width_px, int height_px);

  // Focal lengths of at least 1 px, finite; an image size of positive sides and at most
  // kMaxImagePixels; finite principal point and coefficients; a splined lens's grid valid and its
  // 2 nx ny knots finite, and no distortion coefficients. Names the field.
  Status Validate() const;

  IntrinsicParameters Parameters() const;
  void SetParameters(const IntrinsicParameters& parameters);
};

// A camera's parameters as one vector, the order of every covariance that spans them: the 12 of
// IntrinsicParameters, then a splined lens's knots (2 nx ny). Setting them copies the knots anew.
Eigen::VectorXd CameraParameterVector(const Intrinsics& camera);
void SetCameraParameterVector(const Eigen::VectorXd& parameters, Intrinsics* camera);

// Applies the distortion to a normalized coordinate k (templated so Ceres Jets pass through;
// the parameters may be plain doubles while k carries derivatives).
template <typename T, typename P = T>
Eigen::Matrix<T, 2, 1> Distort(const P* parameters, const Eigen::Matrix<T, 2, 1>& k) {
  const P& k1 = parameters[4];
  const P& k2 = parameters[5];
  const P& p1 = parameters[6];
  const P& p2 = parameters[7];
  const P& k3 = parameters[8];
  const P& k4 = parameters[9];
  const P& k5 = parameters[10];
  const P& k6 = parameters[11];
  bool rational = true;
  if constexpr (std::is_same_v<P, double>) {
    // Constant coefficients that are all zero: the identity (most rigs' designs).
    if (k1 == 0.0 && k2 == 0.0 && p1 == 0.0 && p2 == 0.0 && k3 == 0.0 && k4 == 0.0 &&
        k5 == 0.0 && k6 == 0.0) {
      return k;
    }
    rational = k4 != 0.0 || k5 != 0.0 || k6 != 0.0;
  }
  const T x = k(0), y = k(1);
  const T r2 = x * x + y * y;
  T radial = T(1.0) + r2 * (k1 + r2 * (k2 + r2 * k3));
  if (rational) radial /= T(1.0) + r2 * (k4 + r2 * (k5 + r2 * k6));
  const T xy2 = T(2.0) * x * y;
  return Eigen::Matrix<T, 2, 1>(x * radial + p1 * xy2 + p2 * (r2 + T(2.0) * x * x),
                                y * radial + p1 * (r2 + T(2.0) * y * y) + p2 * xy2);
}

// Pixel of a normalized coordinate through the full model; `parameters` in the order above (NaN for
// a splined lens, whose knots are not among them: PixelFromNormalized(camera, k) takes them).
template <typename T, typename P = T>
Eigen::Matrix<T, 2, 1> PixelFromNormalized(const P* parameters, const Eigen::Matrix<T, 2, 1>& k, LensModel lens) {
  if (lens == LensModel::kKannalaBrandt) {
    const P kb4[kKb4Parameters] = {parameters[0], parameters[1], parameters[2], parameters[3],
                                   parameters[4], parameters[5], parameters[8], parameters[9]};
    Eigen::Matrix<T, 2, 1> pixel;
    // (k, 1) is in front of the camera, less than 90 deg off the axis: within any field.
    ProjectKb4<T, P>(kb4, Eigen::Matrix<T, 3, 1>(k(0), k(1), T(1.0)), 4.0, &pixel);
    return pixel;
  }
  if (lens == LensModel::kDoubleSphere || lens == LensModel::kSplined) {  // a splined lens needs its knots: NaN
    const T nan = T(std::numeric_limits<double>::quiet_NaN());
    if (lens == LensModel::kSplined) return Eigen::Matrix<T, 2, 1>(nan, nan);
    Eigen::Matrix<T, 2, 1> pixel(nan, nan);
    ProjectDs<T, P>(parameters, Eigen::Matrix<T, 3, 1>(k(0), k(1), T(1.0)), &pixel);  // NaN outside its region
    return pixel;
  }
  const Eigen::Matrix<T, 2, 1> d = Distort<T, P>(parameters, k);
  return Eigen::Matrix<T, 2, 1>(parameters[0] * d(0) + parameters[2],
                                parameters[1] * d(1) + parameters[3]);
}

Eigen::Vector2d PixelFromNormalized(const Intrinsics& camera, const Eigen::Vector2d& k);

// Pixel of a point x in the camera frame through the full model: false (pixel untouched) where
// the model does not image it: not in front of the image plane (Brown-Conrady), more than
// `max_theta` rad off the axis (Kannala-Brandt: pass Kb4MaxTheta for its valid field; the default
// is every direction but the back pole), outside the projection region (double sphere). This is
// how every estimate sees a point: a fisheye lens images points 90 deg and more off the axis,
// which no normalized coordinate X / Z reaches.
// A splined lens (kSplined) needs its `spline` (false without it): the knots are constants here,
// and their derivatives come from SplinedPatchOf's weights.
template <typename T, typename P = T>
bool PixelFromCamera(const P* parameters, const Eigen::Matrix<T, 3, 1>& x, LensModel lens,
                     Eigen::Matrix<T, 2, 1>* pixel, double max_theta = 3.14159265358979,
                     const SplineSurface* spline = nullptr) {
  if (lens == LensModel::kSplined) {
    return spline != nullptr && ProjectSplined<T, P, double>(spline->model, parameters, spline->knots.data(), x, pixel);
  }
  if (lens == LensModel::kKannalaBrandt) {
    const P kb4[kKb4Parameters] = {parameters[0], parameters[1], parameters[2], parameters[3],
                                   parameters[4], parameters[5], parameters[8], parameters[9]};
    return ProjectKb4<T, P>(kb4, x, max_theta, pixel);
  }
  if (lens == LensModel::kDoubleSphere) return ProjectDs<T, P>(parameters, x, pixel);
  if (!(x(2) > T(0.0))) return false;
  *pixel = PixelFromNormalized<T, P>(parameters, Eigen::Matrix<T, 2, 1>(x(0) / x(2), x(1) / x(2)), lens);
  return true;
}

// A camera's projection and unprojection within its lens's valid field, with what that costs
// to find done once (a Kannala-Brandt lens's field, Kb4MaxTheta: a scan of its polynomial): for
// loops over many points or pixels.
class CameraProjection {
 public:
  explicit CameraProjection(const Intrinsics& camera);
  // PixelFromCamera within the field.
  bool Project(const Eigen::Vector3d& x, Eigen::Vector2d* pixel) const;
  // The unit bearing (camera frame) of a pixel: the inverse of Project, for every lens
  // (Brown-Conrady by NormalizedFromPixel). Fails, naming the pixel, outside the model's field.
  StatusOr<Eigen::Vector3d> Bearing(const Eigen::Vector2d& pixel) const;
  double max_theta_rad() const { return max_theta_; }  // the field's half angle (pi: no limit)

 private:
  Intrinsics camera_;
  IntrinsicParameters parameters_;
  double max_theta_;
};

// The cell (row-major) of an image of width x height px cut into cols x rows equal cells that holds
// pixel `px`, pixels beyond the edges in the edge cells: the coverage check, the residual-pattern
// test and their figures bin alike.
int ImageCell(const Eigen::Vector2d& px, int width_px, int height_px, int cols, int rows);
// The centre (px, as ImageCell bins: cell k spans [k w / cols, (k + 1) w / cols)) of cell `cell`.
Eigen::Vector2d ImageCellCentre(int cell, int width_px, int height_px, int cols, int rows);

// One-off forms of CameraProjection's.
bool PixelFromCamera(const Intrinsics& camera, const Eigen::Vector3d& x, Eigen::Vector2d* pixel);
StatusOr<Eigen::Vector3d> BearingFromPixel(const Intrinsics& camera, const Eigen::Vector2d& pixel);

// d pixel / d k at k (2x2), through the distortion.
Eigen::Matrix2d PixelFromNormalizedJacobian(const Intrinsics& camera, const Eigen::Vector2d& k);

// Inverse of PixelFromNormalized: removes the distortion by Newton iteration. Fails, naming the
// pixel, when the iteration does not converge (a pixel outside the model's invertible region).
StatusOr<Eigen::Vector2d> NormalizedFromPixel(const Intrinsics& camera,
                                              const Eigen::Vector2d& pixel);

}  // namespace p4pcal
