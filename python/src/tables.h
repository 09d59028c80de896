// SPDX-License-Identifier: Apache-2.0
// Private to the Python module: a library table (formats/table.h) as a list of bound rows, each a
// class whose read-only properties are the table's columns (the CSV's names, so that a row's
// to_dict() is the CSV's row), or as a dict of numpy columns that pandas.DataFrame takes.
#pragma once

#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "binding.h"

namespace p4pcal::python {

// One row; `Kind` tells the bound classes apart (struct BudgetRowKind {} etc.).
template <typename Kind>
struct Row {
  std::shared_ptr<const std::vector<std::string>> columns;
  std::vector<Cell> cells;
};

}  // namespace p4pcal::python

namespace pybind11::detail {  // a row never initialised is refused (binding.h)
template <typename Kind>
class type_caster<p4pcal::python::Row<Kind>> : public p4pcal::python::InitialisedCaster<p4pcal::python::Row<Kind>> {};
}  // namespace pybind11::detail

namespace p4pcal::python {

py::object CellObject(const Cell& cell);  // None, float, int, bool or str
double CellNumber(const Cell& cell);      // a number cell's value; NaN for any other
py::dict RowDict(const std::vector<std::string>& columns, const std::vector<Cell>& cells);
std::string RowRepr(const char* name, const std::vector<std::string>& columns, const std::vector<Cell>& cells);
// dict of numpy columns from rows that have to_dict(): numbers (None: NaN) as float64, integers as
// int64, booleans as bool, anything else as an object array (str and None).
py::dict Columns(const py::sequence& rows);

template <typename Kind>
py::object TableObject(const Table& table, bool as_columns) {
  auto columns = std::make_shared<const std::vector<std::string>>(table.columns);
  py::list rows;
  for (const std::vector<Cell>& cells : table.rows) rows.append(Row<Kind>{columns, cells});
  if (as_columns) return Columns(rows);
  return std::move(rows);
}

// The class `name`: one property per column of the report's table (formats/table.h, its help the
// docstring) in table order, to_dict(), __repr__.
template <typename Kind>
py::class_<Row<Kind>> BindRowClass(py::module_& m, const char* name, const char* doc,
                                   const std::vector<TableColumn>& columns) {
  py::class_<Row<Kind>> cls(m, name, doc);
  for (size_t i = 0; i < columns.size(); ++i) {
    cls.def_property_readonly(
        columns[i].name.c_str(), [i](const Row<Kind>& r) { return CellObject(r.cells.at(i)); }, columns[i].help.c_str());
  }
  cls.def("to_dict", [](const Row<Kind>& r) { return RowDict(*r.columns, r.cells); },
          "The row as a dict keyed by its columns (the CSV's names and values).");
  cls.def("__repr__", [name](const Row<Kind>& r) { return RowRepr(name, *r.columns, r.cells); });
  return cls;
}

}  // namespace p4pcal::python
