// SPDX-License-Identifier: Apache-2.0
// A table of typed cells: what a report's CSV holds before it is text. The CLI writes it as CSV
// (CsvText); Python hands the same cells over as numbers, booleans and strings, so that the two
// cannot disagree on a column (formats/*_report.h build the tables).
#pragma once

#include <string>
#include <variant>
#include <vector>

namespace p4pcal {

// A number written to at most `digits` significant digits (io.h FormatNumber).
struct Number {
  double value = 0;
  int digits = 17;
};
// Empty, a number, an integer, a boolean (true/false in CSV) or text (quoted when it must be).
using Cell = std::variant<std::monostate, Number, long long, bool, std::string>;

struct Table {
  std::vector<std::string> columns;
  std::vector<std::vector<Cell>> rows;  // each as long as `columns`
};

// The names of a CSV header line ("a,b,c").
std::vector<std::string> ColumnsOfHeader(const std::string& header);

// A column with what it holds, in its unit: Python's row properties and their docstrings are
// made from these (a report's *Columns()), the names from the report's CSV header.
struct TableColumn {
  std::string name;
  std::string help;
};
// The names of `header` with `help` in the same order; a count that differs is a contract
// violation (a column added to the header without its help).
std::vector<TableColumn> DocumentedColumns(const std::string& header, const std::vector<const char*>& help);
// The header line, then one line per row (RFC 4180).
std::string CsvText(const Table& table);

}  // namespace p4pcal
