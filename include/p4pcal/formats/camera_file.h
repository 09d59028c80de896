// SPDX-License-Identifier: Apache-2.0
// Camera files users already have, read and written:
//  - OpenCV FileStorage YAML (`%YAML:1.0`, `camera_matrix` and `distortion_coefficients` as
//    `!!opencv-matrix`, `image_width`, `image_height`), as OpenCV's calibration sample writes;
//    `p4pcal calibrate` adds its calibration record (CameraCalibrationInfo) under its own keys;
//  - ROS `camera_info` YAML (camera_calibration_parsers: `image_width`, `image_height`,
//    `camera_matrix: {rows, cols, data}`, `distortion_model: plumb_bob` or
//    `rational_polynomial`, `distortion_coefficients: {rows, cols, data}`);
//    and `equidistant` (cv::fisheye's kb4);
//  - Kalibr's camchain YAML (`cam0: {camera_model: pinhole | ds, intrinsics, distortion_model:
//    radtan | equidistant | none, distortion_coeffs, resolution}`), its first camera;
//  - Basalt's calibration JSON (`value0.intrinsics[0]`: camera_type pinhole | kb4 | ds with its
//    named parameters, `value0.resolution[0]`), its first camera;
//  - mrcal's .cameramodel (a Python dict literal: `lensmodel` LENSMODEL_PINHOLE or
//    LENSMODEL_OPENCV4, 5, 8, `intrinsics`, `imagersize`, `extrinsics` rt_fromref; its
//    `optimization_inputs` skipped);
//  - p4pcal's own YAML: a `camera:` map with the keys of docs/config.md.
// Distortion: OpenCV's 4, 5 or 8 coefficients (k1 k2 p1 p2 [k3 [k4 k5 k6]]); the thin-prism
// and tilt coefficients of 12- and 14-element vectors are an error unless they are zero. A
// fisheye lens in OpenCV's YAML says so with `model`: `kb4` (cv::fisheye's k1 k2 k3 k4) or `ds`
// (the double sphere's xi alpha).
#pragma once

#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "p4pcal/base/camera.h"
#include "p4pcal/base/error.h"
#include "p4pcal/base/pose.h"
#include "p4pcal/calibration/calibration_record.h"

namespace p4pcal {

struct Verdict;

struct CameraFile {
  Intrinsics camera;
  std::optional<CameraCalibrationInfo> calibration;  // present when the file carries a covariance
  // An mrcal model's extrinsics (rt_fromref) when they are not the identity; the translation in
  // the units of the calibration that made it.
  std::optional<Pose> camera_from_reference;
};

// Errors are one line naming the file and the key ("cam.yaml: camera_matrix: missing"). The Load
// forms take "RIG.yaml:NAME" (no file of that name) as camera NAME of a rig file (rig_file.h).
StatusOr<CameraFile> ParseCameraFileWithCalibration(const std::string& text, const std::string& source);
StatusOr<CameraFile> LoadCameraFileWithCalibration(const std::string& path);
StatusOr<Intrinsics> ParseCameraFile(const std::string& text, const std::string& source);
StatusOr<Intrinsics> LoadCameraFile(const std::string& path);

// A camera from OpenCV's camera matrix K ([fx 0 cx; 0 fy cy; 0 0 1], px) and distortion vector
// (4, 5, 8, 12 or 14 coefficients as above), image size in px. Errors name "K" or "dist", or say
// what Intrinsics::Validate found.
StatusOr<Intrinsics> IntrinsicsFromOpenCv(const Eigen::Matrix3d& camera_matrix,
                                          const std::vector<double>& distortion_coefficients, int width_px,
                                          int height_px);
// A Kannala-Brandt camera from cv::fisheye's K and D (k1 k2 k3 k4, exactly 4).
StatusOr<Intrinsics> IntrinsicsFromOpenCvFisheye(const Eigen::Matrix3d& camera_matrix, const std::vector<double>& d,
                                                 int width_px, int height_px);
// OpenCV's distortion vector of a camera: k1 k2 p1 p2 k3, and k4 k5 k6 when they are not all zero.
std::vector<double> OpenCvDistortionCoefficients(const Intrinsics& camera);

// OpenCV FileStorage YAML (written by cv::FileStorage), with the calibration record when given.
// The distortion vector has 5 coefficients, or 8 when k4..k6 are not all zero (or `info`
// names k4).
// With a verdict (analysis/verdict.h): a `verdict` map (headline, severity, and `findings`, a
// sequence of maps: check, severity, figure, threshold, unit) after the record.
std::string OpenCvCameraYaml(const Intrinsics& camera, const CameraCalibrationInfo* info = nullptr,
                             const Verdict* verdict = nullptr);
// ROS camera_info YAML (camera_calibration_parsers' layout), `camera_name` as given. ROS has no
// double sphere model: an error for that lens.
StatusOr<std::string> RosCameraInfoYaml(const Intrinsics& camera, const std::string& camera_name);
// Kalibr's camchain YAML with the camera as cam0 (and its `rostopic`, which Kalibr's IMU-camera
// tool reads, when given); an error for a lens Kalibr's models cannot hold (Brown-Conrady with
// k3..k6).
StatusOr<std::string> KalibrCamchainYaml(const Intrinsics& camera, const std::string& rostopic = "");
// Basalt's calibration JSON with the camera as its only one (T_imu_cam the identity); an error for
// a Brown-Conrady lens with distortion (Basalt has none).
StatusOr<std::string> BasaltCalibrationJson(const Intrinsics& camera);
// mrcal's .cameramodel with the leanest of LENSMODEL_PINHOLE, OPENCV4, 5 or 8 that holds the
// coefficients (each projects as camera.h does), 17 significant digits, extrinsics
// `camera_from_reference` (null: the identity); an error for a fisheye lens (mrcal has no kb4 or
// double sphere model).
StatusOr<std::string> MrcalCameramodelText(const Intrinsics& camera, const Pose* camera_from_reference = nullptr);
Status SaveCameraFile(const std::string& path, const Intrinsics& camera,
                      const CameraCalibrationInfo* info = nullptr);  // atomic

}  // namespace p4pcal
