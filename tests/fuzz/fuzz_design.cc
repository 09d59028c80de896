// SPDX-License-Identifier: Apache-2.0
// libFuzzer target: system-design YAML (design.h). Any input gives a design or an error, never a
// crash, a hang or unbounded memory.
#include <cstddef>
#include <cstdint>
#include <string>

#include "fuzz_entries.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  p4pcal::fuzz::Design(std::string(reinterpret_cast<const char*>(data), size));
  return 0;
}
