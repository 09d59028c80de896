// SPDX-License-Identifier: Apache-2.0
// The command-line tests' check of an options table (p4pcal/base/option_fields.h) against a
// command: every field is a flag named FlagOfField(name) with the table's help on its --help line,
// and a value below a field's range exits 2 with the table's message, the one Python gives.
#pragma once

#include <cmath>
#include <functional>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "p4pcal/base/io.h"
#include "p4pcal/base/option_fields.h"
#include "test_cli.h"

namespace p4pcal::testing {

// `help`: the command's --help output; `run(flag_and_value)`: the command with that one option
// added (the rest valid); `skip`: fields the command gives its own flag. Returns how many fields'
// ranges were checked.
template <typename O>
int ExpectFlagsOfTable(const std::vector<OptionField<O>>& fields, const std::string& help,
                       const std::function<RunResult(const std::string&)>& run, const std::vector<std::string>& skip = {}) {
  int checked = 0;
  for (const OptionField<O>& f : fields) {
    bool skipped = false;
    for (const std::string& name : skip) skipped = skipped || name == f.name;
    if (skipped) continue;
    const std::string flag = FlagOfField(f.name);
    const size_t at = help.find("\n  " + flag + "=");
    const size_t bool_at = help.find("\n  " + flag + "\n");
    EXPECT_TRUE(at != std::string::npos || bool_at != std::string::npos) << flag << "\n" << help;
    EXPECT_NE(help.find(std::string(f.help).substr(0, 30)), std::string::npos) << f.name;
    if (f.kind != FieldKind::kInt && f.kind != FieldKind::kDouble) continue;
    if (!std::isfinite(f.min)) continue;
    // Below the range (and not the 0 a field may allow outside it): an int's min - 1, a number's
    // half, or 0 for a range open at 0 (its min the next number above 0).
    const double below = f.kind == FieldKind::kInt || f.min <= 0 ? f.min - 1 : f.min < 1e-300 ? 0.0 : f.min / 2;
    const std::string text = FormatNumber(below, 6);
    const RunResult r = run(flag + "=" + text);
    EXPECT_EQ(r.exit_code, 2) << flag << "\n" << r.output;
    // The range's message, or the field's own check's (the pixel sigma's, shared with pose), naming both.
    const std::string message =
        f.check ? std::string(f.name) + " " + text : std::string(f.name) + ": expected " + f.meaning + ", got " + text;
    EXPECT_NE(r.output.find(message), std::string::npos) << r.output;
    ++checked;
  }
  return checked;
}

}  // namespace p4pcal::testing
