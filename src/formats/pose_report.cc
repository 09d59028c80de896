// SPDX-License-Identifier: Apache-2.0
#include "p4pcal/formats/pose_report.h"

#include <cmath>
#include <sstream>
#include <string>
#include <vector>
#include <yaml-cpp/yaml.h>

#include "p4pcal/base/attitude.h"
#include "p4pcal/base/io.h"

namespace p4pcal {

std::string UnmetRequirement(const ImagePose& pose, const PoseRequirement& requirement) {
  if (!pose.ok()) return std::string("no pose: ") + pose.StatusName();
  if (!pose.covariance) return "no covariance";
  return requirement.Unmet(pose.covariance->Sigmas());
}

Table ImagePosesTable(const std::vector<ImagePose>& poses, const PoseRequirement* requirement) {
  Table table{ColumnsOfHeader(kPoseCsvHeader), {}};
  for (const ImagePose& p : poses) {
    std::vector<Cell> row(table.columns.size());
    row[0] = p.image;
    row[1] = std::string(p.StatusName());
    row[2] = static_cast<long long>(p.ok() ? p.points_px.size() : 0);
    if (p.ok()) {
      const Attitude& a = p.estimate.attitude;
      const Eigen::Vector3d& t = p.estimate.camera_from_target.translation_mm;
      const double values[6] = {DegFromRad(a.azimuth_rad), DegFromRad(a.pitch_rad), DegFromRad(a.roll_rad),
                                t(0), t(1), t(2)};
      for (int q = 0; q < 6; ++q) row[3 + q] = Number{values[q]};
      if (p.covariance) {
        const Vector6d s = p.covariance->Sigmas();
        for (int q = 0; q < 6; ++q) row[9 + q] = Number{q < 3 ? DegFromRad(s(q)) : s(q)};
      }
      const Eigen::Vector3d rvec = RvecFromRotation(NearestRotation(p.estimate.camera_from_target.rotation));
      row[15] = Number{p.rms_px};
      for (int i = 0; i < 3; ++i) row[16 + i] = Number{rvec(i)};
      row[19] = p.estimate.refined && p.estimate.refined->ambiguous;
    }
    if (requirement != nullptr) row[20] = std::string(UnmetRequirement(p, *requirement).empty() ? "yes" : "no");
    row[21] = p.message;
    table.rows.push_back(std::move(row));
  }
  return table;
}

std::string ImagePosesCsv(const std::vector<ImagePose>& poses, const PoseRequirement* requirement) {
  return CsvText(ImagePosesTable(poses, requirement));
}

namespace {

// A 6x6 q-order covariance in deg and mm, as rows.
void EmitCovariance(YAML::Emitter& out, const char* key, const Matrix6d& q) {
  out << YAML::Key << key << YAML::Value << YAML::BeginSeq;
  for (int i = 0; i < 6; ++i) {
    out << YAML::Flow << YAML::BeginSeq;
    for (int j = 0; j < 6; ++j) out << q(i, j) * (i < 3 ? DegFromRad(1.0) : 1.0) * (j < 3 ? DegFromRad(1.0) : 1.0);
    out << YAML::EndSeq;
  }
  out << YAML::EndSeq;
}

void EmitTriple(YAML::Emitter& out, const char* key, double a, double b, double c) {
  out << YAML::Key << key << YAML::Value << YAML::Flow << YAML::BeginSeq << a << b << c << YAML::EndSeq;
}

}  // namespace

std::string ImagePosesYaml(const std::vector<ImagePose>& poses) {
  YAML::Emitter out;
  out.SetDoublePrecision(17);
  out << YAML::Comment("p4pcal pose: camera_from_target per image; angles in deg, lengths in mm") << YAML::Newline
      << YAML::Comment("covariance order: azimuth, pitch, roll [deg], tx, ty, tz [mm]; covariance is the total,") << YAML::Newline
      << YAML::Comment("covariance_pixels the image-noise share, covariance_intrinsics the intrinsics' share");
  out << YAML::BeginMap << YAML::Key << "images" << YAML::Value << YAML::BeginSeq;
  for (const ImagePose& p : poses) {
    out << YAML::BeginMap;
    out << YAML::Key << "image" << YAML::Value << YAML::DoubleQuoted << p.image;
    out << YAML::Key << "status" << YAML::Value << p.StatusName();
    out << YAML::Key << "message" << YAML::Value << YAML::DoubleQuoted << p.message;
    if (p.ok()) {
      const Attitude& a = p.estimate.attitude;
      const Eigen::Vector3d& t = p.estimate.camera_from_target.translation_mm;
      out << YAML::Key << "estimator" << YAML::Value << EstimatorName(p.estimate.estimator);
      EmitTriple(out, "attitude_deg", DegFromRad(a.azimuth_rad), DegFromRad(a.pitch_rad), DegFromRad(a.roll_rad));
      EmitTriple(out, "translation_mm", t(0), t(1), t(2));
      out << YAML::Key << "rms_px" << YAML::Value << p.rms_px;
      if (p.covariance) {
        out << YAML::Key << "pixel_sigma_px" << YAML::Value << p.covariance->sigma_px;
        out << YAML::Key << "pixel_sigma_estimated" << YAML::Value << p.covariance->sigma_estimated;
        out << YAML::Key << "degrees_of_freedom" << YAML::Value << p.covariance->degrees_of_freedom;
        EmitCovariance(out, "covariance", p.covariance->quantities);
        EmitCovariance(out, "covariance_pixels", p.estimate.covariance->quantities);
        if (p.intrinsics_covariance) EmitCovariance(out, "covariance_intrinsics", *p.intrinsics_covariance);
      }
      // PoseFromDetection always refines; an ImagePose made otherwise may not have.
      const RefinedPose refined = p.estimate.refined.value_or(RefinedPose());
      out << YAML::Key << "ambiguous" << YAML::Value << refined.ambiguous;
      out << YAML::Key << "near_gimbal_limit" << YAML::Value << p.near_gimbal_limit;
      if (refined.has_mirror) {
        const Attitude m = AttitudeFromRotation(refined.mirror.rotation);
        out << YAML::Key << "mirror" << YAML::Value << YAML::BeginMap;
        EmitTriple(out, "attitude_deg", DegFromRad(m.azimuth_rad), DegFromRad(m.pitch_rad), DegFromRad(m.roll_rad));
        out << YAML::Key << "rms_px" << YAML::Value << refined.mirror_rms_px;
        out << YAML::Key << "chi2_difference" << YAML::Value << refined.chi2_difference;
        out << YAML::EndMap;
      }
      out << YAML::Key << "points_px" << YAML::Value << YAML::BeginSeq;
      for (const Eigen::Vector2d& px : p.points_px) {
        out << YAML::Flow << YAML::BeginSeq << px(0) << px(1) << YAML::EndSeq;
      }
      out << YAML::EndSeq;
    }
    out << YAML::EndMap;
  }
  out << YAML::EndSeq << YAML::EndMap;
  return std::string(out.c_str()) + "\n";
}

}  // namespace p4pcal
