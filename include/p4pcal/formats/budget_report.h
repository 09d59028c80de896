// SPDX-License-Identifier: Apache-2.0
// Budgets as CSV, YAML and a readable table shaped like the seed's Table 3.
#pragma once

#include <string>
#include <vector>

#include "p4pcal/analysis/budget.h"
#include "p4pcal/formats/table.h"

namespace p4pcal {

// The exact CSV header of `p4pcal budget --csv`.
inline constexpr const char* kBudgetCsvHeader =
    "estimator,n_points,azimuth_deg,pitch_deg,roll_deg,quantity,source,first_order,"
    "worst_case,unit";

// One row per (budget, quantity, source); angles in degrees, translations in mm.
std::string BudgetCsv(const std::vector<Budget>& budgets);
Table BudgetCells(const std::vector<Budget>& budgets);  // the same as cells (table.h)
std::vector<TableColumn> BudgetColumns();                 // its columns, each with its help
std::string BudgetYaml(const std::vector<Budget>& budgets);
// For each estimator and quantity, sources down and attitudes across (the seed's Table 3).
std::string BudgetTable(const std::vector<Budget>& budgets);

}  // namespace p4pcal
