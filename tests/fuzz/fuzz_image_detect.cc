// libFuzzer target: image decoding and detection (detect.h) through DetectTargetInFile, on a
// file written once per input: a checkerboard (classic detector), an asymmetric circle grid and
// the 4-marker square. Inputs up to 16 KiB (small images: detection on large noise images runs
// at a few per second, too slow to explore); the decoders' size checks are covered all the same.
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <string>

#include <unistd.h>

#include "p4pcal/detect.h"
#include "p4pcal/target.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  static const std::string path = "/tmp/p4pcal_fuzz_image_" + std::to_string(getpid());
  static const p4pcal::PlanarTarget targets[] = {p4pcal::MakeCheckerboardTarget(4, 3, 10).value(),
                                                 p4pcal::MakeAsymmetricCirclesTarget(4, 5, 10).value(),
                                                 p4pcal::MakeSquareTarget(100).value()};
  if (size > 16384) return 0;
  p4pcal::DetectOptions options;
  options.chessboard = p4pcal::ChessboardDetector::kClassic;
  if (FILE* f = std::fopen(path.c_str(), "wb")) {
    std::fwrite(data, 1, size, f);
    std::fclose(f);
  }
  for (const p4pcal::PlanarTarget& target : targets) (void)p4pcal::DetectTargetInFile(path, target, options);
  return 0;
}
