// libFuzzer target: camera files (camera_file.h): OpenCV FileStorage, ROS and p4pcal YAML.
#include <cstddef>
#include <cstdint>
#include <string>

#include "p4pcal/camera_file.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  (void)p4pcal::ParseCameraFileWithCalibration(text, "fuzz.yaml");
  return 0;
}
