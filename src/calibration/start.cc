// SPDX-License-Identifier: Apache-2.0
// The start of a calibration: Zhang's closed form from the views' homographies, or the given camera.
#include "calibration/calibrate_internal.h"

#include <algorithm>
#include <cmath>
#include <functional>
#include <memory>
#include <numeric>
#include <optional>
#include <set>
#include <string>
#include <thread>
#include <vector>

#include <Eigen/Dense>
#include <opencv2/calib3d.hpp>

#include "p4pcal/estimators/estimator.h"

#include "p4pcal/base/camera.h"
#include "p4pcal/base/io.h"
#include "p4pcal/base/pose.h"
#include "p4pcal/base/target.h"
#include "p4pcal/calibration/calibrate.h"
#include "base/statistics.h"

namespace p4pcal::internal {

// Homography target (X, Y) -> pixel of one view, or empty when the points are degenerate.
Eigen::Matrix3d Homography(const ViewPoints& p) {
  std::vector<cv::Point2d> from, to;
  for (int i = 0; i < p.size(); ++i) {
    from.emplace_back(p.xy_mm[i](0), p.xy_mm[i](1));
    to.emplace_back(p.pixels_px[i](0), p.pixels_px[i](1));
  }
  cv::Mat h;
  try {
    h = cv::findHomography(from, to, 0);
  } catch (const cv::Exception&) {
    return Eigen::Matrix3d::Zero();
  }
  if (h.empty()) return Eigen::Matrix3d::Zero();
  Eigen::Matrix3d m;
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 3; ++c) m(r, c) = h.at<double>(r, c);
  }
  return m;
}

namespace {

// Zhang's constraints h1^T B h2 = 0, h1^T B h1 - h2^T B h2 = 0 for B = K^-T K^-1 (zero skew).
// With the principal point free: b = (B11, B22, B13, B23, B33) from the null vector. With it held
// at `centre`: (1/fx^2, 1/fy^2) by least squares on the shifted homographies (OpenCV's start).
struct Start {
  double fx = 0, fy = 0, cx = 0, cy = 0;
  bool ok = false;
};

Start ZhangFull(const std::vector<Eigen::Matrix3d>& homographies) {
  Eigen::MatrixXd a(2 * homographies.size(), 5);
  auto v = [](const Eigen::Matrix3d& h, int i, int j) {
    const Eigen::Vector3d hi = h.col(i), hj = h.col(j);
    return Eigen::Matrix<double, 1, 5>(hi(0) * hj(0), hi(1) * hj(1), hi(2) * hj(0) + hi(0) * hj(2),
                                       hi(2) * hj(1) + hi(1) * hj(2), hi(2) * hj(2));
  };
  for (size_t k = 0; k < homographies.size(); ++k) {
    const Eigen::Matrix3d h = homographies[k] / homographies[k].norm();
    a.row(2 * k) = v(h, 0, 1);
    a.row(2 * k + 1) = v(h, 0, 0) - v(h, 1, 1);
  }
  const Eigen::JacobiSVD<Eigen::MatrixXd> svd(a, Eigen::ComputeFullV);
  const Eigen::VectorXd b = svd.matrixV().col(4);
  Start s;
  if (b(0) == 0 || b(1) == 0) return s;
  s.cx = -b(2) / b(0);
  s.cy = -b(3) / b(1);
  const double lambda = b(4) - b(2) * b(2) / b(0) - b(3) * b(3) / b(1);
  const double fx2 = lambda / b(0), fy2 = lambda / b(1);
  if (!(fx2 > 0) || !(fy2 > 0)) return s;
  s.fx = std::sqrt(fx2);
  s.fy = std::sqrt(fy2);
  s.ok = std::isfinite(s.fx) && std::isfinite(s.fy) && std::isfinite(s.cx) && std::isfinite(s.cy);
  return s;
}

Start ZhangCentred(const std::vector<Eigen::Matrix3d>& homographies, double cx, double cy, bool same_focal) {
  Eigen::Matrix3d shift = Eigen::Matrix3d::Identity();
  shift(0, 2) = -cx;
  shift(1, 2) = -cy;
  Eigen::MatrixXd a(2 * homographies.size(), 2);
  Eigen::VectorXd rhs(2 * homographies.size());
  for (size_t k = 0; k < homographies.size(); ++k) {
    Eigen::Matrix3d h = shift * homographies[k];
    h /= h.norm();
    const Eigen::Vector3d h1 = h.col(0), h2 = h.col(1);
    a.row(2 * k) << h1(0) * h2(0), h1(1) * h2(1);
    rhs(2 * k) = -h1(2) * h2(2);
    a.row(2 * k + 1) << h1(0) * h1(0) - h2(0) * h2(0), h1(1) * h1(1) - h2(1) * h2(1);
    rhs(2 * k + 1) = -(h1(2) * h1(2) - h2(2) * h2(2));
  }
  Start s;
  s.cx = cx;
  s.cy = cy;
  if (same_focal) {
    const Eigen::VectorXd col = a.col(0) + a.col(1);
    const double inv_f2 = col.dot(rhs) / col.squaredNorm();
    if (!(inv_f2 > 0)) return s;
    s.fx = s.fy = 1.0 / std::sqrt(inv_f2);
  } else {
    const Eigen::Vector2d x = a.colPivHouseholderQr().solve(rhs);
    if (!(x(0) > 0) || !(x(1) > 0)) return s;
    s.fx = 1.0 / std::sqrt(x(0));
    s.fy = 1.0 / std::sqrt(x(1));
  }
  s.ok = std::isfinite(s.fx) && std::isfinite(s.fy);
  return s;
}

}  // namespace

namespace {

// The start's intrinsics: focal lengths and principal point, the lens's coefficients at its zero
// (FocalSearch says which).
void SetStartIntrinsics(double fx, double fy, double cx, double cy, Problem* candidate) {
  candidate->intrinsics.fill(0.0);
  candidate->intrinsics[0] = fx;
  candidate->intrinsics[1] = fy;
  candidate->intrinsics[2] = cx;
  candidate->intrinsics[3] = cy;
  if (candidate->lens == LensModel::kDoubleSphere) candidate->intrinsics[5] = 0.5;  // alpha
  candidate->aspect = fy / fx;
}

// A start that needs no homography: the focal length (fx = fy, the principal point at the
// centre, no distortion) whose closed-form poses reproject the views best, over 0.2-5 image
// widths (48 log-spaced values, then a golden-section search on the bracket). Zhang's
// homographies assume a pinhole: views that reach the image's distorted corners, as partial views
// of a coded board do, can make both Zhang starts fail (a negative 1 / f^2); this one does not.
// Fisheye lenses (kb4, ds) start here alone, as Kalibr and Basalt do: their coefficients at the
// lens's own zero (kb4: the equidistant lens r = f theta; ds: xi = 0, alpha = 0.5, the
// stereographic lens r = 2 f tan(theta / 2)), and a focal length as short as 0.05 image widths (a
// 190 deg circular fisheye in a 4:3 frame has f of about 0.2 widths).
Start FocalSearch(const Problem& problem, int width_px, int height_px) {
  const double cx = (width_px - 1) / 2.0, cy = (height_px - 1) / 2.0, size = std::max(width_px, height_px);
  const bool fisheye = problem.lens != LensModel::kBrownConrady;
  auto rms = [&](double f) {
    Problem candidate = problem;
    SetStartIntrinsics(f, f, cx, cy, &candidate);
    return StartPoses(candidate.Camera(width_px, height_px), &candidate).score;
  };
  constexpr int kSteps = 48;
  const double lo = std::log((fisheye ? 0.05 : 0.2) * size), hi = std::log((fisheye ? 2.0 : 5.0) * size);
  const double step = (hi - lo) / (kSteps - 1);
  double best_rms = std::numeric_limits<double>::infinity();
  int best = -1;
  for (int k = 0; k < kSteps; ++k) {
    const double r = rms(std::exp(lo + k * step));
    if (r < best_rms) {
      best_rms = r;
      best = k;
    }
  }
  Start s;
  if (best < 0) return s;
  double a = lo + (best - 1) * step, b = lo + (best + 1) * step;
  const double g = (std::sqrt(5.0) - 1) / 2;
  for (int i = 0; i < 30; ++i) {
    const double x1 = b - g * (b - a), x2 = a + g * (b - a);
    if (rms(std::exp(x1)) < rms(std::exp(x2))) {
      b = x2;
    } else {
      a = x1;
    }
  }
  s.fx = s.fy = std::exp((a + b) / 2);
  s.cx = cx;
  s.cy = cy;
  s.ok = std::isfinite(s.fx);
  return s;
}

}  // namespace

namespace {

// A view's pose at `camera` when the closed form finds none (a point behind the camera: a view
// reaching the image's distorted corners, seen through a start without distortion): OpenCV's
// IPPE on the undistorted normalised points, the better of its two planar solutions.
std::optional<Pose> IppePose(const Intrinsics& camera, const ViewPoints& p) {
  std::vector<cv::Point3d> object;
  std::vector<cv::Point2d> image;
  for (int i = 0; i < p.size(); ++i) {
    StatusOr<Eigen::Vector2d> k = NormalizedFromPixel(camera, p.pixels_px[i]);
    if (!k.ok()) return std::nullopt;
    object.emplace_back(p.xy_mm[i](0), p.xy_mm[i](1), 0.0);
    image.emplace_back((*k)(0), (*k)(1));
  }
  cv::Mat rvec, tvec;
  try {
    if (!cv::solvePnP(object, image, cv::Mat::eye(3, 3, CV_64F), cv::noArray(), rvec, tvec, false, cv::SOLVEPNP_IPPE)) {
      return std::nullopt;
    }
  } catch (const cv::Exception&) {
    return std::nullopt;
  }
  const Eigen::Vector3d r(rvec.at<double>(0), rvec.at<double>(1), rvec.at<double>(2));
  return Pose{RotationFromRvec(r), Eigen::Vector3d(tvec.at<double>(0), tvec.at<double>(1), tvec.at<double>(2))};
}

}  // namespace

// Each view's pose by the closed form at `camera` (IPPE where it has none), and how well they
// reproject.
StartFit StartPoses(const Intrinsics& camera, Problem* problem) {
  StartFit fit;
  struct ViewFit {
    double ssr = std::numeric_limits<double>::infinity();
    int n = 0;
    double Rms() const { return n > 0 ? std::sqrt(ssr / n) : ssr; }
  };
  std::vector<ViewFit> views(problem->points.size());
  for (size_t v = 0; v < problem->points.size(); ++v) {
    const ViewPoints& p = problem->points[v];
    PlanarTarget sub;
    sub.type = TargetType::kPoints;
    sub.points_mm = p.xy_mm;
    // The start `pose` uses: the one pose entry point with the closed form (estimator.h).
    StatusOr<PoseEstimate> s = EstimatePose(camera, sub, p.pixels_px, EstimatorOptionsFor(Estimator::kClosedForm));
    const std::optional<Pose> pose = s.ok() ? std::optional<Pose>(s->camera_from_target) : IppePose(camera, p);
    StatusOr<std::vector<Eigen::Vector2d>> projected =
        pose ? ProjectTarget(camera, *pose, sub) : StatusOr<std::vector<Eigen::Vector2d>>(Status::Error(""));
    if (!projected.ok()) {
      fit.without_pose.push_back(static_cast<int>(v));
      continue;
    }
    problem->poses[v] = internal::PoseParameters(*pose);
    views[v] = {0.0, p.size()};
    for (int i = 0; i < p.size(); ++i) views[v].ssr += ((*projected)[i] - p.pixels_px[i]).squaredNorm();
  }
  auto rms = [](const std::vector<ViewFit>& list) {
    double ssr = 0;
    int n = 0;
    for (const ViewFit& f : list) {
      if (!std::isfinite(f.ssr)) return std::numeric_limits<double>::infinity();
      ssr += f.ssr;
      n += f.n;
    }
    return std::sqrt(ssr / std::max(n, 1));
  };
  std::vector<ViewFit> posed;
  for (const ViewFit& f : views) {
    fit.view_rms.push_back(f.Rms());
    if (std::isfinite(f.ssr)) posed.push_back(f);
  }
  if (!posed.empty()) fit.rms_px = rms(posed);
  std::sort(views.begin(), views.end(), [](const ViewFit& a, const ViewFit& b) { return a.Rms() < b.Rms(); });
  views.resize(views.size() - views.size() / 4);
  fit.score = rms(views);
  return fit;
}

namespace {

// Drops the problem's views without a start pose; their listing says why.
void DropViewsWithoutPose(const std::vector<int>& without_pose, const Intrinsics& camera, Problem* problem,
                          std::vector<CalibratedView>* listed) {
  for (auto v = without_pose.rbegin(); v != without_pose.rend(); ++v) {
    CalibratedView& view = (*listed)[problem->view[*v]];
    view.used = false;
    view.message = "no start pose: at the start intrinsics (fx " + FormatNumber(camera.fx_px, 6) + ", fy " +
                   FormatNumber(camera.fy_px, 6) + " px) neither the closed form nor IPPE puts the points in front "
                   "of the camera (points mislabelled, or a view the other views' start cannot explain)";
    problem->points.erase(problem->points.begin() + *v);
    problem->poses.erase(problem->poses.begin() + *v);
    problem->view.erase(problem->view.begin() + *v);
  }
}

}  // namespace

namespace {

// The start: Zhang with the principal point free and at the centre, and the focal-length search
// (the one whose poses reproject best is kept), or the given intrinsics; each view's pose by the
// closed form at it. *problem becomes the best candidate, *start_name names it, *best_fit its fit.
Status PickStart(const CalibrateOptions& options, const std::vector<Eigen::Matrix3d>& homographies, int width_px,
                 int height_px, Problem* problem, std::string* start_name, StartFit* best_fit_out) {
  const std::vector<int> in_model = ModelParameters(options.model);
  const double cx0 = (width_px - 1) / 2.0, cy0 = (height_px - 1) / 2.0;
  std::vector<std::pair<std::string, Start>> starts;
  if (problem->lens == LensModel::kBrownConrady && !options.initial) {  // Zhang's homographies assume a pinhole
    if (!options.fix_principal_point) starts.emplace_back("zhang", ZhangFull(homographies));
    starts.emplace_back("zhang_centred_principal_point", ZhangCentred(homographies, cx0, cy0, options.fix_aspect_ratio));
  }
  if (!options.initial) starts.emplace_back("focal_search", FocalSearch(*problem, width_px, height_px));
  StartFit best_fit;
  Problem best = *problem;
  if (options.initial) {
    Problem candidate = *problem;
    const IntrinsicParameters p = options.initial->Parameters();
    std::copy(p.begin(), p.end(), candidate.intrinsics.begin());
    if (options.fix_principal_point) {
      candidate.intrinsics[2] = cx0;
      candidate.intrinsics[3] = cy0;
    }
    for (int i = 4; i < kIntr; ++i) {  // distortion outside the model or held: zero
      if (!problem->free[i] && (std::find(in_model.begin(), in_model.end(), i) == in_model.end() ||
                               (options.zero_tangent && problem->lens == LensModel::kBrownConrady &&
                                (i == 6 || i == 7)))) {
        candidate.intrinsics[i] = 0.0;
      }
    }
    candidate.aspect = p[1] / p[0];
    best_fit = StartPoses(candidate.Camera(width_px, height_px), &candidate);
    best = std::move(candidate);
    *start_name = "given";
  }
  for (auto& [name, start] : starts) {
    if (!start.ok) continue;
    if (options.fix_aspect_ratio) start.fx = start.fy = (start.fx + start.fy) / 2;
    // A principal point outside the image is not a start worth refining.
    if (start.cx < 0 || start.cx > width_px - 1 || start.cy < 0 || start.cy > height_px - 1) continue;
    Problem candidate = *problem;
    SetStartIntrinsics(start.fx, start.fy, start.cx, start.cy, &candidate);
    const StartFit fit = StartPoses(candidate.Camera(width_px, height_px), &candidate);
    if (fit.score < best_fit.score) {
      best_fit = fit;
      best = std::move(candidate);
      *start_name = name;
    }
  }
  if (!std::isfinite(best_fit.rms_px)) {
    return Status::Undetermined(std::string(kUndeterminedViews) +
                                ": the views do not determine the focal length fx, fy (no start: every view parallel "
                                "to the image plane?): " + kTiltAdvice);
  }
  *problem = std::move(best);
  *best_fit_out = std::move(best_fit);
  return Status::Ok();
}

// The views whose start pose misses their own points by more than kMislabelledFactor times the
// views' median start RMS and kMislabelledMinPx: points whose ids are mislabelled (shuffled)
// fit no pose of the board, where a good view at the start
// intrinsics misses by what the start's missing distortion makes (the median's scale; a wide
// lens's corner views a few times it). Problem view indices, ascending.
constexpr double kMislabelledFactor = 10, kMislabelledMinPx = 10;
std::vector<int> MislabelledViews(const StartFit& fit, double* median) {
  std::vector<double> finite;
  for (double rms : fit.view_rms) {
    if (std::isfinite(rms)) finite.push_back(rms);
  }
  std::vector<int> views;
  if (finite.size() < 3) return views;
  *median = Median(finite);
  const double limit = std::max(kMislabelledMinPx, kMislabelledFactor * *median);
  for (size_t v = 0; v < fit.view_rms.size(); ++v) {
    if (std::isfinite(fit.view_rms[v]) && fit.view_rms[v] > limit) views.push_back(static_cast<int>(v));
  }
  return views;
}

}  // namespace

Status ChooseStart(const CalibrateOptions& options, const std::vector<Eigen::Matrix3d>& homographies, int width_px,
                   int height_px, Problem* problem, std::string* start_name, std::vector<CalibratedView>* listed) {
  StartFit fit;
  if (Status s = PickStart(options, homographies, width_px, height_px, problem, start_name, &fit); !s.ok()) return s;
  double median = 0;
  const std::vector<int> mislabelled = MislabelledViews(fit, &median);
  if (!mislabelled.empty() && problem->points.size() >= mislabelled.size() + 3) {
    // Left out, and the start chosen again without them (Zhang's homographies included theirs).
    std::vector<Eigen::Matrix3d> kept = homographies;
    for (auto v = mislabelled.rbegin(); v != mislabelled.rend(); ++v) {
      CalibratedView& view = (*listed)[problem->view[*v]];
      view.used = false;
      view.message = "its points fit no pose of the board at the start (RMS " + FormatNumber(fit.view_rms[*v], 4) +
                     " px, the views' median " + FormatNumber(median, 3) +
                     " px): point ids mislabelled (shuffled), or another board";
      problem->points.erase(problem->points.begin() + *v);
      problem->poses.erase(problem->poses.begin() + *v);
      problem->view.erase(problem->view.begin() + *v);
      kept.erase(kept.begin() + *v);
    }
    if (Status s = PickStart(options, kept, width_px, height_px, problem, start_name, &fit); !s.ok()) return s;
  }
  DropViewsWithoutPose(fit.without_pose, problem->Camera(width_px, height_px), problem, listed);
  return Status::Ok();
}

}  // namespace p4pcal::internal
