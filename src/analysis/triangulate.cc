// SPDX-License-Identifier: Apache-2.0
// Triangulation with the rig's uncertainty (triangulate.h).
#include "p4pcal/analysis/triangulate.h"

#include <algorithm>
#include <cmath>
#include <memory>
#include <unordered_map>
#include <string>
#include <vector>

#include <ceres/jet.h>
#include <ceres/rotation.h>
#include <Eigen/Dense>

#include "p4pcal/base/attitude.h"
#include "p4pcal/base/camera.h"
#include "p4pcal/base/io.h"

namespace p4pcal {
namespace {

constexpr int kIntr = kNumIntrinsicParameters;
constexpr int kJet = kIntr + 6 + 3;  // a camera's intrinsics, its pose, the point
using Jet = ceres::Jet<double, kJet>;

// Per camera: its parameters, pose as (rvec, t), and where they are in the rig's covariance (-1:
// held, or the reference's pose), a splined lens's knots and theirs; its unprojection for the start.
struct RigCameraTerms {
  explicit RigCameraTerms(const Intrinsics& camera) : projection(camera) {}
  CameraProjection projection;
  IntrinsicParameters intrinsics{};
  LensModel lens = LensModel::kBrownConrady;
  std::shared_ptr<const SplineSurface> spline;
  double pose[6] = {0, 0, 0, 0, 0, 0};
  std::array<int, kIntr + 6> column{};
  std::vector<int> knot_column;  // per entry of spline->knots
};

std::vector<RigCameraTerms> TermsOf(const RigCalibration& rig) {
  std::vector<RigCameraTerms> out;
  for (size_t c = 0; c < rig.names.size(); ++c) {
    RigCameraTerms& t = out.emplace_back(rig.intrinsics[c]);
    t.intrinsics = rig.intrinsics[c].Parameters();
    t.lens = rig.intrinsics[c].lens;
    t.spline = rig.intrinsics[c].spline;
    const std::vector<int> columns = rig.CameraParameterColumns(static_cast<int>(c));
    t.knot_column.assign(columns.begin() + kIntr, columns.end());
    const Eigen::Vector3d rvec = RvecFromRotation(rig.camera_from_reference[c].rotation);
    for (int i = 0; i < 3; ++i) t.pose[i] = rvec(i), t.pose[3 + i] = rig.camera_from_reference[c].translation_mm(i);
    std::copy(columns.begin(), columns.begin() + kIntr, t.column.begin());
    for (int i = 0; i < 6; ++i) t.column[kIntr + i] = rig.ParameterIndex(rig.names[c] + "." + kRigPoseNames[i]);
  }
  return out;
}

// The pixel of X in camera c and its derivatives: by the camera's intrinsics, pose and X (N = kJet),
// or by X alone (N = 3, the Gauss-Newton steps'); X in the camera's frame into `in_camera_mm` when
// not null. A splined lens's knots are constants here (KnotJacobian).
template <int N>
bool ProjectWithJacobian(const RigCameraTerms& c, const Eigen::Vector3d& x, Eigen::Vector2d* pixel,
                         Eigen::Matrix<double, 2, N>* jacobian, Eigen::Vector3d* in_camera_mm = nullptr) {
  using J = ceres::Jet<double, N>;
  const int first = N - 3;  // the point's first derivative
  J k[kIntr], pose[6], point[3], in_camera[3];
  for (int i = 0; i < kIntr; ++i) k[i] = N == kJet ? J(c.intrinsics[i], i) : J(c.intrinsics[i]);
  for (int i = 0; i < 6; ++i) pose[i] = N == kJet ? J(c.pose[i], kIntr + i) : J(c.pose[i]);
  for (int i = 0; i < 3; ++i) point[i] = J(x(i), first + i);
  ceres::AngleAxisRotatePoint(pose, point, in_camera);
  const Eigen::Matrix<J, 3, 1> xc(in_camera[0] + pose[3], in_camera[1] + pose[4], in_camera[2] + pose[5]);
  Eigen::Matrix<J, 2, 1> p;
  if (c.spline != nullptr ? !ProjectSplined<J, J, double>(c.spline->model, k, c.spline->knots.data(), xc, &p)
                          : !PixelFromCamera<J, J>(k, xc, c.lens, &p)) {
    return false;
  }
  if (in_camera_mm != nullptr) *in_camera_mm = Eigen::Vector3d(xc(0).a, xc(1).a, xc(2).a);
  for (int r = 0; r < 2; ++r) {
    (*pixel)(r) = p(r).a;
    jacobian->row(r) = p(r).v.transpose();
  }
  return true;
}

// A splined lens's pixel by its knots at camera-frame point `x_mm` (splined_model.h: f w_x w_y at
// the 16 knots of its patch) into rows `row`, `row` + 1 of `jtheta`, at the knots' columns.
void KnotJacobian(const RigCameraTerms& c, const Eigen::Vector3d& x_mm, int row, Eigen::MatrixXd* jtheta) {
  SplinedPatch<double> patch;
  if (c.spline == nullptr || !SplinedPatchOf(c.spline->model, x_mm, &patch)) return;
  ForEachPatchKnot(c.spline->model, patch, [&](int knot, double w) {
    if (c.knot_column[knot] >= 0) (*jtheta)(row, c.knot_column[knot]) = c.intrinsics[0] * w;
    if (c.knot_column[knot + 1] >= 0) (*jtheta)(row + 1, c.knot_column[knot + 1]) = c.intrinsics[1] * w;
  });
}

struct PointObservations {
  std::vector<int> cameras;
  std::vector<Eigen::Vector2d> pixels;
};

// The midpoint of the observations' rays: min sum |(I - d d^T)(X - C)|^2.
StatusOr<Eigen::Vector3d> Midpoint(const RigCalibration& rig, const std::vector<RigCameraTerms>& terms,
                                   const std::string& name, const PointObservations& o) {
  Eigen::Matrix3d a = Eigen::Matrix3d::Zero();
  Eigen::Vector3d b = Eigen::Vector3d::Zero();
  for (size_t i = 0; i < o.cameras.size(); ++i) {
    const int c = o.cameras[i];
    StatusOr<Eigen::Vector3d> bearing = terms[c].projection.Bearing(o.pixels[i]);
    if (!bearing.ok()) return bearing.status().WithContext("point " + name + ", camera " + rig.names[c]);
    const Pose& pose = rig.camera_from_reference[c];
    const Eigen::Vector3d d = (pose.rotation.transpose() * *bearing).normalized();
    const Eigen::Vector3d centre = -pose.rotation.transpose() * pose.translation_mm;
    const Eigen::Matrix3d p = Eigen::Matrix3d::Identity() - d * d.transpose();
    a += p;
    b += p * centre;
  }
  const Eigen::JacobiSVD<Eigen::Matrix3d> svd(a);
  if (!(svd.singularValues()(2) > 1e-12 * svd.singularValues()(0))) {
    return Status::Undetermined("point " + name + ": its rays are parallel (they meet nowhere)");
  }
  return Eigen::Vector3d(a.ldlt().solve(b));
}

// Gauss-Newton from the midpoint, then the point's covariances.
StatusOr<TriangulatedPoint> TriangulatePoint(const RigCalibration& rig, const std::vector<RigCameraTerms>& terms,
                                             const std::string& name, const PointObservations& o,
                                             const TriangulateOptions& options, double sigma_px) {
  StatusOr<Eigen::Vector3d> start = Midpoint(rig, terms, name, o);
  if (!start.ok()) return start.status();
  TriangulatedPoint out;
  out.name = name;
  out.n_cameras = static_cast<int>(o.cameras.size());
  Eigen::Vector3d x = *start;
  const int rows = 2 * out.n_cameras, n_theta = static_cast<int>(rig.parameter_names.size());
  Eigen::MatrixXd jx(rows, 3), jtheta = Eigen::MatrixXd::Zero(rows, n_theta);
  Eigen::VectorXd r(rows);
  // The residuals and J_X at x (and J_theta with `full`); false: behind camera i.
  auto linearize = [&](bool full, int* behind) {
    for (int i = 0; i < out.n_cameras; ++i) {
      const RigCameraTerms& c = terms[o.cameras[i]];
      Eigen::Vector2d pixel;
      bool ok;
      if (full) {
        Eigen::Matrix<double, 2, kJet> j;
        Eigen::Vector3d in_camera;
        ok = ProjectWithJacobian<kJet>(c, x, &pixel, &j, &in_camera);
        jx.middleRows<2>(2 * i) = j.rightCols<3>();
        for (int k = 0; ok && k < kIntr + 6; ++k) {
          if (c.column[k] >= 0) jtheta.block<2, 1>(2 * i, c.column[k]) = j.col(k);
        }
        if (ok) KnotJacobian(c, in_camera, 2 * i, &jtheta);
      } else {
        Eigen::Matrix<double, 2, 3> j;
        ok = ProjectWithJacobian<3>(c, x, &pixel, &j);
        jx.middleRows<2>(2 * i) = j;
      }
      if (!ok) return *behind = o.cameras[i], false;
      r.segment<2>(2 * i) = pixel - o.pixels[i];
    }
    return true;
  };
  int behind = -1;
  for (int iteration = 0; iteration < options.max_iterations; ++iteration) {
    if (!linearize(false, &behind)) break;
    const Eigen::Vector3d step = -(jx.transpose() * jx).ldlt().solve(jx.transpose() * r);
    x += step;
    if (step.norm() <= 1e-12 * std::max(1.0, x.norm())) break;
  }
  if (behind >= 0 || !linearize(true, &behind)) {
    return Status::Undetermined("point " + name + ": the solution is behind camera " + rig.names[behind]);
  }
  const Eigen::Matrix3d information = jx.transpose() * jx;
  const Eigen::Matrix3d inverse = information.inverse();
  out.position_mm = x;
  out.rms_px = std::sqrt(r.squaredNorm() / out.n_cameras);
  out.observation_covariance = sigma_px * sigma_px * inverse;
  out.calibration_sensitivity = -inverse * jx.transpose() * jtheta;
  out.calibration_covariance = out.calibration_sensitivity * rig.covariance * out.calibration_sensitivity.transpose();
  return out;
}

}  // namespace

Status TriangulateOptions::Validate() const {
  if (!std::isfinite(observation_sigma_px) || observation_sigma_px < 0) {
    return Status::Error("observation_sigma_px: expected 0 (the rig's sigma) or a positive number of px");
  }
  if (max_iterations < 1) return Status::Error("max_iterations: expected at least 1, got " + std::to_string(max_iterations));
  return Status::Ok();
}

int Triangulation::PointIndex(const std::string& name) const {
  for (size_t i = 0; i < points.size(); ++i) {
    if (points[i].name == name) return static_cast<int>(i);
  }
  return -1;
}

Eigen::Matrix3d Triangulation::CalibrationCrossCovariance(int a, int b) const {
  return points[a].calibration_sensitivity * parameter_covariance * points[b].calibration_sensitivity.transpose();
}

StatusOr<Triangulation> Triangulate(const RigCalibration& rig, const std::vector<RigObservation>& observations,
                                    const TriangulateOptions& options) {
  if (Status s = options.Validate(); !s.ok()) return s;
  if (rig.covariance.rows() != static_cast<int>(rig.parameter_names.size())) {
    return Status::Error("the rig has no covariance over its parameters");
  }
  std::vector<std::string> order;
  std::unordered_map<std::string, PointObservations> by_point;
  for (const RigObservation& o : observations) {
    const int c = rig.CameraIndex(o.camera);
    if (c < 0) return Status::Error("point " + o.point + ": the rig has no camera '" + o.camera + "'");
    if (!o.pixel_px.allFinite()) return Status::Error("point " + o.point + ", camera " + o.camera + ": a pixel that is not a number");
    PointObservations& p = by_point[o.point];
    if (p.cameras.empty()) order.push_back(o.point);
    if (std::find(p.cameras.begin(), p.cameras.end(), c) != p.cameras.end()) {
      return Status::Error("point " + o.point + ": camera " + o.camera + " twice");
    }
    p.cameras.push_back(c);
    p.pixels.push_back(o.pixel_px);
  }
  Triangulation out;
  out.observation_sigma_px = options.observation_sigma_px > 0 ? options.observation_sigma_px : rig.sigma_px;
  out.parameter_covariance = rig.covariance;
  const std::vector<RigCameraTerms> terms = TermsOf(rig);
  out.points.reserve(order.size());
  for (const std::string& name : order) {
    const PointObservations& p = by_point[name];
    if (p.cameras.size() < 2) {
      return Status::Error("point " + name + ": seen by " + std::to_string(p.cameras.size()) + " camera (two or more are needed)");
    }
    StatusOr<TriangulatedPoint> point = TriangulatePoint(rig, terms, name, p, options, out.observation_sigma_px);
    if (!point.ok()) return point.status();
    out.points.push_back(std::move(*point));
  }
  return out;
}

double MeasuredLength::Sigma() const { return std::hypot(calibration_sigma_mm, observation_sigma_mm); }

StatusOr<MeasuredLength> LengthBetween(const Triangulation& t, const std::string& a, const std::string& b) {
  const int i = t.PointIndex(a), j = t.PointIndex(b);
  if (i < 0 || j < 0) return Status::Error("length " + a + "-" + b + ": no point " + (i < 0 ? a : b));
  if (i == j) return Status::Error("length " + a + "-" + b + ": a point and itself");
  MeasuredLength out{a, b, 0, 0, 0};
  const Eigen::Vector3d d = t.points[i].position_mm - t.points[j].position_mm;
  out.length_mm = d.norm();
  const Eigen::Vector3d g = d / out.length_mm;
  const Eigen::Matrix3d cal = t.points[i].calibration_covariance + t.points[j].calibration_covariance -
                              t.CalibrationCrossCovariance(i, j) - t.CalibrationCrossCovariance(j, i);
  out.calibration_sigma_mm = std::sqrt(std::max(0.0, g.dot(cal * g)));
  out.observation_sigma_mm =
      std::sqrt(g.dot((t.points[i].observation_covariance + t.points[j].observation_covariance) * g));
  return out;
}

StatusOr<AxisPrecision> PrecisionOnAxis(const RigCalibration& rig, double range_mm, const TriangulateOptions& options) {
  if (!(range_mm > 0) || !std::isfinite(range_mm)) return Status::Error("range: expected a positive number of mm");
  const Eigen::Vector3d x(0, 0, range_mm);
  std::vector<RigObservation> observations;
  for (size_t c = 0; c < rig.names.size(); ++c) {
    Eigen::Vector2d pixel;
    const Intrinsics& camera = rig.intrinsics[c];
    if (!PixelFromCamera(camera, rig.camera_from_reference[c].Apply(x), &pixel)) continue;
    if (pixel(0) < 0 || pixel(1) < 0 || pixel(0) > camera.width_px - 1 || pixel(1) > camera.height_px - 1) continue;
    observations.push_back({"axis", rig.names[c], pixel});
  }
  if (observations.size() < 2) {
    return Status::Error("at " + FormatNumber(range_mm, 6) + " mm on the reference's axis the point is in " +
                         std::to_string(observations.size()) + " camera's image (two or more are needed)");
  }
  StatusOr<Triangulation> t = Triangulate(rig, observations, options);
  if (!t.ok()) return t.status();
  const TriangulatedPoint& p = t->points[0];
  AxisPrecision out;
  out.range_mm = range_mm;
  out.n_cameras = p.n_cameras;
  out.calibration_sigma_mm = p.calibration_covariance.diagonal().cwiseMax(0.0).cwiseSqrt();
  out.observation_sigma_mm = p.observation_covariance.diagonal().cwiseSqrt();
  out.observations_until_calibration_dominates =
      p.observation_covariance(2, 2) / std::max(p.calibration_covariance(2, 2), 1e-300);
  out.nearly_parallel = std::sqrt(p.Covariance()(2, 2)) > 0.1 * range_mm;
  return out;
}

}  // namespace p4pcal
