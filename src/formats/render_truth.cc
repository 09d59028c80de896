// SPDX-License-Identifier: Apache-2.0
#include "p4pcal/formats/render_truth.h"

#include <string>
#include <vector>
#include <yaml-cpp/yaml.h>

#include "base/projection.h"
#include "p4pcal/base/attitude.h"
#include "p4pcal/base/io.h"
#include "p4pcal/base/pose.h"

namespace p4pcal {

std::string RenderTruthYaml(const std::string& image, const Pose& camera_from_target,
                            const std::vector<Eigen::Vector2d>& truth_px) {
  const Attitude a = AttitudeFromRotation(camera_from_target.rotation);
  const Eigen::Vector3d& t = camera_from_target.translation_mm;
  const Eigen::Vector3d rvec = RvecFromRotation(camera_from_target.rotation);
  YAML::Emitter out;
  out.SetDoublePrecision(17);
  auto triple = [&](const char* key, double x, double y, double z) {
    out << YAML::Key << key << YAML::Value << YAML::Flow << YAML::BeginSeq << x << y << z << YAML::EndSeq;
  };
  out << YAML::BeginMap << YAML::Key << "image" << YAML::Value << YAML::DoubleQuoted << image;
  triple("attitude_deg", DegFromRad(a.azimuth_rad), DegFromRad(a.pitch_rad), DegFromRad(a.roll_rad));
  triple("translation_mm", t(0), t(1), t(2));
  triple("rvec", rvec(0), rvec(1), rvec(2));
  out << YAML::Key << "points_px" << YAML::Value << YAML::BeginSeq;
  for (const auto& p : truth_px) out << YAML::Flow << YAML::BeginSeq << p(0) << p(1) << YAML::EndSeq;
  out << YAML::EndSeq << YAML::EndMap;
  return std::string(out.c_str()) + "\n";
}

}  // namespace p4pcal
