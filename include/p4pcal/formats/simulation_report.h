// SPDX-License-Identifier: Apache-2.0
// Monte Carlo rows (analysis/simulate.h) as CSV, one row per estimator, attitude, quantity and
// error source. mc_rms = sqrt(mc_mean^2 + mc_std^2) is what `predicted` predicts;
// predicted_bias is the share of the prediction that is a bias (systematic sources), which
// Monte Carlo shows in mc_mean.
#pragma once

#include <string>
#include <vector>

#include "p4pcal/analysis/simulate.h"
#include "p4pcal/formats/table.h"

namespace p4pcal {

inline constexpr const char* kSimulationCsvHeader =
    "estimator,n_points,azimuth_deg,pitch_deg,roll_deg,quantity,source,noise_model,trials,"
    "predicted,mc_mean,mc_std,mc_max_abs,unit,mc_rms,mc_rms_over_predicted,predicted_bias";
std::string SimulationCsv(const std::vector<SimulationRow>& rows, NoiseModel model);
Table SimulationCells(const std::vector<SimulationRow>& rows, NoiseModel model);  // the same as cells (table.h)
std::vector<TableColumn> SimulationColumns();  // its columns, each with its help

}  // namespace p4pcal
