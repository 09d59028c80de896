// SPDX-License-Identifier: Apache-2.0
// Images of a target with known truth, through the full camera model (distortion included):
// for tests, and for users checking a rig design before building it.
//
// Each pixel is the area average of the target's reflectance over the pixel (OpenCV pixel
// convention: pixel (u, v) covers [u - 1/2, u + 1/2] x [v - 1/2, v + 1/2]), by supersampling
// `supersampling` x `supersampling` points wherever an edge of the pattern passes within a
// pixel's footprint (uniform pixels take their single value). Then an optional Gaussian blur
// (the lens), Gaussian sensor noise in DN, and rounding to 8 bits.
//
// Patterns: checkerboards (the inner corners are the target points, with one square of light
// border beyond the outer squares); circle grids (dark disks on light); the seed's square
// (light disks on a dark plate); disk radii from MarkerRadiusMm (target.h); ChArUco boards
// (one square of light plate around) and AprilGrids (their crossing squares, half a tag of
// plate) with their markers as OpenCV draws them (coded_target.h). Everything else is mid-grey.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <opencv2/core.hpp>

#include "p4pcal/base/error.h"

namespace p4pcal {

struct Intrinsics;
struct PlanarTarget;
struct Pose;

inline constexpr double kMaxBlurSigmaPx = 50.0;  // a lens blur beyond this is no image of a target

struct RenderOptions {
  int supersampling = 8;      // per axis, at edge pixels
  double blur_sigma_px = 0.0;  // Gaussian blur after sampling, 0..kMaxBlurSigmaPx
  double noise_dn = 0.0;       // sensor noise 1-sigma, DN, 0..255
  double dark_dn = 30.0;
  double light_dn = 220.0;
  double background_dn = 128.0;
  uint64_t seed = 1;           // noise stream

  Status Validate() const;
};

struct RenderedImage {
  cv::Mat image;                          // 8-bit grey, camera size
  std::vector<Eigen::Vector2d> truth_px;  // true image of every target point (circles: of the centre)
};

StatusOr<RenderedImage> RenderTarget(const Intrinsics& camera, const PlanarTarget& target,
                                     const Pose& camera_from_target, const RenderOptions& options = {});

// A printable sheet: the target face-on at `dots_per_mm` (one pixel is 1 / dots_per_mm mm), black
// on white, its printed side up (an AprilGrid with Kalibr's y up the sheet), with its plate and a
// little white around; then a caption strip: `caption` and a 50 mm scale bar
// to check the print's scale. At most 20000 px a side (an error names the size).
StatusOr<cv::Mat> RenderSheet(const PlanarTarget& target, double dots_per_mm, const std::string& caption);


}  // namespace p4pcal
