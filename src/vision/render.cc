// SPDX-License-Identifier: Apache-2.0
#include "p4pcal/vision/render.h"

#include <cmath>
#include <optional>
#include <sstream>

#include <Eigen/Dense>
#include <opencv2/imgproc.hpp>
#include <yaml-cpp/yaml.h>

#include "p4pcal/base/camera.h"
#include "p4pcal/base/io.h"
#include "p4pcal/base/pose.h"
#include "p4pcal/base/target.h"
#include "vision/coded_pattern.h"

namespace p4pcal {
namespace {

// The pattern in target coordinates: reflectance in [0, 1] (0 dark, 1 light, 0.5 outside) and
// the distance (mm) from (x, y) to the nearest edge of the pattern.
class Pattern {
 public:
  // `codes`: LoadCodebook(target) for a coded target, else null; it must outlive the pattern.
  Pattern(const PlanarTarget& target, const internal::MarkerCodebook* codes) : target_(target) {
    if (codes != nullptr) {
      coded_.emplace(target, *codes);
    } else if (target.type == TargetType::kCheckerboard) {
      origin_ = target.points_mm.front();
      pitch_ = target.points_mm[1](0) - target.points_mm[0](0);
    } else if (target.type == TargetType::kSquare) {
      radius_ = MarkerRadiusMm(target);
      const double a = target.spacing_mm / 2 + 3 * radius_;
      plate_lo_ = Eigen::Vector2d(-a, -a);
      plate_hi_ = Eigen::Vector2d(a, a);
    } else {
      const double pitch = target.spacing_mm;
      radius_ = MarkerRadiusMm(target);
      plate_lo_ = target.points_mm.front();
      plate_hi_ = plate_lo_;
      for (const auto& p : target.points_mm) {
        plate_lo_ = plate_lo_.cwiseMin(p);
        plate_hi_ = plate_hi_.cwiseMax(p);
      }
      plate_lo_ -= Eigen::Vector2d::Constant(pitch);
      plate_hi_ += Eigen::Vector2d::Constant(pitch);
    }
  }

  double Value(const Eigen::Vector2d& x, double* edge_distance) const {
    if (coded_) return coded_->Value(x, edge_distance);
    if (target_.type == TargetType::kCheckerboard) {
      // Squares (i, j) span origin + [i, i + 1] x [j, j + 1] pitch: the board is i in [-1, cols - 1],
      // j in [-1, rows - 1]; one light square of plate around it; background beyond.
      const Eigen::Vector2d u = (x - origin_) / pitch_;
      const double fi = std::floor(u(0)), fj = std::floor(u(1));
      const int cols = target_.cols, rows = target_.rows;
      // Distance (in pitches, a lower bound outside) from u to the rectangle [lo, hi]'s outline.
      auto outline = [&](double lo_x, double lo_y, double hi_x, double hi_y) {
        return std::min({std::abs(u(0) - lo_x), std::abs(u(0) - hi_x), std::abs(u(1) - lo_y), std::abs(u(1) - hi_y)});
      };
      const bool board = fi >= -1 && fi <= cols - 1 && fj >= -1 && fj <= rows - 1;
      const bool plate = fi >= -2 && fi <= cols && fj >= -2 && fj <= rows;
      const double plate_edge = outline(-2, -2, cols + 1, rows + 1);
      if (board) {
        const double du = std::min(u(0) - fi, fi + 1 - u(0)), dv = std::min(u(1) - fj, fj + 1 - u(1));
        *edge_distance = std::min(du, dv) * pitch_;
        return (static_cast<long>(fi + fj) % 2 == 0) ? 0.0 : 1.0;
      }
      *edge_distance = (plate ? std::min(plate_edge, outline(-1, -1, cols, rows)) : plate_edge) * pitch_;
      return plate ? 1.0 : 0.5;
    }
    const bool inside_plate = (x.array() >= plate_lo_.array()).all() && (x.array() <= plate_hi_.array()).all();
    double nearest = 1e300;
    for (const auto& c : target_.points_mm) nearest = std::min(nearest, (x - c).norm());
    const double plate_edge = std::min((x - plate_lo_).cwiseAbs().minCoeff(), (x - plate_hi_).cwiseAbs().minCoeff());
    *edge_distance = std::min(std::abs(nearest - radius_), plate_edge);
    if (!inside_plate) return 0.5;
    const bool disk = nearest < radius_;
    if (target_.type == TargetType::kSquare) return disk ? 1.0 : 0.0;
    return disk ? 0.0 : 1.0;
  }

 private:
  const PlanarTarget& target_;
  std::optional<internal::CodedPattern> coded_;
  Eigen::Vector2d origin_ = Eigen::Vector2d::Zero();
  double pitch_ = 1.0, radius_ = 0.0;
  Eigen::Vector2d plate_lo_ = Eigen::Vector2d::Zero(), plate_hi_ = Eigen::Vector2d::Zero();
};

}  // namespace

Status RenderOptions::Validate() const {
  if (supersampling < 1 || supersampling > 64) return Status::Error("supersampling must be in 1..64");
  if (!(blur_sigma_px >= 0 && blur_sigma_px <= kMaxBlurSigmaPx)) {
    return Status::Error("blur must be in 0.." + FormatNumber(kMaxBlurSigmaPx) + " px");
  }
  if (!(noise_dn >= 0 && noise_dn <= 255)) return Status::Error("noise must be in 0..255 DN");
  for (double v : {dark_dn, light_dn, background_dn}) {
    if (!(v >= 0 && v <= 255)) return Status::Error("grey levels must be in 0..255 DN");
  }
  return Status::Ok();
}

namespace {

// Where the ray through an image position meets the target plane.
class RayToTarget {
 public:
  // Undistorted normalized coordinates at pixel corners (u - 1/2, v - 1/2): by Newton on a grid
  // every kStep pixels, interpolated bilinearly in between and inside pixels. Without
  // distortion the map is affine and interpolation exact; with it the error grows as kStep^2:
  // measured against Newton at random points, at most 9e-4 px with kStep = 4 and so ~2.3e-4 px
  // with 2 for a strongly distorted camera (k1 = -0.21): 100 times below the 0.03 px that
  // detection is held to.
  RayToTarget(const Intrinsics& camera, const Pose& camera_from_target)
      : gw_((camera.width_px + kStep) / kStep + 1), gh_((camera.height_px + kStep) / kStep + 1),
        grid_(static_cast<size_t>(gw_) * gh_) {
    // A fisheye lens's rays pass 90 deg off the axis: its grid holds unit bearings (NaN beyond the
    // model's field: the image circle's outside sees background); a pinhole's holds (k, 1),
    // affine in the pixel without distortion.
    const CameraProjection projection(camera);
    const bool pinhole = camera.lens == LensModel::kBrownConrady;
    for (int j = 0; j < gh_; ++j) {
      for (int i = 0; i < gw_; ++i) {
        const Eigen::Vector2d pixel(i * kStep - 0.5, j * kStep - 0.5);
        Eigen::Vector3d ray = Eigen::Vector3d::Constant(NAN);
        if (pinhole) {
          if (StatusOr<Eigen::Vector2d> k = NormalizedFromPixel(camera, pixel); k.ok()) ray << *k, 1.0;
        } else if (StatusOr<Eigen::Vector3d> b = projection.Bearing(pixel); b.ok()) {
          ray = *b;
        }
        grid_[j * gw_ + i] = ray;
      }
    }
    Eigen::Matrix3d hom;
    hom << camera_from_target.rotation.col(0), camera_from_target.rotation.col(1), camera_from_target.translation_mm;
    inv_ = hom.inverse();
  }

  // The ray at any image position (x, y) (pixel-centre coordinates), interpolated on the grid.
  Eigen::Vector3d RayAt(double x, double y) const {
    const double gx = std::clamp((x + 0.5) / kStep, 0.0, gw_ - 1.000001);
    const double gy = std::clamp((y + 0.5) / kStep, 0.0, gh_ - 1.000001);
    const int i = static_cast<int>(gx), j = static_cast<int>(gy);
    const double a = gx - i, b = gy - j;
    return Eigen::Vector3d((1 - a) * (1 - b) * grid_[j * gw_ + i] + a * (1 - b) * grid_[j * gw_ + i + 1] +
                           (1 - a) * b * grid_[(j + 1) * gw_ + i] + a * b * grid_[(j + 1) * gw_ + i + 1]);
  }
  // Target coordinates of a ray: X ~ H^-1 ray with H = [r1 r2 t]; rays that meet the plane
  // behind the camera see background.
  bool TargetPoint(double x, double y, Eigen::Vector2d* X) const {
    const Eigen::Vector3d p = inv_ * RayAt(x, y);
    if (!(p(2) > 0) || !p.allFinite()) return false;  // depth along the ray must be positive
    *X = p.head<2>() / p(2);
    return true;
  }

 private:
  static constexpr int kStep = 2;
  int gw_, gh_;
  std::vector<Eigen::Vector3d> grid_;
  Eigen::Matrix3d inv_;
};

// The DN of the scene at image points: the pattern's reflectance through the rays, supersampled.
class Shader {
 public:
  Shader(const RayToTarget& rays, const Pattern& pattern, const RenderOptions& options)
      : rays_(rays), pattern_(pattern), options_(options) {}

  // The value at (x, y) if the pattern is uniform over a square of half-size `half` px around
  // it: the edge distance exceeds the square's footprint on the target (twice the distance to
  // its corners, generously). Returns false where it is not uniform.
  bool Uniform(double x, double y, double half, double* value) const {
    Eigen::Vector2d centre = Eigen::Vector2d::Zero();
    const bool centre_hits = rays_.TargetPoint(x, y, &centre);
    double footprint = 0;
    const double dx[4] = {-half, half, -half, half}, dy[4] = {-half, -half, half, half};
    for (int c = 0; c < 4; ++c) {
      Eigen::Vector2d corner = Eigen::Vector2d::Zero();
      if (rays_.TargetPoint(x + dx[c], y + dy[c], &corner) != centre_hits) return false;  // the horizon
      if (centre_hits) footprint = std::max(footprint, 2.0 * (corner - centre).norm());
    }
    if (!centre_hits) {
      *value = options_.background_dn;
      return true;
    }
    double edge = 0;
    *value = Dn(pattern_.Value(centre, &edge));
    return edge > footprint;
  }

  // The mean DN of pixel (u, v)'s n x n supersamples.
  double Supersampled(int u, int v) const {
    const int n = options_.supersampling;
    double sum = 0;
    for (int j = 0; j < n; ++j) {
      for (int i = 0; i < n; ++i) {
        Eigen::Vector2d X;
        double unused = 0;
        sum += rays_.TargetPoint(u - 0.5 + (i + 0.5) / n, v - 0.5 + (j + 0.5) / n, &X) ? Dn(pattern_.Value(X, &unused))
                                                                                     : options_.background_dn;
      }
    }
    return sum / (n * n);
  }

 private:
  // Reflectance label (0 dark, 1 light, 0.5 background) to DN; pixels average DN, not labels.
  double Dn(double label) const {
    return label == 0.0 ? options_.dark_dn : label == 1.0 ? options_.light_dn : options_.background_dn;
  }

  const RayToTarget& rays_;
  const Pattern& pattern_;
  const RenderOptions& options_;
};

// The image in DN (float), before blur and noise: each pixel the mean of its supersamples, a
// whole block or pixel at once where the pattern is uniform over it.
cv::Mat ShadeDn(const RayToTarget& rays, const Pattern& pattern, const RenderOptions& options, int w, int h) {
  const Shader shader(rays, pattern, options);
  cv::Mat dn(h, w, CV_32F);
  constexpr int kBlock = 8;  // blocks of pixels that lie wholly on one colour are filled at once
  for (int by = 0; by < h; by += kBlock) {
    for (int bx = 0; bx < w; bx += kBlock) {
      const int bw = std::min(kBlock, w - bx), bh = std::min(kBlock, h - by);
      double block_value = 0;
      if (shader.Uniform(bx + 0.5 * (bw - 1), by + 0.5 * (bh - 1), 0.5 * std::max(bw, bh), &block_value)) {
        dn(cv::Rect(bx, by, bw, bh)).setTo(block_value);
        continue;
      }
      for (int v = by; v < by + bh; ++v) {
        for (int u = bx; u < bx + bw; ++u) {
          double pixel_value = 0;
          dn.at<float>(v, u) = static_cast<float>(shader.Uniform(u, v, 0.5, &pixel_value) ? pixel_value
                                                                                          : shader.Supersampled(u, v));
        }
      }
    }
  }
  return dn;
}

// Optical blur and sensor noise, in place.
void AddBlurAndNoise(const RenderOptions& options, cv::Mat& dn) {
  if (options.blur_sigma_px > 0) cv::GaussianBlur(dn, dn, cv::Size(0, 0), options.blur_sigma_px);
  if (options.noise_dn > 0) {
    cv::Mat noise(dn.rows, dn.cols, CV_32F);
    cv::RNG rng(options.seed);
    rng.fill(noise, cv::RNG::NORMAL, 0.0, options.noise_dn);
    dn += noise;
  }
}

StatusOr<RenderedImage> RenderUnguarded(const Intrinsics& camera, const PlanarTarget& target,
                                        const Pose& camera_from_target, const RenderOptions& options) {
  if (Status s = options.Validate(); !s.ok()) return s;
  if (Status s = camera.Validate(); !s.ok()) return s.WithContext("camera");
  if (Status s = camera_from_target.Validate(); !s.ok()) return s;
  if (camera.width_px > 20000 || camera.height_px > 20000) return Status::Error("image too large to render");
  RenderedImage out;
  StatusOr<std::vector<Eigen::Vector2d>> truth = ProjectTarget(camera, camera_from_target, target);
  if (!truth.ok()) return truth.status();
  out.truth_px = *truth;
  const int w = camera.width_px, h = camera.height_px;
  const RayToTarget rays(camera, camera_from_target);
  std::optional<internal::MarkerCodebook> codes;
  if (target.coded()) {
    StatusOr<internal::MarkerCodebook> loaded = internal::LoadCodebook(target);
    if (!loaded.ok()) return loaded.status();
    codes = std::move(*loaded);
  }
  const Pattern pattern(target, codes ? &*codes : nullptr);
  cv::Mat dn = ShadeDn(rays, pattern, options, w, h);
  AddBlurAndNoise(options, dn);
  dn.convertTo(out.image, CV_8U);  // rounds and saturates to 0..255
  return out;
}

}  // namespace

StatusOr<RenderedImage> RenderTarget(const Intrinsics& camera, const PlanarTarget& target,
                                     const Pose& camera_from_target, const RenderOptions& options) {
  try {
    return RenderUnguarded(camera, target, camera_from_target, options);
  } catch (const std::bad_alloc&) {
    return Status::Error("out of memory rendering " + std::to_string(camera.width_px) + "x" +
                         std::to_string(camera.height_px) + " px");
  } catch (const std::exception& e) {
    return Status::Error(std::string("cannot render: ") + e.what());
  }
}


StatusOr<cv::Mat> RenderSheet(const PlanarTarget& target, double dots_per_mm, const std::string& caption) {
  if (!(dots_per_mm > 0 && dots_per_mm <= 100)) return Status::Error("dots per mm must be in (0, 100]");
  if (target.size() < 1) return Status::Error("the target has no points");
  Eigen::Vector2d lo = target.points_mm.front(), hi = lo;
  for (const Eigen::Vector2d& p : target.points_mm) {
    lo = lo.cwiseMin(p);
    hi = hi.cwiseMax(p);
  }
  // The margin holds the plate each pattern draws around its points (render.h), and a little white.
  const double margin = target.type == TargetType::kSquare      ? target.spacing_mm * 0.6
                        : target.type == TargetType::kAprilGrid ? target.spacing_mm * 1.1
                                                                : target.spacing_mm * 2.2;
  lo -= Eigen::Vector2d::Constant(margin);
  hi += Eigen::Vector2d::Constant(margin);
  const double caption_mm = 14;
  const Eigen::Vector2d size_mm = hi - lo;
  const double width = std::ceil(size_mm(0) * dots_per_mm), height = std::ceil((size_mm(1) + caption_mm) * dots_per_mm);
  if (width > 20000 || height > 20000) {
    return Status::Error("a " + FormatNumber(size_mm(0), 4) + " x " + FormatNumber(size_mm(1) + caption_mm, 4) +
                         " mm sheet at " + FormatNumber(dots_per_mm * 25.4, 4) + " dpi is " + FormatNumber(width, 6) +
                         " x " + FormatNumber(height, 6) + " px, more than 20000 a side: use a lower dpi");
  }
  // A face-on pinhole camera 1000 mm away whose pixel is 1 / dots_per_mm mm on the target.
  Intrinsics camera;
  camera.fx_px = camera.fy_px = 1000 * dots_per_mm;
  camera.width_px = static_cast<int>(width);
  camera.height_px = static_cast<int>(std::ceil(size_mm(1) * dots_per_mm));
  camera.cx_px = camera.cy_px = 0;
  const bool y_up = target.type == TargetType::kAprilGrid;  // Kalibr's frame: y up the printed sheet
  Pose pose;
  pose.rotation = Eigen::Vector3d(1, y_up ? -1 : 1, y_up ? -1 : 1).asDiagonal();
  // The sheet's top-left corner (lo.x, lo.y, or hi.y with y up) images at pixel (-0.5, -0.5).
  const Eigen::Vector3d corner(lo(0), y_up ? hi(1) : lo(1), 0);
  pose.translation_mm = Eigen::Vector3d(-0.5 / dots_per_mm, -0.5 / dots_per_mm, 1000) - pose.rotation * corner;
  RenderOptions options;
  options.dark_dn = 0;
  options.light_dn = options.background_dn = 255;
  StatusOr<RenderedImage> sheet = RenderTarget(camera, target, pose, options);
  if (!sheet.ok()) return sheet.status();
  cv::Mat out(static_cast<int>(height), static_cast<int>(width), CV_8U, cv::Scalar(255));
  sheet->image.copyTo(out(cv::Rect(0, 0, sheet->image.cols, sheet->image.rows)));
  // The caption strip: the text, and a bar exactly 50 mm long.
  const int top = sheet->image.rows, bar = static_cast<int>(std::lround(50 * dots_per_mm));
  const double font = std::max(0.3, 3.0 * dots_per_mm / 22.0);
  const int x0 = static_cast<int>(5 * dots_per_mm);
  cv::rectangle(out, cv::Rect(x0, top + static_cast<int>(2 * dots_per_mm), bar, std::max(1, static_cast<int>(dots_per_mm))),
                cv::Scalar(0), cv::FILLED);
  cv::putText(out, caption, cv::Point(x0, top + static_cast<int>(9 * dots_per_mm)), cv::FONT_HERSHEY_SIMPLEX, font,
              cv::Scalar(0), std::max(1, static_cast<int>(dots_per_mm / 6)), cv::LINE_AA);
  return out;
}

}  // namespace p4pcal
