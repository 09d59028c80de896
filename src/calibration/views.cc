// SPDX-License-Identifier: Apache-2.0
// The views of a calibration: the checks of their points and image size, and their collection into the problem.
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

#include "p4pcal/base/io.h"
#include "p4pcal/base/target.h"
#include "p4pcal/calibration/calibrate.h"

namespace p4pcal::internal {

// The views' usable points (with mrcal's warp basis over the board's extent) into `problem`,
// each input view's status into `out`; the homography of each usable view.
// A view's points must span at least this (px): fewer cannot hold four resolved detections, and
// the corners of a whole image scaled by 1e-9 were taken for a camera of fx = 5e-7 px.
constexpr double kMinViewSpanPx = 4.0;
// Two views whose every point agrees within this (px) are one image read twice: detections of
// two exposures differ by their noise, at least 0.01 px for any detector.
constexpr double kSameViewPx = 1e-3;

// The index in problem->points of a used view with the same detections as `p`, or -1.
int SameDetections(const Problem& problem, const ViewPoints& p) {
  for (size_t u = 0; u < problem.points.size(); ++u) {
    const ViewPoints& q = problem.points[u];
    if (q.index != p.index) continue;
    bool same = true;
    for (int i = 0; same && i < p.size(); ++i) same = (q.pixels_px[i] - p.pixels_px[i]).cwiseAbs().maxCoeff() <= kSameViewPx;
    if (same) return static_cast<int>(u);
  }
  return -1;
}

BoardFrame BoardFrameOf(const PlanarTarget& target) {
  Eigen::Vector2d lo = target.points_mm[0], hi = target.points_mm[0];
  for (const Eigen::Vector2d& p : target.points_mm) {
    lo = lo.cwiseMin(p);
    hi = hi.cwiseMax(p);
  }
  return {(hi + lo) / 2, ((hi - lo) / 2).cwiseMax(1e-300)};
}

std::string UsablePoints(const CalibrationView& in, const PlanarTarget& target, const BoardFrame& frame, ViewPoints* p) {
  const Eigen::Vector2d& mid = frame.mid;
  const Eigen::Vector2d& half = frame.half;
  if (static_cast<int>(in.pixels_px.size()) != target.size()) {
    return "has " + std::to_string(in.pixels_px.size()) + " points, the target " + std::to_string(target.size());
  }
  if (!in.relative_sigma.empty() && in.relative_sigma.size() != in.pixels_px.size()) {
    return "relative sigmas do not match the points";
  }
  for (int i = 0; i < target.size(); ++i) {
    const double s = in.relative_sigma.empty() ? 1.0 : in.relative_sigma[i];
    if (!(s > 0) || !std::isfinite(s) || !in.pixels_px[i].allFinite()) continue;
    const Eigen::Vector2d xr = (target.points_mm[i] - mid).cwiseQuotient(half);
    p->index.push_back(i);
    p->xy_mm.push_back(target.points_mm[i]);
    p->warp_basis.emplace_back(1 - xr(0) * xr(0), 1 - xr(1) * xr(1));
    p->pixels_px.push_back(in.pixels_px[i]);
    p->inverse_sigma.push_back(1.0 / s);
  }
  if (p->size() < 4) return "fewer than 4 usable points";
  // A partial view's points on one line determine no homography (nor the view's pose).
  PlanarTarget seen;
  seen.points_mm = p->xy_mm;
  if (Status s = CheckTargetGeometry(seen); !s.ok()) {
    return "its " + std::to_string(p->size()) + " usable points: " + s.message() + " (a view needs 4 not on one line)";
  }
  Eigen::Vector2d lo_px = p->pixels_px[0], hi_px = p->pixels_px[0];
  for (const Eigen::Vector2d& x : p->pixels_px) {
    lo_px = lo_px.cwiseMin(x);
    hi_px = hi_px.cwiseMax(x);
  }
  if ((hi_px - lo_px).maxCoeff() < kMinViewSpanPx) {
    return "its " + std::to_string(p->size()) + " points span only " + FormatNumber((hi_px - lo_px).maxCoeff(), 3) +
           " px: no detector resolves them within " + FormatNumber(kMinViewSpanPx) + " px (are they in pixels?)";
  }
  return "";
}

std::vector<Eigen::Matrix3d> CollectViews(const PlanarTarget& target, const std::vector<CalibrationView>& views,
                                          bool keep_duplicates, Problem* problem, std::vector<CalibratedView>* out_views) {
  const BoardFrame frame = BoardFrameOf(target);
  out_views->resize(views.size());
  std::vector<Eigen::Matrix3d> homographies;
  for (size_t v = 0; v < views.size(); ++v) {
    const CalibrationView& in = views[v];
    CalibratedView& out = (*out_views)[v];
    out.name = in.name;
    out.detection = in.status;
    out.message = in.message;
    if (in.status != DetectionStatus::kOk) continue;
    out.residuals_px.assign(target.size(), Eigen::Vector2d::Constant(std::numeric_limits<double>::quiet_NaN()));
    out.points_px = out.residuals_px;
    ViewPoints p;
    if (out.message = UsablePoints(in, target, frame, &p); !out.message.empty()) continue;
    if (const int copy = keep_duplicates ? -1 : SameDetections(*problem, p); copy >= 0) {
      out.duplicate_of = problem->view[copy];
      out.message = "the same detections as " + views[out.duplicate_of].name +
                    " (a copy of one view adds no information, and would count its noise twice)";
      continue;
    }
    const Eigen::Matrix3d h = Homography(p);
    if (h.isZero()) {
      out.message = "degenerate points (collinear?): no homography";
      continue;
    }
    out.used = true;
    problem->view.push_back(static_cast<int>(v));
    problem->points.push_back(std::move(p));
    homographies.push_back(h);
  }
  return homographies;
}


Status CheckImageSize(int width_px, int height_px) {
  if (width_px <= 0 || height_px <= 0 || width_px > kMaxImagePixels || height_px > kMaxImagePixels ||
      static_cast<long long>(width_px) * height_px > kMaxImagePixels) {
    return Status::Error("image size " + std::to_string(width_px) + "x" + std::to_string(height_px) +
                         " px: each side must be positive and the image at most " + std::to_string(kMaxImagePixels) +
                         " px");
  }
  return Status::Ok();
}

// A point may lie this far (px) beyond the image's edge: sub-pixel refinement moves a corner by
// a fraction of a pixel; a point further out was measured in another image size or unit.
constexpr double kImageMarginPx = 1.0;

// Every point a view uses lies on the image (pixel centres at integers: the image covers
// [-0.5, width - 0.5] x [-0.5, height - 0.5]), within kImageMarginPx.
Status CheckPointsInImage(const std::vector<CalibrationView>& views, int width_px, int height_px) {
  const double lo = -0.5 - kImageMarginPx;
  for (const CalibrationView& view : views) {
    if (view.status != DetectionStatus::kOk) continue;
    for (size_t i = 0; i < view.pixels_px.size(); ++i) {
      const Eigen::Vector2d& x = view.pixels_px[i];
      const bool used = view.relative_sigma.empty() || (i < view.relative_sigma.size() && view.relative_sigma[i] > 0);
      if (!used || !x.allFinite()) continue;
      if (x(0) < lo || x(1) < lo || x(0) > width_px - 0.5 + kImageMarginPx || x(1) > height_px - 0.5 + kImageMarginPx) {
        return Status::Error(view.name + ": point " + std::to_string(i + 1) + " at (" + FormatNumber(x(0), 6) + ", " +
                             FormatNumber(x(1), 6) + ") px is outside the " + std::to_string(width_px) + "x" +
                             std::to_string(height_px) + " px image (by more than " + FormatNumber(kImageMarginPx) +
                             " px): is the image size right, and are the points in pixels?");
      }
    }
  }
  return Status::Ok();
}

}  // namespace p4pcal::internal
