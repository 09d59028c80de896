// SPDX-License-Identifier: Apache-2.0
// libFuzzer target: camera files (camera_file.h): OpenCV FileStorage, ROS, Kalibr, Basalt, mrcal and p4pcal.
#include <cstddef>
#include <cstdint>
#include <string>

#include "fuzz_entries.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  p4pcal::fuzz::CameraFile(std::string(reinterpret_cast<const char*>(data), size));
  return 0;
}
