// Monte Carlo rows (analysis/simulate.h) as CSV, one row per estimator, attitude, quantity and
// error source.
#pragma once

#include <string>
#include <vector>

#include "p4pcal/analysis/simulate.h"

namespace p4pcal {

inline constexpr const char* kSimulationCsvHeader =
    "estimator,n_points,azimuth_deg,pitch_deg,roll_deg,quantity,source,noise_model,trials,"
    "predicted,mc_mean,mc_std,mc_max_abs,unit";
std::string SimulationCsv(const std::vector<SimulationRow>& rows, NoiseModel model);

}  // namespace p4pcal
