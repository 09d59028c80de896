// SPDX-License-Identifier: Apache-2.0
// A rig: two or more cameras fixed to each other, calibrated together from frames in which they
// see one planar target. One camera is a rig of one: each camera is first calibrated as Calibrate
// (calibrate.h) calibrates it, with its own options (model, holds, outliers, warp), and those
// solves are then joined into one problem with more cameras:
//   x_c = R_c (R_f X + t_f) + t_c  projected through camera c's intrinsics,
// for every observation of target point X by camera c in frame f, where (R_c, t_c) =
// camera_from_reference of camera c (camera 0, the reference, is the identity) and (R_f, t_f) =
// reference_from_target of frame f. Every camera's free intrinsics, every camera's pose but the
// reference's, one target pose per frame and the board warp (when each camera's options ask for
// it) are estimated together by Levenberg-Marquardt on the whitened residuals (the points and
// outliers of each camera's own calibration).
//   Start: each camera's own calibration; along a spanning tree of the cameras that share frames
// (breadth first from the reference), the component-wise median over the shared frames of
// camera_c_from_target * inverse(camera_p_from_target); each frame's target pose from the first
// camera that sees it. A target that a half turn in its plane maps onto itself, point k onto point
// N-1-k (a checkerboard's or circle grid's), may be labelled either way round by a detector: each
// pair's relative pose is taken from the labelling most shared frames agree on, and a view labelled
// the other way round from its frame is relabelled (src/calibration/rig_start.cc).
//   Uncertainty: the joint covariance of every free intrinsic, every camera pose and the warp, the
// frames' target poses marginalised (the inverse of J^T J over all free parameters, the rows and
// columns of the poses dropped: their cross terms with the rest are kept in what remains), scaled
// by sigma^2 = SSR / (2N - P) (P every free parameter, target poses included) or by the given
// pixel sigma.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "p4pcal/base/camera.h"
#include "p4pcal/base/error.h"
#include "p4pcal/base/pose.h"
#include "p4pcal/base/run_control.h"
#include "p4pcal/base/target.h"
#include "p4pcal/calibration/calibration.h"

namespace p4pcal {

// One camera of a rig: its images' size, its views and the frame each view belongs to (views of
// different cameras with the same frame saw the target in one place), and the options its own
// calibration uses (its `run` is ignored: the rig's).
struct RigCamera {
  std::string name;
  int width_px = 0, height_px = 0;
  std::vector<CalibrationView> views;
  std::vector<std::string> frames;  // one per view
  CalibrateOptions options;
  // Intrinsics known beforehand (e.g. a camera file from this camera's own calibration on other
  // views) with their covariance (camera.h order, sigma^2 scaled): a Gaussian prior on the camera's
  // free intrinsics in the joint solve, residuals s M (theta - theta_prior) with M^T M the prior's
  // information and s the rig's pixel sigma (fixed, below), so that the poses' sigmas include the
  // intrinsics' uncertainty. Its own calibration starts from them (options.initial); a parameter
  // whose prior variance is 0 is held. The lens must be the options' model's.
  std::optional<Intrinsics> prior;
  IntrinsicsCovariance prior_covariance = IntrinsicsCovariance::Zero();
};

struct RigOptions {
  int max_iterations = 200;  // of the joint solve
  // Every camera's intrinsics held exactly (at its prior, or at its own calibration) in the joint
  // solve: the poses' covariance is then conditional on them, smaller than their true uncertainty
  // (RigCalibration::conditional says so). A prior is the honest form.
  bool hold_intrinsics = false;
  // The pixel sigma of every camera (> 0: fixed; 0: estimated from the joint residuals, or with a
  // prior from the cameras' own calibrations: sqrt(sum SSR_c / sum (2 N_c - P_c)), fixed before the
  // solve that weighs the prior by it).
  double pixel_sigma_px = 0.0;
  RunControl run;  // threads of every solve; cancel stops the next one

  Status Validate() const;  // names the offending field
};

// A pose's parameters in the covariance, after the camera's name ("right.tz"): camera_from_reference's
// rotation vector (rad), then its translation (target units).
inline constexpr const char* kRigPoseNames[6] = {"rx", "ry", "rz", "tx", "ty", "tz"};

struct RigCalibration {
  std::vector<std::string> names;  // cameras, the reference first
  // Each camera's own calibration (the joint solve's start): its verdict, views and outliers.
  std::vector<Calibration> cameras;
  // The joint solution: each camera's intrinsics and camera_from_reference (the reference's the
  // identity); each frame's name and reference_from_target (frames no camera used are left out).
  std::vector<Intrinsics> intrinsics;
  std::vector<Pose> camera_from_reference;
  std::vector<std::string> frames;
  std::vector<Pose> reference_from_target;
  Eigen::Vector2d board_warp_mm = Eigen::Vector2d::Zero();

  // The joint covariance (sigma^2 scaled) over `parameter_names`: each camera's free intrinsics in
  // camera.h order ("left.fx") and a splined lens's knots ("right.knot(3,2).du_x", SplinedModel::
  // KnotName; the regularisation's information included), then each camera but the reference's pose as camera_from_reference
  // rotation vector (rad) and translation (target units): "right.rx" .. "right.rz", "right.tx" ..
  // "right.tz", then the warp ("warp_x", "warp_y") when fitted.
  std::vector<std::string> parameter_names;
  Eigen::MatrixXd covariance;

  // true: the intrinsics were held exactly (RigOptions::hold_intrinsics): `covariance` is conditional
  // on them and `note` says so.
  bool conditional = false;
  std::string note;

  double rms_px = 0.0;  // sqrt(SSR / N) over every camera's points (OpenCV's stereoCalibrate RMS)
  std::vector<double> camera_rms_px;  // per camera, in the joint solution
  double ssr = 0.0;                   // whitened
  double sigma_px = 0.0;
  bool sigma_estimated = false;
  int n_points = 0, n_parameters = 0, degrees_of_freedom = 0;
  int iterations = 0;
  // The smallest over the largest eigenvalue of the globals' information (frames marginalised) in
  // correlation form, as Calibration's.
  double information_conditioning = 0.0;
  // shared_frames(a, b): frames in which cameras a and b both have a used view (a == b: the
  // camera's used views).
  Eigen::MatrixXi shared_frames;

  int CameraIndex(const std::string& name) const;  // -1 when there is none
  // The index in `covariance` of parameter `name`, or -1 (held or unknown).
  int ParameterIndex(const std::string& name) const;
  // Camera c's pose covariance, (rotation vector [rad], translation) as `covariance` orders it:
  // zero for the reference.
  Matrix6d PoseCovariance(int c) const;
  // |t| of camera c's camera_from_reference (the distance between the optical centres: the
  // reference's centre in camera c's frame) and its standard deviation to first order.
  double Baseline(int c) const;
  double BaselineStdDev(int c) const;
  // Camera c's optical centre in the reference camera's frame, -R^T t, and its covariance to first
  // order from PoseCovariance (zero for the reference): where the camera is, and how sure.
  Eigen::Vector3d Centre(int c) const;
  Eigen::Matrix3d CentreCovariance(int c) const;
  // True when camera c or the reference has a splined lens whose knots were estimated: such a lens
  // absorbs a small rotation of its camera about its centre into its correction (only the
  // regularisation tells the two apart), so camera c's rotation from the reference, and with it
  // the translation t = -R C, and their sigmas are not a result (measured: their spread over a Monte
  // Carlo 2 to 3 times the sigmas). What the rotation does not move is: the camera's centre C
  // (Centre, CentreCovariance), the baseline, and the points and lengths the rig triangulates
  // (tests/calibration/rig_test.cc, ASplinedCameraTriangulatesHonestly: 0.95 to 1.09).
  bool RotationAbsorbedByLens(int c) const;
  static constexpr const char* kRotationAbsorbedNote =
      "the rotation (and the translation t = -R C with it) is not determined apart from the splined lens's knots "
      "(the lens absorbs a rotation of the camera); the centre, the baseline and the points and lengths the rig "
      "triangulates are";
  // Per entry of camera c's CameraParameterVector (camera.h: its 12 intrinsics, then a splined lens's
  // knots) its index in `covariance`, or -1 (held, or not a parameter of the lens).
  std::vector<int> CameraParameterColumns(int c) const;
  // Camera c's calibration record as a camera file carries it (calibration_record.h), from the joint
  // solution: its RMS in it, the rig's sigma, and its intrinsics' block of `covariance`.
  CameraCalibrationInfo CameraInfo(int c) const;
};

// A camera's name: letters, digits, _ and -, a letter or _ first (a key of the rig file, an item of
// the CLI's NAME=... lists, the prefix of its parameters' names "right.fx"); the error quotes it.
Status CheckRigCameraName(const std::string& name);

// Calibrates a rig (above). Errors: fewer than two cameras, a camera without a name or with a
// name used twice, a view without a frame, a camera that shares no frame with the others (named:
// the rig's poses would be undetermined), a prior on a splined lens (its knots have none), and what Calibrate
// says of a camera's own calibration (prefixed with its name).
StatusOr<RigCalibration> CalibrateRig(const PlanarTarget& target, const std::vector<RigCamera>& cameras,
                                      const RigOptions& options = {});

}  // namespace p4pcal
