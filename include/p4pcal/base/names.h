// SPDX-License-Identifier: Apache-2.0
// The names of p4pcal's enums in files and on the command line. Each enum has one table of
// (value, name) pairs; its Name and Parse functions are NameOf and ParseName over that table,
// so a name is written once and an unknown name's error lists every known one:
//   unknown estimator 'magic' (known: paper, closed_form, refined)
#pragma once

#include <cstddef>
#include <string>
#include <vector>

#include "p4pcal/base/error.h"

namespace p4pcal {

template <typename Enum>
struct NamedValue {
  Enum value;
  const char* name;
};

// The name of `value` in `table`; "?" for a value outside it (a cast integer).
template <typename Enum, std::size_t N>
const char* NameOf(const NamedValue<Enum> (&table)[N], Enum value) {
  for (const NamedValue<Enum>& entry : table) {
    if (entry.value == value) return entry.name;
  }
  return "?";
}

// Every name of `table`, in its order (a flag's choices).
template <typename Enum, std::size_t N>
std::vector<std::string> NamesOf(const NamedValue<Enum> (&table)[N]) {
  std::vector<std::string> names;
  for (const NamedValue<Enum>& entry : table) names.push_back(entry.name);
  return names;
}

// The value named `name` in `table`; otherwise "unknown <what> '<name>' (known: a, b, c)".
template <typename Enum, std::size_t N>
StatusOr<Enum> ParseName(const NamedValue<Enum> (&table)[N], const std::string& name, const char* what) {
  std::string known;
  for (const NamedValue<Enum>& entry : table) {
    if (name == entry.name) return entry.value;
    known += (known.empty() ? "" : ", ") + std::string(entry.name);
  }
  return Status::Error("unknown " + std::string(what) + " '" + name + "' (known: " + known + ")");
}

}  // namespace p4pcal
