// libFuzzer target: target spec strings (target.h). Inputs that are no spec are read as file
// names; only strings without '/' are tried, so the fuzzer cannot wander the file system.
#include <cstddef>
#include <cstdint>
#include <string>

#include "p4pcal/target.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string spec(reinterpret_cast<const char*>(data), size);
  if (spec.find('/') != std::string::npos || spec.find('\0') != std::string::npos) return 0;
  (void)p4pcal::ParseTargetSpec(spec);
  return 0;
}
