// SPDX-License-Identifier: Apache-2.0
// Private: the pieces of an OpenCV FileStorage camera file (camera_file.cc) that hold matrices: the
// camera matrix and coefficients' reader, a splined lens's knots, and the calibration record with its
// covariances.
#pragma once

#include <optional>
#include <string>

#include <Eigen/Core>
#include <opencv2/core.hpp>

#include "p4pcal/base/camera.h"
#include "p4pcal/base/error.h"
#include "p4pcal/calibration/calibration_record.h"

namespace p4pcal {
struct Verdict;
}  // namespace p4pcal

namespace p4pcal::internal {

// The map under `key` of an OpenCV FileStorage text, as a file of its own (a rig file's camera,
// rig_file.h, read as a camera file); the error names `source` and the key.
StatusOr<std::string> MapAsFileText(const std::string& text, const std::string& source, const std::string& key);
// A camera file's keys (OpenCvCameraYaml, camera_file.h) into `fs`, at its top level or inside a
// map the caller opened (a rig file's camera).
void WriteOpenCvCamera(const Intrinsics& camera, const CameraCalibrationInfo* info, const Verdict* verdict,
                       cv::FileStorage& fs);

// An Eigen matrix as a CV_64F cv::Mat of its shape, to write with `fs << key << MatOf(m)`.
cv::Mat MatOf(const Eigen::MatrixXd& m);
// An !!opencv-matrix of at most `max_elements`, its size checked before OpenCV allocates it (a
// malformed `rows` once asked for 48 GB).
Status ReadMatrix(const cv::FileStorage& fs, const std::string& key, long long max_elements, const std::string& source,
                  cv::Mat* out);
// The calibration record of a p4pcal calibrate file, when it has `intrinsics_covariance`.
Status ReadCalibrationInfo(const cv::FileStorage& fs, const std::string& source, std::optional<CameraCalibrationInfo>* out);
// A splined lens (model: splined): its grid by mrcal's name and its knots (camera.h order).
Status ReadSplined(const cv::FileStorage& fs, const std::string& source, Intrinsics* camera);
// A splined lens's `splined_knots_covariance`, beside the calibration record (which it needs).
Status ReadKnotsCovariance(const cv::FileStorage& fs, const std::string& source, const Intrinsics& camera,
                           std::optional<CameraCalibrationInfo>* info);

}  // namespace p4pcal::internal
