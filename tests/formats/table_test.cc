// SPDX-License-Identifier: Apache-2.0
// The typed cells of the reports (formats/table.h): what Python hands over as numbers instead of
// CSV text, and the reports' columns with the help Python's row properties carry.
#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "p4pcal/base/error.h"
#include "p4pcal/formats/budget_report.h"
#include "p4pcal/formats/calibration_report.h"
#include "p4pcal/formats/simulation_report.h"
#include "p4pcal/formats/table.h"

namespace p4pcal {
namespace {

TEST(Table, CellsAreWrittenAsTheCsvHasThem) {
  const Table table{ColumnsOfHeader("a,b,c,d,e"),
                    {{std::string("x,y"), Number{0.1}, 42LL, true, Cell()}, {std::string("plain"), Number{4.999999999999999, 12}, -1LL, false, Number{1e300}}}};
  EXPECT_EQ(table.columns.size(), 5u);
  EXPECT_EQ(CsvText(table), "a,b,c,d,e\n\"x,y\",0.1,42,true,\nplain,5,-1,false,1e+300\n");
}

// Every column of the three reports Python binds as row classes has its help, in header order:
// the names are the CSV header's own (a column added to a header without its help stops the
// module's import, a contract violation, rather than binding a property without a docstring).
TEST(Table, ReportColumnsAreTheHeadersWithTheirHelp) {
  const struct {
    std::vector<TableColumn> columns;
    const char* header;
  } reports[] = {{CalibrationViewColumns(), kCalibrationCsvHeader},
                 {BudgetColumns(), kBudgetCsvHeader},
                 {SimulationColumns(), kSimulationCsvHeader}};
  for (const auto& r : reports) {
    const std::vector<std::string> names = ColumnsOfHeader(r.header);
    ASSERT_EQ(r.columns.size(), names.size()) << r.header;
    for (size_t i = 0; i < names.size(); ++i) {
      EXPECT_EQ(r.columns[i].name, names[i]);
      EXPECT_FALSE(r.columns[i].help.empty()) << names[i];
    }
  }
}

TEST(TableDeathTest, AColumnWithoutItsHelpIsAContractViolation) {
  EXPECT_DEATH(DocumentedColumns("a,b", {"only a's"}), "column help does not match its header");
}

}  // namespace
}  // namespace p4pcal
