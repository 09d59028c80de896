// SPDX-License-Identifier: Apache-2.0
#include "p4pcal/formats/rig_file.h"

#include <cmath>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "p4pcal/base/io.h"
#include "p4pcal/formats/camera_file.h"
#include "formats/chain_files.h"
#include "formats/opencv_storage.h"

namespace p4pcal {
namespace {

using internal::MatOf;

// The sigmas of a pose covariance's rotation vector (deg) and translation.
std::pair<cv::Mat, cv::Mat> PoseStdDevs(const Matrix6d& covariance) {
  const Eigen::VectorXd sd = covariance.diagonal().cwiseMax(0.0).cwiseSqrt();
  return {MatOf((sd.head<3>() * 180.0 / M_PI).transpose()), MatOf(sd.tail<3>().transpose())};
}

cv::Mat RvecOf(const Eigen::Matrix3d& rotation) { return MatOf(RvecFromRotation(rotation).transpose()); }

Status Error(const std::string& source, const std::string& what) { return Status::Error(source + ": " + what); }

// A matrix under `key` of `node` with the given shape (rows, cols; -1 any), every element finite.
StatusOr<Eigen::MatrixXd> MatrixAt(const cv::FileNode& node, const std::string& key, int rows, int cols,
                                   const std::string& source) {
  cv::Mat m;
  if (node[key].empty()) return Error(source, key + ": missing");
  node[key] >> m;
  if (m.empty() || m.channels() != 1 || (rows >= 0 && m.rows * m.cols != rows * std::max(cols, 1)) ||
      (rows < 0 && m.rows != m.cols)) {
    return Error(source, key + ": a matrix of the wrong shape");
  }
  m.convertTo(m, CV_64F);
  if (rows >= 0 && cols >= 0) m = m.reshape(1, rows);
  Eigen::MatrixXd out(m.rows, m.cols);
  for (int i = 0; i < m.rows; ++i) {
    for (int j = 0; j < m.cols; ++j) out(i, j) = m.at<double>(i, j);
  }
  if (!out.allFinite()) return Error(source, key + ": an element that is not a number");
  return out;
}

StatusOr<cv::FileStorage> OpenText(const std::string& text, const std::string& source) {
  try {
    cv::FileStorage fs(text, cv::FileStorage::READ | cv::FileStorage::MEMORY | cv::FileStorage::FORMAT_YAML);
    if (!fs.isOpened() || fs["cameras"].empty() || !fs["cameras"].isSeq()) return Error(source, "not a rig file (no cameras:)");
    return fs;
  } catch (const cv::Exception& e) {
    return Error(source, "not a rig file (" + e.msg + ")");
  }
}

}  // namespace

std::string RigYaml(const RigCalibration& rig, const RigVerdict* verdict) {
  cv::FileStorage fs(".yaml", cv::FileStorage::WRITE | cv::FileStorage::MEMORY | cv::FileStorage::FORMAT_YAML);
  fs << "reference" << rig.names[0];
  if (rig.conditional) fs << "conditional" << 1 << "note" << rig.note;
  fs << "cameras" << "[";
  for (const std::string& n : rig.names) fs << n;
  fs << "]";
  for (size_t c = 0; c < rig.names.size(); ++c) {
    const CameraCalibrationInfo info = rig.CameraInfo(static_cast<int>(c));
    const Pose& pose = rig.camera_from_reference[c];
    fs << rig.names[c] << "{";
    internal::WriteOpenCvCamera(rig.intrinsics[c], &info, verdict != nullptr ? &verdict->cameras[c] : nullptr, fs);
    const auto [rotation_sd, translation_sd] = PoseStdDevs(rig.PoseCovariance(static_cast<int>(c)));
    fs << "rotation" << MatOf(pose.rotation) << "rvec" << RvecOf(pose.rotation)
       << "translation" << MatOf(pose.translation_mm.transpose()) << "rotation_std_dev_deg" << rotation_sd
       << "translation_std_dev" << translation_sd << "baseline" << rig.Baseline(static_cast<int>(c))
       << "baseline_std_dev" << rig.BaselineStdDev(static_cast<int>(c));
    if (rig.RotationAbsorbedByLens(static_cast<int>(c))) fs << "pose_note" << RigCalibration::kRotationAbsorbedNote;
    fs << "}";
  }
  fs << "parameter_names" << "[";
  for (const std::string& n : rig.parameter_names) fs << n;
  fs << "]" << "covariance" << MatOf(rig.covariance);
  fs << "avg_reprojection_error" << rig.rms_px << "pixel_sigma" << rig.sigma_px << "n_points" << rig.n_points
     << "n_frames" << static_cast<int>(rig.frames.size());
  fs << "shared_frames" << MatOf(rig.shared_frames.cast<double>());
  if (verdict != nullptr) {
    fs << "rig_verdict" << "{" << "headline" << verdict->headline << "severity" << SeverityName(verdict->severity())
       << "usability" << UsabilityName(verdict->usability()) << "findings" << "[";
    for (const RigFinding& f : verdict->findings) {
      fs << "{" << "check" << f.check << "severity" << SeverityName(f.severity) << "summary" << f.summary << "}";
    }
    fs << "]" << "}";
  }
  return fs.releaseAndGetString();
}

StatusOr<std::string> OpenCvStereoYaml(const RigCalibration& rig) {
  if (rig.names.size() != 2) {
    return Status::Error("OpenCV's stereo file holds two cameras, the rig has " + std::to_string(rig.names.size()));
  }
  cv::FileStorage fs(".yaml", cv::FileStorage::WRITE | cv::FileStorage::MEMORY | cv::FileStorage::FORMAT_YAML);
  Eigen::Matrix3d k[2];
  for (int c = 0; c < 2; ++c) {
    const Intrinsics& camera = rig.intrinsics[c];
    if (camera.lens != LensModel::kBrownConrady && camera.lens != LensModel::kKannalaBrandt) {
      return Status::Error("camera " + rig.names[c] + ": OpenCV's stereo file has no " +
                           (camera.lens == LensModel::kSplined ? "splined" : "double sphere") + " model");
    }
    k[c] << camera.fx_px, 0, camera.cx_px, 0, camera.fy_px, camera.cy_px, 0, 0, 1;
    const std::vector<double> d = OpenCvDistortionCoefficients(camera);
    fs << "M" + std::to_string(c + 1) << MatOf(k[c]) << "D" + std::to_string(c + 1) << cv::Mat(d, true).reshape(1, 1);
  }
  const Pose& right_from_left = rig.camera_from_reference[1];
  const Eigen::Vector3d& t = right_from_left.translation_mm;
  Eigen::Matrix3d skew;
  skew << 0, -t(2), t(1), t(2), 0, -t(0), -t(1), t(0), 0;
  const Eigen::Matrix3d e = skew * right_from_left.rotation;
  const Eigen::Matrix3d f = k[1].inverse().transpose() * e * k[0].inverse();
  fs << "R" << MatOf(right_from_left.rotation) << "T" << MatOf(t) << "E" << MatOf(e) << "F" << MatOf(f);
  const Matrix6d covariance = rig.PoseCovariance(1);
  const auto [rotation_sd, translation_sd] = PoseStdDevs(covariance);
  fs << "rotation_std_dev_deg" << rotation_sd << "translation_std_dev" << translation_sd
     << "extrinsics_covariance" << MatOf(covariance);
  return fs.releaseAndGetString();
}

StatusOr<std::string> RigCameraText(const std::string& text, const std::string& source, const std::string& camera) {
  if (Status s = OpenText(text, source).status(); !s.ok()) return s;
  return internal::MapAsFileText(text, source, camera);
}

StatusOr<RigCalibration> ParseRigFile(const std::string& text, const std::string& source) {
  StatusOr<cv::FileStorage> fs = OpenText(text, source);
  if (!fs.ok()) return fs.status();
  RigCalibration rig;
  for (const cv::FileNode& n : (*fs)["cameras"]) rig.names.push_back(static_cast<std::string>(n));
  if (rig.names.size() < 2) return Error(source, "cameras: a rig has two or more");
  for (const std::string& name : rig.names) {
    const std::string where = source + ":" + name;
    StatusOr<std::string> camera_text = RigCameraText(text, source, name);
    if (!camera_text.ok()) return camera_text.status();
    StatusOr<Intrinsics> camera = ParseCameraFile(*camera_text, where);
    if (!camera.ok()) return camera.status();
    rig.intrinsics.push_back(*camera);
    const cv::FileNode node = (*fs)[name];
    StatusOr<Eigen::MatrixXd> rotation = MatrixAt(node, "rotation", 3, 3, where);
    StatusOr<Eigen::MatrixXd> translation = MatrixAt(node, "translation", 3, 1, where);
    if (!rotation.ok()) return rotation.status();
    if (!translation.ok()) return translation.status();
    const Pose pose{*rotation, translation->col(0)};
    if (Status s = pose.Validate(); !s.ok()) return s.WithContext(where + ": rotation");
    rig.camera_from_reference.push_back(pose);
  }
  for (const cv::FileNode& n : (*fs)["parameter_names"]) rig.parameter_names.push_back(static_cast<std::string>(n));
  StatusOr<Eigen::MatrixXd> covariance = MatrixAt(fs->root(), "covariance", -1, -1, source);
  if (!covariance.ok()) return covariance.status();
  if (covariance->rows() != static_cast<int>(rig.parameter_names.size())) {
    return Error(source, "covariance: " + std::to_string(covariance->rows()) + " rows for " +
                             std::to_string(rig.parameter_names.size()) + " parameter_names");
  }
  if (!covariance->isApprox(covariance->transpose(), 1e-9) || (covariance->diagonal().array() < 0).any()) {
    return Error(source, "covariance: not symmetric with a non-negative diagonal");
  }
  rig.covariance = *covariance;
  rig.sigma_px = static_cast<double>((*fs)["pixel_sigma"]);
  rig.conditional = static_cast<int>((*fs)["conditional"]) != 0;
  rig.note = static_cast<std::string>((*fs)["note"]);
  rig.rms_px = static_cast<double>((*fs)["avg_reprojection_error"]);
  if (!(rig.sigma_px >= 0) || !std::isfinite(rig.sigma_px)) return Error(source, "pixel_sigma: expected a number of px");
  return rig;
}

StatusOr<RigCalibration> LoadRigFile(const std::string& path) {
  StatusOr<std::string> text = ReadFile(path);
  if (!text.ok()) return text.status();
  return ParseRigFile(*text, path);
}

namespace {

std::vector<internal::ChainCamera> ChainOf(const RigCalibration& rig) {
  std::vector<internal::ChainCamera> chain;
  for (size_t c = 0; c < rig.names.size(); ++c) {
    internal::ChainCamera& camera = chain.emplace_back();
    camera.name = rig.names[c];
    camera.camera = rig.intrinsics[c];
    camera.camera_from_reference = rig.camera_from_reference[c];
    for (size_t d = 0; d < rig.names.size(); ++d) {
      if (d != c && rig.shared_frames(c, d) > 0) camera.overlaps.push_back(static_cast<int>(d));
    }
  }
  return chain;
}

}  // namespace

StatusOr<std::string> KalibrRigCamchainYaml(const RigCalibration& rig) { return internal::KalibrCamchainText(ChainOf(rig)); }

StatusOr<std::string> BasaltRigCalibrationJson(const RigCalibration& rig) {
  return internal::BasaltCalibrationText(ChainOf(rig));
}

}  // namespace p4pcal
