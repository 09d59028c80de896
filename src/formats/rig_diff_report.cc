// SPDX-License-Identifier: Apache-2.0
#include "p4pcal/formats/rig_diff_report.h"

#include <sstream>
#include <string>
#include <utility>
#include <vector>

#include "p4pcal/base/io.h"
#include "p4pcal/formats/projection_diff_report.h"
#include "p4pcal/formats/table.h"
#include "formats/svg_plot.h"

namespace p4pcal {

std::string RigProjectionDiffCsv(const std::vector<std::pair<std::string, ProjectionDiff>>& cameras) {
  // The names need no quoting: CheckRigCameraName allows letters, digits, _ and - only.
  std::string out = std::string("camera,") + kProjectionDiffCsvHeader + "\n";
  for (const auto& [name, diff] : cameras) {
    std::istringstream rows(ProjectionDiffCsv(diff));
    std::string line;
    std::getline(rows, line);  // its header
    while (std::getline(rows, line)) out += name + "," + line + "\n";
  }
  return out;
}

std::string RigPoseDiffCsv(const RigPoseDiff& diff, double significance) {
  Table table;
  table.columns = ColumnsOfHeader(kRigPoseDiffCsvHeader);
  for (const CameraPoseChange& c : diff.cameras) {
    std::vector<Cell> row = {c.camera};
    for (int i = 0; i < 6; ++i) row.push_back(Number{i < 3 ? c.change(i) * 180 / M_PI : c.change(i), 8});
    // A camera judged by its centre alone (CameraPoseChange::judged_parameters 3) has empty pose z cells.
    for (int i = 0; i < 6; ++i) row.push_back(c.judged_parameters == 6 ? Cell{Number{c.z(i), 4}} : Cell{});
    row.push_back(Number{c.mahalanobis, 4});
    row.push_back(Number{c.p_value, 3});
    row.push_back(c.p_value < significance);
    for (int i = 0; i < 3; ++i) row.push_back(Number{c.centre_change_mm(i), 8});
    for (int i = 0; i < 3; ++i) row.push_back(Number{c.centre_z(i), 4});
    row.push_back(static_cast<long long>(c.judged_parameters));
    table.rows.push_back(row);
  }
  return CsvText(table);
}

std::string RigProjectionDiffSvg(const std::vector<std::pair<std::string, ProjectionDiff>>& cameras,
                                 const std::vector<std::pair<int, int>>& sizes_px, const std::string& a_name,
                                 const std::string& b_name) {
  std::vector<std::string> panels;
  for (size_t c = 0; c < cameras.size(); ++c) {
    const std::string& name = cameras[c].first;
    panels.push_back(ProjectionDiffSvg(cameras[c].second, sizes_px[c].first, sizes_px[c].second, a_name + ":" + name,
                                       b_name + ":" + name));
  }
  return internal::ComposePanels(panels, static_cast<int>(panels.size()));
}

}  // namespace p4pcal
