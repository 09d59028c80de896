// SPDX-License-Identifier: Apache-2.0
#include "p4pcal/formats/rig_budget_report.h"

#include <string>
#include <utility>
#include <vector>

#include "p4pcal/base/io.h"
#include "p4pcal/formats/table.h"

namespace p4pcal {
namespace {

// The sources in the CSV's and the table's order: the CSV's name (its columns' infix), the table's
// label, the covariance.
struct Source {
  const char* name;
  const char* label;
  Eigen::Matrix3d covariance;
};
std::vector<Source> Sources(const RigPointBudget& b) {
  return {{"", "total", b.Total()},
          {"_image_noise", "image noise (one measurement)", b.image_noise},
          {"_intrinsics", "intrinsics (calibration)", b.intrinsics},
          {"_extrinsics", "poses (calibration)", b.extrinsics}};
}

std::string Triple(const Eigen::Vector3d& v, int digits) {
  return FormatNumber(v(0), digits) + ", " + FormatNumber(v(1), digits) + ", " + FormatNumber(v(2), digits);
}

}  // namespace

std::string RigBudgetCsv(const std::vector<RigPointBudget>& budget) {
  Table table;
  table.columns = {"point", "x_mm", "y_mm", "z_mm", "n_cameras"};
  for (const Source& source : Sources(RigPointBudget{})) {
    for (const char* axis : {"x", "y", "z"}) table.columns.push_back(std::string("sigma_") + axis + source.name + "_mm");
  }
  for (size_t i = 0; i < budget.size(); ++i) {
    const RigPointBudget& b = budget[i];
    std::vector<Cell> row = {static_cast<long long>(i + 1)};
    for (int k = 0; k < 3; ++k) row.push_back(Number{b.point_mm(k), 10});
    row.push_back(static_cast<long long>(b.n_cameras));
    for (const Source& source : Sources(b)) {
      const Eigen::Vector3d sigma = b.Sigma(source.covariance);
      for (int k = 0; k < 3; ++k) row.push_back(Number{sigma(k), 6});
    }
    table.rows.push_back(row);
  }
  return CsvText(table);
}

std::string RigBudgetTable(const std::vector<RigPointBudget>& budget, double image_noise_px) {
  std::string out = "rig point budget: 1-sigma of a triangulated point (mm, the reference camera's frame; image noise " +
                    FormatNumber(image_noise_px, 4) + " px per observation)\n";
  for (size_t i = 0; i < budget.size(); ++i) {
    const RigPointBudget& b = budget[i];
    out += "point " + std::to_string(i + 1) + " at (" + Triple(b.point_mm, 6) + ") mm, " + std::to_string(b.n_cameras) +
           " cameras: sigma x, y, z\n";
    for (const Source& source : Sources(b)) {
      std::string label = source.label;
      label.resize(32, ' ');
      out += "  " + label + Triple(b.Sigma(source.covariance), 4) + "\n";
    }
  }
  return out;
}

std::string RigSimulationTable(const std::vector<RigPointSimulation>& rows) {
  std::string out = "rig point budget by Monte Carlo: predicted sigma against the RMS error (mm, x, y, z)\n";
  for (size_t i = 0; i < rows.size(); ++i) {
    const RigPointSimulation& r = rows[i];
    out += "point " + std::to_string(i + 1) + " at (" + Triple(r.point_mm, 6) + ") mm: predicted " + Triple(r.predicted_sigma_mm, 4) +
           "; Monte Carlo " + Triple(r.rms_mm, 4) + " (" + std::to_string(r.trials) + " trials)\n";
  }
  return out;
}

}  // namespace p4pcal
