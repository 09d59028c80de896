// SPDX-License-Identifier: Apache-2.0
// A rig's files (calibration/rig.h): p4pcal's rig file, OpenCV's stereo file for two cameras,
// Kalibr's camchain and Basalt's calibration.
#pragma once

#include <string>

#include "p4pcal/analysis/rig_verdict.h"
#include "p4pcal/base/error.h"
#include "p4pcal/calibration/rig.h"

namespace p4pcal {

// The rig file, OpenCV FileStorage YAML: `reference` and `cameras` (names, the reference first);
// per camera a map under its name with every key of its camera file (camera_file.h; its
// intrinsics_covariance the joint covariance's block, so that it includes what the other cameras'
// frames taught it) and its camera_from_reference as `rotation` (3 x 3), `rvec` (rad) and
// `translation` (target units) with `rotation_std_dev_deg`, `translation_std_dev` and `baseline`,
// `baseline_std_dev`; then the joint `parameter_names` and `covariance` (rig.h's order), and the fit:
// `avg_reprojection_error` (px), `pixel_sigma` (px), `n_points`, `n_frames`, `shared_frames`.
// With `verdict` (not null): each camera's own verdict in its map (as its camera file has it) and the
// rig's findings as `rig_verdict` (headline, severity, per finding check, severity, summary).
std::string RigYaml(const RigCalibration& rig, const RigVerdict* verdict = nullptr);

// cv::stereoCalibrate's results under its sample's names, for a rig of two cameras (camera 1 from
// the reference): M1 D1 M2 D2 (camera matrices and distortion), R T (right from left, T in the
// target's units), E = [T]x R, F = M2^-T E M1^-1; and what stereoCalibrate does not give:
// `rotation_std_dev_deg` (of the rotation vector's three components), `translation_std_dev` and
// `extrinsics_covariance` (6 x 6: rotation vector in rad, then translation). An error for another
// number of cameras or a lens OpenCV's matrices cannot hold (ds, splined).
StatusOr<std::string> OpenCvStereoYaml(const RigCalibration& rig);

// Kalibr's camchain of the rig: cam0 (the reference), cam1, ... in the rig's order, each with its
// intrinsics as KalibrCamchainYaml (camera_file.h) writes them, `T_cn_cnm1` for n > 0 (camera n from
// camera n - 1, 4 x 4, metres: the target's mm / 1000) and `cam_overlaps` (the cameras it shares
// frames with). Kalibr's camchain has no uncertainty: the rig file keeps it. An error naming the
// camera whose lens Kalibr cannot hold (radtan has k1 k2 p1 p2 only; no splined model).
StatusOr<std::string> KalibrRigCamchainYaml(const RigCalibration& rig);
// Basalt's calibration JSON of the rig: per camera `T_imu_cam` (the camera's pose in the reference,
// x_reference = T x_camera, metres, quaternion x y z w; the reference is the identity), its intrinsics
// and resolution. An error naming the camera with a Brown-Conrady or splined lens.
StatusOr<std::string> BasaltRigCalibrationJson(const RigCalibration& rig);

// A rig file as RigYaml writes it: names, intrinsics, camera_from_reference, the joint covariance
// with its names and the fit's sigma (the cameras' own calibrations and the frames are not in it).
// Errors name the file and the key (a camera "FILE:NAME").
StatusOr<RigCalibration> ParseRigFile(const std::string& text, const std::string& source);
StatusOr<RigCalibration> LoadRigFile(const std::string& path);
// One camera of a rig file as its own camera file's text (camera_file.h reads it).
StatusOr<std::string> RigCameraText(const std::string& text, const std::string& source, const std::string& camera);

}  // namespace p4pcal
