// SPDX-License-Identifier: Apache-2.0
// libFuzzer target: target spec strings (target.h). Inputs that are no spec are read as file
// names; only strings without '/' are tried, so the fuzzer cannot wander the file system.
#include <cstddef>
#include <cstdint>
#include <string>

#include "fuzz_entries.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  p4pcal::fuzz::TargetSpec(std::string(reinterpret_cast<const char*>(data), size));
  return 0;
}
