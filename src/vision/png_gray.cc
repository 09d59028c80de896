// SPDX-License-Identifier: Apache-2.0
// The 8-bit gray PNG path of png_gray.h. libdeflate inflates a highly compressible 4096 x 4096
// image (the seed square's renders) in 5 ms where zlib's inflate, inside libpng, takes 37 ms, and
// decoding was most of `pose` on such images (docs/performance.md).
#include "vision/png_gray.h"

#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <limits>
#include <memory>
#include <vector>

#include <libdeflate.h>

namespace p4pcal::internal {
namespace {

uint32_t BigEndian32(const unsigned char* p) {
  return (uint32_t{p[0]} << 24) | (uint32_t{p[1]} << 16) | (uint32_t{p[2]} << 8) | uint32_t{p[3]};
}

bool Is(const unsigned char* type, const char* name) { return std::memcmp(type, name, 4) == 0; }

// One row's samples from its filtered bytes and the row above (`above` null for the first row);
// `out` may overlap `in` from below (the in-place unfiltering of DecodeGrayPng).
bool Unfilter(int filter, const unsigned char* in, const unsigned char* above, int width, unsigned char* out) {
  switch (filter) {
    case 0: std::memmove(out, in, width); return true;
    case 1: {
      unsigned char left = 0;
      for (int x = 0; x < width; ++x) left = out[x] = static_cast<unsigned char>(in[x] + left);
      return true;
    }
    case 2:
      if (above == nullptr) {
        std::memmove(out, in, width);
      } else {
        for (int x = 0; x < width; ++x) out[x] = static_cast<unsigned char>(in[x] + above[x]);
      }
      return true;
    case 3: {
      unsigned left = 0;
      for (int x = 0; x < width; ++x) {
        const unsigned up = above == nullptr ? 0 : above[x];
        left = out[x] = static_cast<unsigned char>(in[x] + ((left + up) >> 1));
      }
      return true;
    }
    case 4: {
      int left = 0, upper_left = 0;
      for (int x = 0; x < width; ++x) {
        const int up = above == nullptr ? 0 : above[x];
        const int p = left + up - upper_left;
        const int pa = std::abs(p - left), pb = std::abs(p - up), pc = std::abs(p - upper_left);
        const int predicted = (pa <= pb && pa <= pc) ? left : (pb <= pc ? up : upper_left);
        left = out[x] = static_cast<unsigned char>(in[x] + predicted);
        upper_left = up;
      }
      return true;
    }
    default: return false;
  }
}

struct DecompressorDeleter {
  void operator()(libdeflate_decompressor* d) const { libdeflate_free_decompressor(d); }
};

// The chunks of an 8-bit gray PNG: its size and its IDAT data concatenated (a zlib stream).
// False for anything else: another colour type or depth, interlacing, a chunk that changes the
// samples, a bad CRC, a file cut short.
bool ReadGrayChunks(const unsigned char* b, size_t n, uint32_t* width, uint32_t* height,
                    std::vector<unsigned char>* stream) {
  bool seen_header = false, seen_data = false, data_ended = false, seen_end = false;
  for (size_t at = 8; !seen_end;) {
    if (n - at < 12) return false;
    const uint32_t length = BigEndian32(b + at);
    const unsigned char* type = b + at + 4;
    if (length > 0x7FFFFFFFu || n - at - 12 < length) return false;
    const unsigned char* data = type + 4;
    if (libdeflate_crc32(0, type, 4 + size_t{length}) != BigEndian32(data + length)) return false;
    if (!seen_header) {
      // IHDR first: 8-bit gray (colour type 0), deflate, adaptive filtering, not interlaced.
      if (!Is(type, "IHDR") || length != 13 || data[8] != 8 || data[9] != 0 || data[10] != 0 || data[11] != 0 ||
          data[12] != 0) {
        return false;
      }
      *width = BigEndian32(data);
      *height = BigEndian32(data + 4);
      if (*width == 0 || *height == 0 || *width > 0x7FFFFFFFu || *height > 0x7FFFFFFFu) return false;
      seen_header = true;
    } else if (Is(type, "IDAT")) {
      if (data_ended) return false;  // IDAT chunks must be consecutive
      stream->insert(stream->end(), data, data + length);
      seen_data = true;
    } else {
      data_ended = seen_data;
      if (Is(type, "IEND")) {
        seen_end = true;
      } else if ((type[0] & 0x20) == 0 || Is(type, "tRNS") || Is(type, "gAMA") || Is(type, "cHRM") ||
                 Is(type, "sRGB") || Is(type, "iCCP") || Is(type, "sBIT")) {
        return false;  // a critical chunk (PLTE, another IHDR, unknown) or one that changes the samples
      }
    }
    at += 12 + size_t{length};
  }
  return seen_data;
}

}  // namespace

bool DecodeGrayPng(const std::string& bytes, cv::Mat* storage, cv::Mat* image) {
  const auto* b = reinterpret_cast<const unsigned char*>(bytes.data());
  const size_t n = bytes.size();
  if (n < 8 || std::memcmp(b, "\x89PNG\r\n\x1a\n", 8) != 0) return false;
  uint32_t width = 0, height = 0;
  std::vector<unsigned char> stream;  // the IDAT chunks' data, concatenated
  if (!ReadGrayChunks(b, n, &width, &height, &stream)) return false;
  // Inflated into one buffer, then unfiltered in place: row y's samples move to y * width, never
  // past a filtered byte not yet read (that of row y, column x, is at y * (width + 1) + 1 + x).
  const size_t row_bytes = size_t{width} + 1;  // the filter byte, then the samples
  const size_t needed = row_bytes * height;
  if (needed > static_cast<size_t>(std::numeric_limits<int>::max())) return false;
  if (storage->type() != CV_8UC1 || !storage->isContinuous() || storage->total() < needed) {
    storage->create(1, static_cast<int>(needed), CV_8UC1);
  }
  unsigned char* const buffer = storage->data;
  std::unique_ptr<libdeflate_decompressor, DecompressorDeleter> inflater(libdeflate_alloc_decompressor());
  if (inflater == nullptr) return false;
  size_t inflated = 0;
  if (libdeflate_zlib_decompress(inflater.get(), stream.data(), stream.size(), buffer, needed, &inflated) !=
          LIBDEFLATE_SUCCESS ||
      inflated != needed) {
    return false;
  }
  for (size_t y = 0; y < height; ++y) {
    const unsigned char* in = buffer + row_bytes * y;
    unsigned char* out = buffer + size_t{width} * y;
    if (!Unfilter(in[0], in + 1, y == 0 ? nullptr : out - width, static_cast<int>(width), out)) return false;
  }
  *image = storage->colRange(0, static_cast<int>(size_t{width} * height)).reshape(1, static_cast<int>(height));
  return true;
}

}  // namespace p4pcal::internal
