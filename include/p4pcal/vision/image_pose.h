// SPDX-License-Identifier: Apache-2.0
// Images in, attitude with uncertainty out: detection, closed form, refinement and covariance
// for each image of a batch. A bad image gets its status and reason; the others are unaffected.
#pragma once

#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "p4pcal/base/camera.h"
#include "p4pcal/base/error.h"
#include "p4pcal/base/run_control.h"
#include "p4pcal/base/target.h"
#include "p4pcal/estimators/covariance.h"
#include "p4pcal/estimators/estimator.h"
#include "p4pcal/estimators/refine.h"
#include "p4pcal/vision/detect.h"

namespace p4pcal {

inline constexpr double kGimbalReportCosine = 0.0174524;  // cos(89 deg)

struct ImagePoseOptions {
  Estimator estimator = Estimator::kRefined;
  // Image noise, px: > 0 fixes it; 0 ("auto") estimates it from each view's residuals when it
  // has at least `min_dof_for_sigma` degrees of freedom (2n - 6), and uses `fallback_sigma_px`
  // otherwise (the 4-point target has 2), saying so in the message. The same sigma goes to the
  // covariance and to the mirror's chi-square test (refine.pixel_sigma_px is replaced by it).
  double pixel_sigma_px = 0.0;
  int min_dof_for_sigma = 10;
  double fallback_sigma_px = 0.3;
  // A pose whose refined reprojection RMS exceeds this (px) is not a result: no detector
  // localises a target's points that badly, so the camera (a wrong focal length, a distortion
  // that folds the image) or the target does not describe the image, and its covariance, scaled
  // by that residual, would be a precision of nothing. Such a view is kEstimationFailed, naming
  // the RMS. 0: no limit.
  double max_rms_px = 5.0;
  // The covariance of the camera's intrinsics (camera.h order), e.g. from `p4pcal calibrate`:
  // when set, its first-order effect on each pose, S_I Cov_I S_I^T with S_I = d(pose)/d(intrinsics)
  // at the view's points (covariance.h), is added to the pose covariance.
  std::optional<IntrinsicsCovariance> intrinsics_covariance;
  DetectOptions detect;
  RefineOptions refine;
  // EstimateImagePoses' threads and progress (per image); with its cancel set, no further image is
  // begun, and the images not reached have no name.
  RunControl run;

  Status Validate() const;
};

// ImagePoseOptions' own fields as the CLI's flags and Python's keywords name them (option_fields.h):
// every field but the camera's covariance (a file's), `detect` (DetectOptionFields), `refine` and `run`.
const std::vector<OptionField<ImagePoseOptions>>& ImagePoseOptionFields();

// What became of one image: a pose, a failed detection (ImagePose::detection.status says how),
// or a detection from which no pose could be estimated.
enum class PoseStatus { kOk, kDetectionFailed, kEstimationFailed };

struct ImagePose {
  std::string image;
  PoseStatus status = PoseStatus::kDetectionFailed;
  std::string message;
  Detection detection;                   // as measured
  std::vector<Eigen::Vector2d> points_px;  // as used: circle centres with the perspective bias removed
  double circle_bias_px = 0.0;             // largest bias removed (circles only)
  // Valid when status == kOk. Its refinement (estimate.refined: the mirror test, the summary) runs
  // for every estimator; its covariance (estimate.covariance) is the image-noise share, the chosen
  // estimator's (refined: the Jacobian covariance; paper and closed_form: sigma^2 S S^T, their
  // first-order propagation).
  PoseEstimate estimate;
  // The total: estimate.covariance with (when given) the intrinsics' share added to its quantities;
  // its parameters the refined pose's, image noise only. None when no covariance could be computed
  // (`message` says why).
  std::optional<PoseCovariance> covariance;
  std::optional<Matrix6d> intrinsics_covariance;  // the intrinsics' share (q order), when propagated
  double rms_px = 0.0;          // RMS reprojection error of the estimate
  // |pitch| within 1 deg of 90 (cos(pitch) < kGimbalReportCosine): azimuth and roll are not
  // separately determined; said in `message` and the YAML.
  bool near_gimbal_limit = false;
  std::vector<Eigen::Vector2d> reprojected;  // target points reprojected at the estimate

  bool ok() const { return status == PoseStatus::kOk; }
  // "ok", the detection's status ("not_found", "unreadable", ...; detect.h) or
  // "estimation_failed": the CSV's and YAML's status.
  const char* StatusName() const;
};

// Image files named by `paths`: files, directories (their images, sorted) or glob patterns.
// Fails, naming it, for a path that matches nothing.
StatusOr<std::vector<std::string>> ExpandImagePaths(const std::vector<std::string>& paths);

ImagePose EstimateImagePose(const std::string& image_path, const Intrinsics& camera,
                            const PlanarTarget& target, const ImagePoseOptions& options);
// The steps of EstimateImagePose after detection, for a detection made by DetectTarget or
// elsewhere (pixels in target order; `circles` set for measured circle centres, whose
// perspective bias is then removed). A detection whose status is not kOk is returned as the
// result's status; `image` names the view in the result.
ImagePose PoseFromDetection(const Intrinsics& camera, const PlanarTarget& target, Detection detection,
                            const ImagePoseOptions& options, const std::string& image = "");

// One result per path, in input order whatever options.threads.
std::vector<ImagePose> EstimateImagePoses(const std::vector<std::string>& image_paths,
                                          const Intrinsics& camera, const PlanarTarget& target,
                                          const ImagePoseOptions& options);


}  // namespace p4pcal
