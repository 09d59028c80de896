// SPDX-License-Identifier: Apache-2.0
// libFuzzer target: image decoding and detection (detect.h) through DetectTargetInFile, on a
// file written once per input: a checkerboard (classic detector), an asymmetric circle grid and
// the 4-marker square. Inputs up to 16 KiB (small images: detection on large noise images runs
// at a few per second, too slow to explore); the decoders' size checks are covered all the same.
#include <cstddef>
#include <cstdint>
#include <string>

#include "fuzz_entries.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  if (size > 16384) return 0;  // small images: detection on large noise images is too slow to explore
  p4pcal::fuzz::ImageDetect(std::string(reinterpret_cast<const char*>(data), size));
  return 0;
}
