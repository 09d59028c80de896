// SPDX-License-Identifier: Apache-2.0
#include "p4pcal/formats/triangulation_report.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <functional>
#include <utility>
#include <sstream>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "p4pcal/base/io.h"
#include "p4pcal/formats/table.h"
#include "formats/opencv_storage.h"
#include "formats/svg_plot.h"

namespace p4pcal {
namespace {

using internal::MatOf;

// The fields of one CSV line (RFC 4180 quotes).
std::vector<std::string> Fields(const std::string& line) {
  std::vector<std::string> out(1);
  bool quoted = false;
  for (size_t i = 0; i < line.size(); ++i) {
    const char c = line[i];
    if (quoted && c == '"' && i + 1 < line.size() && line[i + 1] == '"') {
      out.back() += '"';
      ++i;
    } else if (c == '"') {
      quoted = !quoted;
    } else if (c == ',' && !quoted) {
      out.emplace_back();
    } else if (c != '\r') {
      out.back() += c;
    }
  }
  return out;
}

}  // namespace

StatusOr<std::vector<RigObservation>> ParseRigObservationsCsv(const std::string& text, const std::string& source) {
  std::istringstream in(text);
  std::string line;
  int number = 0, column[4] = {-1, -1, -1, -1};
  const char* names[4] = {"point", "camera", "x_px", "y_px"};
  std::vector<RigObservation> out;
  while (std::getline(in, line)) {
    ++number;
    if (line.find_first_not_of(" \t\r") == std::string::npos) continue;
    const std::vector<std::string> fields = Fields(line);
    if (column[0] < 0 && column[1] < 0) {
      for (size_t f = 0; f < fields.size(); ++f) {
        for (int k = 0; k < 4; ++k) {
          if (fields[f] == names[k]) column[k] = static_cast<int>(f);
        }
      }
      for (int k = 0; k < 4; ++k) {
        if (column[k] < 0) return Status::Error(source + ": line " + std::to_string(number) + ": no column " + names[k] + " in the header");
      }
      continue;
    }
    RigObservation o;
    for (int k = 0; k < 4; ++k) {
      if (column[k] >= static_cast<int>(fields.size())) return Status::Error(source + ": line " + std::to_string(number) + ": too few fields");
    }
    o.point = fields[column[0]];
    o.camera = fields[column[1]];
    for (int k = 2; k < 4; ++k) {
      const std::string& f = fields[column[k]];
      char* end = nullptr;
      const double v = std::strtod(f.c_str(), &end);
      if (f.empty() || *end != '\0' || !std::isfinite(v)) {
        return Status::Error(source + ": line " + std::to_string(number) + ": " + names[k] + " '" + f + "' is not a number");
      }
      o.pixel_px(k - 2) = v;
    }
    if (o.point.empty() || o.camera.empty()) return Status::Error(source + ": line " + std::to_string(number) + ": an empty point or camera");
    out.push_back(o);
  }
  if (column[0] < 0) return Status::Error(source + ": empty (expected a header point,camera,x_px,y_px)");
  return out;
}

StatusOr<std::vector<RigObservation>> LoadRigObservationsCsv(const std::string& path) {
  StatusOr<std::string> text = ReadFile(path);
  if (!text.ok()) return text.status();
  return ParseRigObservationsCsv(*text, path);
}

std::string TriangulationCsv(const Triangulation& t) {
  Table table;
  table.columns = {"point", "x_mm", "y_mm", "z_mm", "sigma_x_mm", "sigma_y_mm", "sigma_z_mm", "sigma_x_calibration_mm",
                   "sigma_y_calibration_mm", "sigma_z_calibration_mm", "sigma_x_observation_mm", "sigma_y_observation_mm",
                   "sigma_z_observation_mm", "n_cameras", "rms_px"};
  for (const TriangulatedPoint& p : t.points) {
    std::vector<Cell> row = {p.name};
    for (int i = 0; i < 3; ++i) row.push_back(Number{p.position_mm(i), 10});
    for (const Eigen::Matrix3d& c : {p.Covariance(), p.calibration_covariance, p.observation_covariance}) {
      for (int i = 0; i < 3; ++i) row.push_back(Number{std::sqrt(std::max(0.0, c(i, i))), 6});
    }
    row.push_back(static_cast<long long>(p.n_cameras));
    row.push_back(Number{p.rms_px, 6});
    table.rows.push_back(row);
  }
  return CsvText(table);
}

std::string TriangulationYaml(const Triangulation& t, const std::vector<MeasuredLength>& lengths,
                              const std::vector<AxisPrecision>& axis) {
  cv::FileStorage fs(".yaml", cv::FileStorage::WRITE | cv::FileStorage::MEMORY | cv::FileStorage::FORMAT_YAML);
  fs << "frame" << "the reference camera's (x right, y down, z forward; mm)";
  fs << "observation_sigma_px" << t.observation_sigma_px << "points" << "[";
  for (const TriangulatedPoint& p : t.points) {
    fs << "{" << "name" << p.name << "position_mm" << MatOf(p.position_mm.transpose()) << "covariance" << MatOf(p.Covariance())
       << "calibration_covariance" << MatOf(p.calibration_covariance) << "observation_covariance"
       << MatOf(p.observation_covariance) << "n_cameras" << p.n_cameras << "rms_px" << p.rms_px << "}";
  }
  fs << "]";
  const int n = static_cast<int>(t.points.size());
  Eigen::MatrixXd cross(3 * n, 3 * n);
  for (int a = 0; a < n; ++a) {
    for (int b = 0; b < n; ++b) cross.block<3, 3>(3 * a, 3 * b) = t.CalibrationCrossCovariance(a, b);
  }
  fs << "calibration_cross_covariance" << MatOf(cross);
  fs << "point_coverage_factor_95" << kPointCoverageFactor95 << "lengths" << "[";
  for (const MeasuredLength& l : lengths) {
    fs << "{" << "a" << l.a << "b" << l.b << "length_mm" << l.length_mm << "sigma_mm" << l.Sigma() << "sigma_calibration_mm"
       << l.calibration_sigma_mm << "sigma_observation_mm" << l.observation_sigma_mm << "k" << kLengthCoverageFactor
       << "expanded_uncertainty_mm" << kLengthCoverageFactor * l.Sigma() << "}";
  }
  fs << "]" << "axis" << "[";
  for (const AxisPrecision& a : axis) {
    fs << "{" << "range_mm" << a.range_mm << "n_cameras" << a.n_cameras << "sigma_calibration_mm"
       << MatOf(a.calibration_sigma_mm.transpose()) << "sigma_observation_mm" << MatOf(a.observation_sigma_mm.transpose())
       << "observations_until_calibration_dominates" << a.observations_until_calibration_dominates << "nearly_parallel"
       << static_cast<int>(a.nearly_parallel) << "}";
  }
  fs << "]";
  return fs.releaseAndGetString();
}

std::string DepthPrecisionSvg(const std::vector<AxisPrecision>& curve, const std::vector<AxisPrecision>& marked) {
  auto total = [](const AxisPrecision& a) { return std::hypot(a.calibration_sigma_mm(2), a.observation_sigma_mm(2)); };
  double x_lo = 1e300, x_hi = 0, y_lo = 1e300, y_hi = 0;
  for (const std::vector<AxisPrecision>* set : {&curve, &marked}) {
    for (const AxisPrecision& a : *set) {
      x_lo = std::min(x_lo, a.range_mm), x_hi = std::max(x_hi, a.range_mm);
      for (double y : {total(a), a.calibration_sigma_mm(2), a.observation_sigma_mm(2)}) {
        if (y > 0) y_lo = std::min(y_lo, y), y_hi = std::max(y_hi, y);
      }
    }
  }
  if (!(x_hi > 0) || !(y_hi > 0)) return "";
  const double lx0 = std::log10(x_lo) - 0.05, lx1 = std::log10(x_hi) + 0.05;
  const double ly0 = std::log10(y_lo) - 0.15, ly1 = std::max(std::log10(y_hi), std::log10(x_hi / 10)) + 0.15;
  internal::SvgFigure figure(560, 380, "sigma_z of a point on the reference camera's axis against its range");
  figure.SetRange(lx0, lx1, ly0, ly1, false);
  figure.Axes(internal::LogTicks(lx0, lx1), internal::LogTicks(ly0, ly1), "range (mm, log scale)", "sigma_z (mm, log scale)");
  const std::array<std::pair<const char*, std::function<double(const AxisPrecision&)>>, 3> series = {{
      {"#000000", total},
      {"#1f77b4", [](const AxisPrecision& a) { return a.calibration_sigma_mm(2); }},
      {"#d62728", [](const AxisPrecision& a) { return a.observation_sigma_mm(2); }}}};
  for (const auto& [colour, sigma] : series) {
    std::vector<Eigen::Vector2d> line;
    for (const AxisPrecision& a : curve) {
      if (sigma(a) > 0) line.emplace_back(std::log10(a.range_mm), std::log10(sigma(a)));
    }
    figure.Polyline(line, colour);
    for (const AxisPrecision& a : marked) {
      if (sigma(a) > 0) figure.Dot(std::log10(a.range_mm), std::log10(sigma(a)), 3, colour);
    }
  }
  // sigma_z = range / 10: a straight line of slope 1 on log-log axes, within the plot area.
  const double a = std::max(lx0, ly0 + 1), b = std::min(lx1, ly1 + 1);
  if (a < b) figure.Line(a, a - 1, b, b - 1, "#999999");
  figure.Legend({{"#000000", "total", "line"},
                 {"#1f77b4", "calibration (does not average out)", "line"},
                 {"#d62728", "observation (one measurement)", "line"},
                 {"#999999", "range / 10: rays nearly parallel above", "line"}});
  return figure.Finish();
}

}  // namespace p4pcal
