// libFuzzer target: mrcal corners-cache files (corners_file.h), for a 4x3 and a 9x6 board.
#include <cstddef>
#include <cstdint>
#include <string>

#include "p4pcal/corners_file.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  for (int points : {12, 54}) {
    p4pcal::StatusOr<std::vector<p4pcal::CornersFileImage>> images = p4pcal::ParseCornersFile(text, "fuzz.vnl", points);
    if (images.ok()) (void)p4pcal::CornersFileText(*images);
  }
  return 0;
}
