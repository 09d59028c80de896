// SPDX-License-Identifier: Apache-2.0
#include "p4pcal/analysis/rig_diff.h"

#include <cmath>
#include <string>

#include <Eigen/Dense>

#include "p4pcal/base/attitude.h"
#include "p4pcal/base/io.h"

namespace p4pcal {
namespace {

// The upper tail of chi^2 with 6 degrees of freedom: Q(3, x / 2) = e^(-y) (1 + y + y^2 / 2), y = x / 2.
double ChiSquare6UpperTail(double x) {
  const double y = 0.5 * x;
  return std::exp(-y) * (1 + y + 0.5 * y * y);
}

Vector6d PoseVector(const Pose& p) {
  Vector6d v;
  v << RvecFromRotation(p.rotation), p.translation_mm;
  return v;
}

std::string Summary(const std::string& camera, const CameraPoseChange& c) {
  int worst = 0;
  for (int i = 1; i < 6; ++i) worst = std::abs(c.z(i)) > std::abs(c.z(worst)) ? i : worst;
  const char* axis[3] = {"x", "y", "z"};
  std::string what = worst < 3 ? "turned " + FormatNumber(c.change(worst) * 180 / M_PI, 3) + " deg (" +
                                     FormatNumber(c.z(worst), 2) + " sigma) about " + axis[worst]
                               : "moved " + FormatNumber(c.change(worst), 3) + " mm (" + FormatNumber(c.z(worst), 2) +
                                     " sigma) along " + axis[worst - 3];
  return "camera " + camera + " " + what + "; Mahalanobis " + FormatNumber(c.mahalanobis, 3) + " on 6 parameters, p " +
         FormatNumber(c.p_value, 2);
}

}  // namespace

StatusOr<RigPoseDiff> DiffRigPoses(const RigCalibration& a, const RigCalibration& b, double significance) {
  if (a.names.empty() || b.names.empty() || a.names[0] != b.names[0]) {
    return Status::Error("the rigs' references differ (" + (a.names.empty() ? "" : a.names[0]) + ", " +
                         (b.names.empty() ? "" : b.names[0]) + "): their poses are not comparable");
  }
  if (!(significance > 0 && significance < 1)) return Status::Error("significance: expected a p-value in (0, 1)");
  RigPoseDiff out;
  for (size_t ca = 1; ca < a.names.size(); ++ca) {
    const int cb = b.CameraIndex(a.names[ca]);
    if (cb < 0) continue;
    CameraPoseChange c;
    c.camera = a.names[ca];
    c.change = PoseVector(b.camera_from_reference[cb]) - PoseVector(a.camera_from_reference[ca]);
    if (a.PoseAbsorbedByLens(static_cast<int>(ca)) || b.PoseAbsorbedByLens(cb)) {
      c.judged = false;
      c.summary = "camera " + c.camera + " changed by " + FormatNumber(c.change.tail<3>().norm(), 3) + " mm and " +
                  FormatNumber(c.change.head<3>().norm() * 180 / M_PI, 3) + " deg; not judged: its pose is " +
                  RigCalibration::kPoseAbsorbedNote + " (and its projection difference)";
      out.cameras.push_back(c);
      continue;
    }
    const Matrix6d combined = a.PoseCovariance(static_cast<int>(ca)) + b.PoseCovariance(cb);
    const Eigen::LDLT<Matrix6d> ldlt(combined);
    if (ldlt.info() != Eigen::Success || !(ldlt.vectorD().minCoeff() > 0)) {
      return Status::Error("camera " + c.camera + ": the rigs carry no covariance of its pose to judge the change by");
    }
    c.z = c.change.cwiseQuotient(combined.diagonal().cwiseSqrt());
    c.mahalanobis = std::sqrt(c.change.dot(ldlt.solve(c.change)));
    c.p_value = ChiSquare6UpperTail(c.mahalanobis * c.mahalanobis);
    c.summary = Summary(c.camera, c);
    out.moved = out.moved || c.p_value < significance;
    out.cameras.push_back(c);
  }
  if (out.cameras.empty()) return Status::Error("the rigs share no camera but the reference");
  return out;
}

}  // namespace p4pcal
