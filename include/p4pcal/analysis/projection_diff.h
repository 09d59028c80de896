// SPDX-License-Identifier: Apache-2.0
// Are two calibrations of one camera the same? The difference of their projections across the
// image, with the best-fitting motion between the two camera frames taken out, as mrcal's
// projection diff: for the centre p of each cell of a grid over A's image, the point A sees there
// (at `range_mm` along the ray, or the direction at infinity) is moved by the fitted transform
// into B's frame and projected by B; the difference is that pixel minus p.
//   At infinity the transform is a rotation (3 parameters), at a finite range a rotation and a
//   translation (6), fitted by Gauss-Newton to minimise the sum over the cells of the squared
//   difference, each weighted by the inverse of its variance when both calibrations carry a
//   covariance (the cells where both are determined decide the fit), else equally.
//   With both covariances (the intrinsics' only: a camera file carries no more) each cell's 2 x 2
//   covariance of the difference is J_A C_A J_A^T + J_B C_B J_B^T (central differences at 1e-3
//   of each parameter's sigma; the fit's own uncertainty is left out, which overstates it), and
//   the difference in its own units is the Mahalanobis distance sqrt(d^T C^-1 d).
// The calibrations are consistent when, on every map, 95 % of the cells differ by at most
// `max_sigmas` of their own uncertainty.
#pragma once

#include <limits>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "p4pcal/base/camera.h"
#include "p4pcal/base/cancel.h"
#include "p4pcal/base/error.h"

namespace p4pcal {

struct ProjectionDiffOptions {
  double range_mm = 0.0;  // > 0: a map at this range besides the one at infinity
  int cols = 32, rows = 24;
  double max_sigmas = 3.0;
  const CancelFlag* cancel = nullptr;  // read per grid row: Status::Interrupted

  Status Validate() const;
};

struct ProjectionDiffMap {
  double range_mm = std::numeric_limits<double>::infinity();
  int cols = 0, rows = 0;
  std::vector<Eigen::Vector2d> pixels_px;      // cell centres in A's image, row-major
  std::vector<Eigen::Vector2d> difference_px;  // B's pixel minus A's; NaN where either model cannot
  std::vector<double> sigma_px;                // 1-sigma of the difference along it (NaN: no covariance)
  std::vector<double> sigmas;                  // the difference in units of its uncertainty (Mahalanobis)
  Eigen::Matrix3d b_from_a_rotation = Eigen::Matrix3d::Identity();
  Eigen::Vector3d b_from_a_translation_mm = Eigen::Vector3d::Zero();
  double median_px = 0, max_px = 0;
  Eigen::Vector2d max_at_px = Eigen::Vector2d::Zero();
  double sigmas_p95 = std::numeric_limits<double>::quiet_NaN();  // 95th percentile of `sigmas`
  double max_sigmas = std::numeric_limits<double>::quiet_NaN();
  Eigen::Vector2d max_sigmas_at_px = Eigen::Vector2d::Zero();
};

struct ProjectionDiff {
  std::vector<ProjectionDiffMap> maps;  // at the range (when asked), then at infinity
  bool with_uncertainty = false;        // at least one calibration carries a covariance
  bool consistent = true;               // with_uncertainty: every map's sigmas_p95 <= max_sigmas
  std::string summary;                  // one line: the judgement and where the difference is largest
};

// A and B of the same image size; a covariance is over CameraParameterVector's order (camera.h: the 12
// intrinsics, then a splined lens's knots: a splined camera's covariance without them counts as none);
// a null one: that calibration carries none. With one of
// the two, that one's uncertainty alone judges (the other's taken as 0, which understates the
// difference's uncertainty: the summary says so); with neither, no significance.
StatusOr<ProjectionDiff> DiffProjections(const Intrinsics& a, const Eigen::MatrixXd* a_covariance,
                                         const Intrinsics& b, const Eigen::MatrixXd* b_covariance,
                                         const ProjectionDiffOptions& options = {});

}  // namespace p4pcal
