// SPDX-License-Identifier: Apache-2.0
// A rig's point budget (analysis/rig_budget.h) as CSV and as a readable table, and its Monte Carlo
// check as a table.
#pragma once

#include <string>
#include <vector>

#include "p4pcal/analysis/rig_budget.h"

namespace p4pcal {

// One row per working point: point (1, 2, ...), x_mm, y_mm, z_mm (the reference camera's frame),
// n_cameras, then per source sigma_x_mm, sigma_y_mm, sigma_z_mm of the total, the image noise (at
// measurement), the intrinsics' calibration and the poses' calibration.
std::string RigBudgetCsv(const std::vector<RigPointBudget>& budget);
// The same, one line per point and source, with the image noise it assumed.
std::string RigBudgetTable(const std::vector<RigPointBudget>& budget, double image_noise_px);
// Per working point the predicted total sigma against the Monte Carlo RMS, axis by axis.
std::string RigSimulationTable(const std::vector<RigPointSimulation>& rows);

}  // namespace p4pcal
