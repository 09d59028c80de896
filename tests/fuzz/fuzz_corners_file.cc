// SPDX-License-Identifier: Apache-2.0
// libFuzzer target: mrcal corners-cache files (corners_file.h), for a 4x3 and a 9x6 board, and
// the views of a parsed file through EstimatePose and Calibrate (fuzz_entries.h).
#include <cstddef>
#include <cstdint>
#include <string>

#include "fuzz_entries.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  p4pcal::fuzz::CornersFile(std::string(reinterpret_cast<const char*>(data), size));
  return 0;
}
