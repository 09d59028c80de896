// SPDX-License-Identifier: Apache-2.0
#include "p4pcal/formats/table.h"

#include <sstream>

#include "p4pcal/base/error.h"
#include "p4pcal/base/io.h"

namespace p4pcal {

std::vector<std::string> ColumnsOfHeader(const std::string& header) {
  std::vector<std::string> columns(1);
  for (char c : header) {
    if (c == ',') {
      columns.emplace_back();
    } else {
      columns.back() += c;
    }
  }
  return columns;
}

std::vector<TableColumn> DocumentedColumns(const std::string& header, const std::vector<const char*>& help) {
  const std::vector<std::string> names = ColumnsOfHeader(header);
  if (names.size() != help.size()) ContractViolation("a table's column help does not match its header", header);
  std::vector<TableColumn> columns;
  for (size_t i = 0; i < names.size(); ++i) columns.push_back({names[i], help[i]});
  return columns;
}

namespace {

struct CellText {
  std::string operator()(std::monostate) const { return ""; }
  std::string operator()(const Number& n) const { return FormatNumber(n.value, n.digits); }
  std::string operator()(long long i) const { return std::to_string(i); }
  std::string operator()(bool b) const { return b ? "true" : "false"; }
  std::string operator()(const std::string& s) const { return CsvField(s); }
};

}  // namespace

std::string CsvText(const Table& table) {
  std::ostringstream out;
  for (size_t c = 0; c < table.columns.size(); ++c) out << (c ? "," : "") << table.columns[c];
  out << "\n";
  for (const std::vector<Cell>& row : table.rows) {
    for (size_t c = 0; c < row.size(); ++c) out << (c ? "," : "") << std::visit(CellText{}, row[c]);
    out << "\n";
  }
  return out.str();
}

}  // namespace p4pcal
