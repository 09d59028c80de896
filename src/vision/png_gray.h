// SPDX-License-Identifier: Apache-2.0
// Private: fast decoding of the commonest machine-vision PNG (detect_files.cc).
#pragma once

#include <string>

#include <opencv2/core.hpp>

namespace p4pcal::internal {

// An 8-bit gray, non-interlaced PNG with no chunk that changes its samples (PLTE, tRNS, gAMA,
// cHRM, sRGB, iCCP, sBIT), decoded into *image: the zlib stream inflated whole by libdeflate into
// *storage (kept when it is large enough, so a batch reuses it), the rows unfiltered there in
// place; *image is the result, a continuous view of *storage's memory. Returns false, with both
// unspecified, for any other PNG and for any fault (a chunk's CRC, the stream, a filter byte, a
// chunk out of place): the caller then decodes with libpng, whose message names the fault.
bool DecodeGrayPng(const std::string& bytes, cv::Mat* storage, cv::Mat* image);

}  // namespace p4pcal::internal
