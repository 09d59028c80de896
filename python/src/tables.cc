// SPDX-License-Identifier: Apache-2.0
#include "tables.h"

#include <charconv>
#include <limits>

#include "p4pcal/base/io.h"

namespace p4pcal::python {
using namespace pybind11::literals;
namespace {

struct ToPython {
  py::object operator()(std::monostate) const { return py::none(); }
  // The number the CSV holds: rounded to its digits (a nominal angle's 5, not 4.999999999999999).
  py::object operator()(const Number& n) const {
    if (n.digits >= 17) return py::float_(n.value);
    const std::string text = FormatNumber(n.value, n.digits);
    double rounded = n.value;
    std::from_chars(text.data(), text.data() + text.size(), rounded);
    return py::float_(rounded);
  }
  py::object operator()(long long i) const { return py::int_(i); }
  py::object operator()(bool b) const { return py::bool_(b); }
  py::object operator()(const std::string& s) const { return py::str(s); }
};

}  // namespace

py::object CellObject(const Cell& cell) { return std::visit(ToPython{}, cell); }

double CellNumber(const Cell& cell) {
  return std::holds_alternative<Number>(cell) ? std::get<Number>(cell).value : std::numeric_limits<double>::quiet_NaN();
}

py::dict RowDict(const std::vector<std::string>& columns, const std::vector<Cell>& cells) {
  py::dict d;
  for (size_t i = 0; i < columns.size() && i < cells.size(); ++i) d[py::str(columns[i])] = CellObject(cells[i]);
  return d;
}

std::string RowRepr(const char* name, const std::vector<std::string>& columns, const std::vector<Cell>& cells) {
  std::string text = std::string("<p4pcal.") + name;
  for (size_t i = 0; i < columns.size() && i < cells.size(); ++i) {
    if (std::holds_alternative<std::monostate>(cells[i])) continue;
    const std::string value = std::holds_alternative<Number>(cells[i])
                                  ? FormatNumber(std::get<Number>(cells[i]).value, 7)
                                  : std::string(py::repr(CellObject(cells[i])));
    text += " " + columns[i] + "=" + value;
  }
  return text + ">";
}

py::dict Columns(const py::sequence& rows) {
  const py::module_ numpy = py::module_::import("numpy");
  py::dict out;
  if (py::len(rows) == 0) return out;
  std::vector<py::dict> dicts;
  for (const py::handle& r : rows) dicts.push_back(r.attr("to_dict")());
  for (const auto& item : dicts.front()) {
    const py::object key = py::reinterpret_borrow<py::object>(item.first);
    py::list values;
    bool numbers = true, integers = true, booleans = true, any_none = false;
    for (const py::dict& d : dicts) {
      const py::object v = d.contains(key) ? py::object(d[key]) : py::none();
      values.append(v);
      if (v.is_none()) {
        any_none = true;
        continue;
      }
      const bool is_bool = py::isinstance<py::bool_>(v);
      booleans = booleans && is_bool;
      integers = integers && !is_bool && py::isinstance<py::int_>(v);
      numbers = numbers && !is_bool && (py::isinstance<py::int_>(v) || py::isinstance<py::float_>(v));
    }
    if (numbers && integers && !any_none) {
      out[key] = numpy.attr("array")(values, "dtype"_a = "int64");
    } else if (numbers) {
      py::list floats;
      for (const py::handle& v : values) {
        floats.append(v.is_none() ? py::float_(std::numeric_limits<double>::quiet_NaN()) : py::float_(py::reinterpret_borrow<py::object>(v)));
      }
      out[key] = numpy.attr("array")(floats, "dtype"_a = "float64");
    } else if (booleans && !any_none) {
      out[key] = numpy.attr("array")(values, "dtype"_a = "bool");
    } else {
      out[key] = numpy.attr("array")(values, "dtype"_a = "object");
    }
  }
  return out;
}

}  // namespace p4pcal::python
