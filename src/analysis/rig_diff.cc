// SPDX-License-Identifier: Apache-2.0
#include "p4pcal/analysis/rig_diff.h"

#include <cmath>
#include <string>

#include <Eigen/Dense>

#include "p4pcal/base/attitude.h"
#include "p4pcal/base/io.h"
#include "base/statistics.h"

namespace p4pcal {
namespace {

// d = sqrt(v^T C^-1 v) and the components' z-scores; false when C is not positive definite.
template <int N>
bool Judge(const Eigen::Matrix<double, N, 1>& v, const Eigen::Matrix<double, N, N>& c, Eigen::Matrix<double, N, 1>* z,
           double* distance) {
  const Eigen::LDLT<Eigen::Matrix<double, N, N>> ldlt(c);
  if (ldlt.info() != Eigen::Success || !(ldlt.vectorD().minCoeff() > 0)) return false;
  *z = v.cwiseQuotient(c.diagonal().cwiseSqrt());
  *distance = std::sqrt(v.dot(ldlt.solve(v)));
  return true;
}

Vector6d PoseVector(const Pose& p) {
  Vector6d v;
  v << RvecFromRotation(p.rotation), p.translation_mm;
  return v;
}

std::string Summary(const std::string& camera, const CameraPoseChange& c) {
  const char* axis[3] = {"x", "y", "z"};
  const std::string tail = "; Mahalanobis " + FormatNumber(c.mahalanobis, 3) +
                           (c.judged_parameters == 3 ? " on its centre's 3 parameters (its rotation is not determined apart "
                                                       "from a splined lens's knots)"
                                                     : " on 6 parameters") +
                           ", p " + FormatNumber(c.p_value, 2);
  if (c.judged_parameters == 3) {
    int worst = 0;
    for (int i = 1; i < 3; ++i) worst = std::abs(c.centre_z(i)) > std::abs(c.centre_z(worst)) ? i : worst;
    return "camera " + camera + "'s centre moved " + FormatNumber(c.centre_change_mm(worst), 3) + " mm (" +
           FormatNumber(c.centre_z(worst), 2) + " sigma) along " + axis[worst] + tail;
  }
  int worst = 0;
  for (int i = 1; i < 6; ++i) worst = std::abs(c.z(i)) > std::abs(c.z(worst)) ? i : worst;
  std::string what = worst < 3 ? "turned " + FormatNumber(c.change(worst) * 180 / M_PI, 3) + " deg (" +
                                     FormatNumber(c.z(worst), 2) + " sigma) about " + axis[worst]
                               : "moved " + FormatNumber(c.change(worst), 3) + " mm (" + FormatNumber(c.z(worst), 2) +
                                     " sigma) along " + axis[worst - 3];
  return "camera " + camera + " " + what + tail;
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
    c.centre_change_mm = b.Centre(cb) - a.Centre(static_cast<int>(ca));
    const Eigen::Matrix3d centres = a.CentreCovariance(static_cast<int>(ca)) + b.CentreCovariance(cb);
    c.centre_z = c.centre_change_mm.cwiseQuotient(centres.diagonal().cwiseSqrt());
    c.judged_parameters = a.RotationAbsorbedByLens(static_cast<int>(ca)) || b.RotationAbsorbedByLens(cb) ? 3 : 6;
    const bool judged = c.judged_parameters == 3
                            ? Judge<3>(c.centre_change_mm, centres, &c.centre_z, &c.mahalanobis)
                            : Judge<6>(c.change, Matrix6d(a.PoseCovariance(static_cast<int>(ca)) + b.PoseCovariance(cb)), &c.z, &c.mahalanobis);
    if (!judged) return Status::Error("camera " + c.camera + ": the rigs carry no covariance of its pose to judge the change by");
    c.p_value = internal::ChiSquareUpperTail(c.mahalanobis * c.mahalanobis, c.judged_parameters);
    c.summary = Summary(c.camera, c);
    out.moved = out.moved || c.p_value < significance;
    out.cameras.push_back(c);
  }
  if (out.cameras.empty()) return Status::Error("the rigs share no camera but the reference");
  return out;
}

}  // namespace p4pcal
