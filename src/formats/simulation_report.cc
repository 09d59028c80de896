// SPDX-License-Identifier: Apache-2.0
#include "p4pcal/formats/simulation_report.h"

#include <cmath>
#include <sstream>
#include <string>
#include <vector>

#include "p4pcal/base/io.h"
#include "formats/row_key.h"

namespace p4pcal {

std::vector<TableColumn> SimulationColumns() {
  std::vector<const char*> help = internal::AttitudeRowKeyHelp();
  help.insert(help.end(), {"gaussian, uniform or random_sign", "the Monte Carlo trials",
                           "the first-order budget's prediction, in `unit`", "the Monte Carlo mean error, in `unit`",
                           "its standard deviation, in `unit`", "the largest error seen, in `unit`", "deg or mm",
                           "sqrt(mc_mean^2 + mc_std^2): what `predicted` predicts, in `unit`",
                           "mc_rms / predicted (None where the prediction is rounding)",
                           "the share of the prediction that is a bias (systematic sources), in `unit`"});
  return DocumentedColumns(kSimulationCsvHeader, help);
}

Table SimulationCells(const std::vector<SimulationRow>& rows, NoiseModel model) {
  static const char* kNames[6] = {"azimuth", "pitch", "roll", "tx", "ty", "tz"};
  Table table{ColumnsOfHeader(kSimulationCsvHeader), {}};
  for (const SimulationRow& r : rows) {
    const Vector6d rms = r.McRms();
    for (int q = 0; q < 6; ++q) {
      const double f = q < 3 ? DegFromRad(1.0) : 1.0;
      const double ratio = r.mc_rms_over_predicted(q);
      table.rows.push_back({std::string(EstimatorName(r.estimator)), static_cast<long long>(r.n_points),
                            Number{DegFromRad(r.attitude.azimuth_rad), 12}, Number{DegFromRad(r.attitude.pitch_rad), 12},
                            Number{DegFromRad(r.attitude.roll_rad), 12}, std::string(kNames[q]),
                            std::string(BudgetSourceName(r.source)), std::string(NoiseModelName(model)),
                            static_cast<long long>(r.trials), Number{f * r.predicted(q)}, Number{f * r.mean(q)},
                            Number{f * r.std_dev(q)}, Number{f * r.max_abs(q)}, std::string(q < 3 ? "deg" : "mm"),
                            Number{f * rms(q)}, std::isfinite(ratio) ? Cell(Number{ratio}) : Cell(),
                            Number{f * r.predicted_bias(q)}});
    }
  }
  return table;
}

std::string SimulationCsv(const std::vector<SimulationRow>& rows, NoiseModel model) {
  return CsvText(SimulationCells(rows, model));
}

}  // namespace p4pcal
