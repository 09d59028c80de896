// libFuzzer target: system-design YAML (design.h). Any input gives a design or an error, never a
// crash, a hang or unbounded memory.
#include <cstddef>
#include <cstdint>
#include <string>

#include "p4pcal/design.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  (void)p4pcal::ParseSystemDesign(text, "fuzz.yaml");
  return 0;
}
