// SPDX-License-Identifier: Apache-2.0
// Private to the Python module: an options struct bound from its field table
// (p4pcal/base/option_fields.h), as the CLI's flags are. A class whose properties are the table's
// fields (keyword = field name, with its unit), and the keywords of a call applied onto an
// options value by name: the same names, help and range checks (Validate()) as the CLI's.
#pragma once

#include <algorithm>
#include <limits>
#include <string>
#include <utility>
#include <vector>

#include "binding.h"
#include "p4pcal/base/option_fields.h"

namespace p4pcal::python {

// The fields' names, comma-separated.
template <typename O>
std::string FieldNames(const std::vector<OptionField<O>>& fields) {
  std::string names;
  for (const OptionField<O>& f : fields) names += (names.empty() ? "" : ", ") + std::string(f.name);
  return names;
}

// An int field's value: an int or what indexes as one (numpy's integers), as a double (a Python int
// of any size, without overflow); else a TypeError naming the field, its meaning and what was given.
template <typename O>
double WholeNumber(const OptionField<O>& f, const py::handle& value) {
  if (value.is_none() || py::isinstance<py::bool_>(value) || !py::hasattr(value, "__index__")) {
    const std::string type = py::str(py::type::handle_of(value).attr("__name__"));
    throw py::type_error(std::string(f.name) + ": expected " + f.meaning + ", got " +
                         (value.is_none() ? std::string("None") : type + " " + std::string(py::repr(value))));
  }
  return py::reinterpret_steal<py::object>(PyNumber_Index(value.ptr())).cast<double>();
}

// Sets field `f` of *o from a Python value: a bool for a bool (not 1 or 0), an int for an int, a
// real number for a number (None for 0 when the field has a zero word: "estimated"), and for a
// text field a str, or for a list field a sequence of str too (joined by commas, as the CLI takes it).
template <typename O>
void SetField(const OptionField<O>& f, const py::handle& value, O* o) {
  const std::string type = py::str(py::type::handle_of(value).attr("__name__"));
  auto refuse = [&](const char* expected) {
    throw py::type_error(std::string(f.name) + ": expected " + expected + ", got " + type);
  };
  switch (f.kind) {
    case FieldKind::kBool:
      if (!py::isinstance<py::bool_>(value)) refuse("True or False");
      o->*f.boolean = value.cast<bool>();
      return;
    case FieldKind::kInt: {
      // An int or what indexes as one (numpy's integers). Through a double, clamped to int's range: a
      // value beyond it stays beyond the field's range, which Validate() then names (a Python int of
      // any size, without overflow).
      const double v = WholeNumber(f, value);
      o->*f.integer = static_cast<int>(std::clamp(v, static_cast<double>(std::numeric_limits<int>::min()),
                                                  static_cast<double>(std::numeric_limits<int>::max())));
      return;
    }
    case FieldKind::kSeed: {
      const double v = WholeNumber(f, value);
      if (!(v >= 0 && v <= static_cast<double>(kMaxSeed))) {
        throw py::value_error(FieldError(f.name, f.meaning, py::str(value)).message());
      }
      o->*f.seed = py::reinterpret_steal<py::object>(PyNumber_Index(value.ptr())).cast<uint64_t>();
      return;
    }
    case FieldKind::kDouble:
      if (value.is_none() && *f.zero_word) {
        o->*f.number = 0.0;
        return;
      }
      if (py::isinstance<py::bool_>(value) || !(py::isinstance<py::float_>(value) || py::isinstance<py::int_>(value))) {
        refuse(*f.zero_word ? (std::string(f.meaning) + " (None: " + f.zero_means + ")").c_str() : f.meaning);
      }
      o->*f.number = value.cast<double>();
      return;
    case FieldKind::kText: {
      std::string text;
      if (py::isinstance<py::str>(value)) {
        text = StringArg(value, f.name);
      } else if (f.list && py::isinstance<py::sequence>(value)) {
        for (const py::handle& item : value) text += (text.empty() ? "" : ",") + StringArg(item, f.name);
      } else {
        refuse(f.list ? "a str or a sequence of str" : "a str");
      }
      Check(f.parse(text, o));
      return;
    }
  }
}

// The field's value as Python holds it (text fields as their text).
template <typename O>
py::object GetField(const OptionField<O>& f, const O& o) {
  switch (f.kind) {
    case FieldKind::kBool: return py::bool_(o.*f.boolean);
    case FieldKind::kInt: return py::int_(o.*f.integer);
    case FieldKind::kDouble: return py::float_(o.*f.number);
    case FieldKind::kText: return py::str(f.format(o));
    case FieldKind::kSeed: return py::int_(o.*f.seed);
  }
  return py::none();
}

// The Python types of a field as it reads and as it is set (SetField): None for 0 with a zero word,
// a sequence of str for a list.
template <typename O>
std::pair<const char*, const char*> FieldTypes(const OptionField<O>& f) {
  switch (f.kind) {
    case FieldKind::kBool: return {"bool", "bool"};
    case FieldKind::kInt: return {"int", "int"};
    case FieldKind::kDouble: return {"float", *f.zero_word ? "Optional[float]" : "float"};
    case FieldKind::kText: return {"str", f.list ? "Union[str, Sequence[str]]" : "str"};
    case FieldKind::kSeed: return {"int", "int"};
  }
  return {"Any", "Any"};
}

// Applies `keywords` onto *o by field name (a former name with a DeprecationWarning); a keyword
// that names no field is a TypeError naming the function and the fields (and `also`, the names
// another table of the same call takes). Then Validate().
template <typename O>
void ApplyKeywords(const std::vector<OptionField<O>>& fields, const py::dict& keywords, const char* function, O* o,
                   const std::string& also = "") {
  for (const auto& [key, value] : keywords) {
    const std::string name = py::str(key);
    const OptionField<O>* f = FindField(fields, name, true);
    if (f == nullptr) {
      std::string names = FieldNames(fields);
      if (!also.empty()) names += ", " + also;
      throw py::type_error(std::string(function) + "() got an unexpected keyword argument '" + name + "' (its options: " +
                           names + ")");
    }
    if (name != f->name) {
      PyErr_WarnEx(PyExc_DeprecationWarning, (name + " is now " + f->name).c_str(), 1);
    }
    SetField(*f, value, o);
  }
  Check(o->Validate());
}

// An options argument: an instance of the bound class `type` (p4pcal.TYPE), or None for the defaults.
template <typename O>
O OptionsArg(const py::object& value, const char* name, const char* type) {
  if (value.is_none()) return O{};
  if (!py::isinstance<O>(value)) throw py::type_error(std::string(name) + ": expected a p4pcal." + type + " or None");
  return value.cast<O>();
}

// An options value as a pickle holds it: {field name: value} (exact: floats as floats), and back.
template <typename O>
py::dict FieldsState(const std::vector<OptionField<O>>& fields, const O& o) {
  py::dict d;
  for (const OptionField<O>& f : fields) d[f.name] = GetField(f, o);
  return d;
}

template <typename O>
O FieldsFromState(const std::vector<OptionField<O>>& fields, const py::handle& state, const char* what) {
  if (!py::isinstance<py::dict>(state)) throw py::type_error(std::string(what) + ": a pickle holds a dict of fields");
  O o;
  ApplyKeywords(fields, py::reinterpret_borrow<py::dict>(state), what, &o);
  return o;
}

// The options class: a constructor taking the fields as keywords, one property per field
// (its help as the docstring), __repr__ and to_dict.
template <typename O>
py::class_<O> BindOptions(py::module_& m, const char* name, const std::vector<OptionField<O>>& fields, const char* doc) {
  py::class_<O> cls(m, name, doc);
  cls.def(py::init([&fields, name](const py::kwargs& keywords) {
            O o;
            ApplyKeywords(fields, keywords, name, &o);
            return o;
          }),
          "Every field as a keyword (default: the struct's own).");
  for (const OptionField<O>& f : fields) {
    cls.def_property(
        f.name, [&f](const O& o) { return GetField(f, o); },
        [&f](O& o, const py::handle& value) {
          O changed = o;
          SetField(f, value, &changed);
          Check(changed.Validate());
          o = changed;
        },
        f.help);
  }
  cls.def("to_dict", [&fields](const O& o) { return FieldsState(fields, o); }, "The options as a dict keyed by field name.");
  // For python/stubgen.py, which writes the class's stub from its table: (name, the type a field
  // reads as, the type it takes).
  cls.def_static("_field_types", [&fields]() {
    py::list types;
    for (const OptionField<O>& f : fields) types.append(py::make_tuple(f.name, FieldTypes(f).first, FieldTypes(f).second));
    return types;
  });
  cls.def("__repr__", [&fields, name](const O& o) {
    std::string text = std::string("<p4pcal.") + name;
    const O defaults;
    for (const OptionField<O>& f : fields) {
      const std::string value = FieldText(f, o);
      if (value != FieldText(f, defaults)) text += " " + std::string(f.name) + "=" + value;
    }
    return text + ">";
  });
  return cls;
}

}  // namespace p4pcal::python
