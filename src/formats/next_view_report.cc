// SPDX-License-Identifier: Apache-2.0
// next-view's CSV, YAML and SVG (next_view_report.h).
#include "p4pcal/formats/next_view_report.h"

#include <cmath>
#include <sstream>
#include <string>

#include <yaml-cpp/yaml.h>

#include "p4pcal/base/attitude.h"
#include "p4pcal/base/io.h"
#include "p4pcal/estimators/pose_requirement.h"
#include "formats/svg_plot.h"

namespace p4pcal {
namespace {

// The unit suffix of a parameter's sigma column: px for the focal lengths and principal point.
std::string SigmaColumn(int k, LensModel lens) {
  return std::string("sigma_") + IntrinsicParameterName(k, lens) + (k < 4 ? "_px" : "");
}

double GainPercent(const NextViewReport& r, const ViewOutlook& o) {
  return r.current.objective > 0 ? 100.0 * (1.0 - o.objective / r.current.objective) : 0.0;
}

bool PoseColumns(const NextViewReport& r) { return r.options.objective == NextViewObjective::kPose; }

std::string ObjectiveText(const NextViewReport& r) {
  switch (r.options.objective) {
    case NextViewObjective::kWorstProjection:
      return "worst projection uncertainty at " + FormatNumber(r.range_mm, 5) + " mm";
    case NextViewObjective::kMeanProjection:
      return "mean projection uncertainty at " + FormatNumber(r.range_mm, 5) + " mm";
    case NextViewObjective::kParameters:
      return "largest parameter sigma over its requirement";
    case NextViewObjective::kPose:
      return "largest pose sigma at the working pose over its requirement";
  }
  return "";
}

}  // namespace

std::string NextViewCsv(const NextViewReport& r) {
  std::ostringstream out;
  out << "rank,image,expected_objective,unit,gain_percent,met,n_points,distance_mm,tilt_deg,azimuth_deg,pitch_deg,"
         "roll_deg,tx_mm,ty_mm,tz_mm";
  for (int k : r.parameters) out << "," << SigmaColumn(k, r.camera.lens);
  if (PoseColumns(r)) {
    for (int q = 0; q < 6; ++q) out << ",sigma_" << PoseQuantityName(q) << (q < 3 ? "_deg" : "_mm");
  }
  out << "\n";
  for (size_t i = 0; i < r.ranked.size(); ++i) {
    const RankedView& v = r.ranked[i];
    const Attitude a = v.camera_from_target.attitude();
    const Eigen::Vector3d& t = v.camera_from_target.translation_mm;
    out << i + 1 << "," << CsvField(v.image) << "," << FormatNumber(v.outlook.objective, 6) << ","
        << NextViewObjectiveUnit(r.options.objective) << "," << FormatNumber(GainPercent(r, v.outlook), 4) << ","
        << (v.outlook.met ? "yes" : "no") << "," << v.outlook.n_points << "," << FormatNumber(v.distance_mm, 6) << ","
        << FormatNumber(v.tilt_deg, 4) << "," << FormatNumber(DegFromRad(a.azimuth_rad), 6) << ","
        << FormatNumber(DegFromRad(a.pitch_rad), 6) << "," << FormatNumber(DegFromRad(a.roll_rad), 6) << ","
        << FormatNumber(t(0), 6) << "," << FormatNumber(t(1), 6) << "," << FormatNumber(t(2), 6);
    for (int k : r.parameters) out << "," << FormatNumber(std::sqrt(v.outlook.covariance(k, k)), 6);
    if (PoseColumns(r)) {
      for (int q = 0; q < 6; ++q) out << "," << FormatNumber(q < 3 ? DegFromRad(v.outlook.pose_sigmas(q)) : v.outlook.pose_sigmas(q), 6);
    }
    out << "\n";
  }
  return out.str();
}

std::string NextViewYaml(const NextViewReport& r) {
  YAML::Emitter out;
  out.SetDoublePrecision(10);
  out << YAML::Comment("p4pcal next-view: candidates best first; camera_from_target angles in deg (R = R_Y R_X R_Z), "
                       "lengths in mm, pixels in px")
      << YAML::Newline;
  out << YAML::BeginMap;
  out << YAML::Key << "objective" << YAML::Value << NextViewObjectiveName(r.options.objective);
  out << YAML::Key << "objective_text" << YAML::Value << ObjectiveText(r);
  out << YAML::Key << "unit" << YAML::Value << NextViewObjectiveUnit(r.options.objective);
  out << YAML::Key << "views" << YAML::Value << r.views;
  out << YAML::Key << "current_objective" << YAML::Value << r.current.objective;
  out << YAML::Key << "requirement" << YAML::Value << YAML::DoubleQuoted << r.requirement;
  out << YAML::Key << "met" << YAML::Value << r.met;
  out << YAML::Key << "image_width_px" << YAML::Value << r.camera.width_px;
  out << YAML::Key << "image_height_px" << YAML::Value << r.camera.height_px;
  out << YAML::Key << "candidates" << YAML::Value << YAML::BeginSeq;
  for (size_t i = 0; i < r.ranked.size(); ++i) {
    const RankedView& v = r.ranked[i];
    const Attitude a = v.camera_from_target.attitude();
    const Eigen::Vector3d& t = v.camera_from_target.translation_mm;
    out << YAML::BeginMap << YAML::Key << "rank" << YAML::Value << i + 1;
    out << YAML::Key << "image" << YAML::Value << YAML::DoubleQuoted << v.image;
    out << YAML::Key << "expected_objective" << YAML::Value << v.outlook.objective;
    out << YAML::Key << "met" << YAML::Value << v.outlook.met;
    out << YAML::Key << "n_points" << YAML::Value << v.outlook.n_points;
    out << YAML::Key << "distance_mm" << YAML::Value << v.distance_mm << YAML::Key << "tilt_deg" << YAML::Value << v.tilt_deg;
    out << YAML::Key << "attitude_deg" << YAML::Value << YAML::Flow << YAML::BeginSeq << DegFromRad(a.azimuth_rad)
        << DegFromRad(a.pitch_rad) << DegFromRad(a.roll_rad) << YAML::EndSeq;
    out << YAML::Key << "translation_mm" << YAML::Value << YAML::Flow << YAML::BeginSeq << t(0) << t(1) << t(2) << YAML::EndSeq;
    out << YAML::Key << "outline_px" << YAML::Value << YAML::BeginSeq;
    for (const Eigen::Vector2d& q : v.outline_px) out << YAML::Flow << YAML::BeginSeq << q(0) << q(1) << YAML::EndSeq;
    out << YAML::EndSeq << YAML::EndMap;
  }
  out << YAML::EndSeq << YAML::EndMap;
  return std::string(out.c_str()) + "\n";
}

std::string NextViewSvg(const NextViewReport& r) {
  internal::SvgFigure figure = internal::ImageFigure(r.camera.width_px, r.camera.height_px,
                                                     "next view: where the target should appear (" + ObjectiveText(r) + ")");
  if (!r.background_image.empty()) {
    figure.Image(r.background_image, -0.5, -0.5, r.camera.width_px - 0.5, r.camera.height_px - 0.5, 0.6);
  }
  figure.Axes("x (px)", "y (px)");
  for (const auto& outline : r.view_outlines) figure.Polyline(outline, "#bbbbbb", 1);
  for (size_t i = r.ranked.size(); i-- > 0;) {
    const RankedView& v = r.ranked[i];
    if (v.outline_px.empty()) continue;
    figure.Polyline(v.outline_px, i == 0 ? "#d62728" : "#1f77b4", i == 0 ? 3 : 1.5);
    Eigen::Vector2d centre = Eigen::Vector2d::Zero();
    for (const Eigen::Vector2d& q : v.outline_px) centre += q / static_cast<double>(v.outline_px.size());
    figure.Text(centre(0), centre(1), std::to_string(i + 1), "middle", i == 0 ? 16 : 12);
  }
  figure.Legend({{"#d62728", "best next view", "line"}, {"#1f77b4", "the next best", "line"}, {"#bbbbbb", "views so far", "line"}});
  return figure.Finish();
}

}  // namespace p4pcal
