// SPDX-License-Identifier: Apache-2.0
// The verdict as the tests read it: one finding by its check, and every finding as text.
#pragma once

#include <string>

#include <gtest/gtest.h>

#include "p4pcal/analysis/verdict.h"

namespace p4pcal::testing {

inline const Finding& Get(const Verdict& v, const std::string& check) {
  for (const Finding& f : v.findings) {
    if (f.name() == check) return f;
  }
  static const Finding none;
  ADD_FAILURE() << "no finding " << check;
  return none;
}

inline std::string Describe(const Verdict& v) {
  std::string text = v.headline + "\n";
  for (const Finding& f : v.findings) text += std::string("  [") + SeverityName(f.severity) + "] " + f.name() + ": " + f.summary + "\n";
  return text;
}

}  // namespace p4pcal::testing
