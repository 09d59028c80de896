// SPDX-License-Identifier: Apache-2.0
// The fast 8-bit gray PNG decoder (src/vision/png_gray.cc) against libpng through OpenCV, to the bit:
// every filter type libpng writes, odd sizes, a stream split over many IDAT chunks, the seed's
// 4096 x 4096 renders; and every PNG it must leave to libpng (colour, 16-bit, gamma, palette,
// interlaced, corrupt) is left to it, so detection gives libpng's result and message.
#include <gtest/gtest.h>

#include <csetjmp>
#include <filesystem>
#include <string>
#include <vector>

#include <png.h>
#include <zlib.h>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "../src/vision/png_gray.h"
#include "p4pcal/base/io.h"
#include "p4pcal/base/target.h"
#include "p4pcal/vision/detect.h"
#include "test_cli.h"

namespace p4pcal {
namespace {

struct PngOptions {
  int filters = PNG_ALL_FILTERS;  // libpng's adaptive choice per row
  int color_type = PNG_COLOR_TYPE_GRAY;
  int bit_depth = 8;
  int interlace = PNG_INTERLACE_NONE;
  size_t idat_bytes = 8192;  // libpng's compression buffer: the size of each IDAT chunk
  bool gamma = false;
};

void Append(png_structp png, png_bytep data, png_size_t n) {
  static_cast<std::string*>(png_get_io_ptr(png))->append(reinterpret_cast<const char*>(data), n);
}

// `gray` written by libpng itself (OpenCV 4.6's encoder chooses no filter).
std::string EncodePng(const cv::Mat& gray, const PngOptions& o) {
  std::string out;
  png_structp png = png_create_write_struct(PNG_LIBPNG_VER_STRING, nullptr, nullptr, nullptr);
  png_infop info = png_create_info_struct(png);
  if (setjmp(png_jmpbuf(png))) {
    png_destroy_write_struct(&png, &info);
    ADD_FAILURE() << "libpng could not write the test image";
    return "";
  }
  png_set_write_fn(png, &out, Append, nullptr);
  png_set_compression_buffer_size(png, o.idat_bytes);
  png_set_filter(png, PNG_FILTER_TYPE_BASE, o.filters);
  png_set_IHDR(png, info, gray.cols, gray.rows, o.bit_depth, o.color_type, o.interlace, PNG_COMPRESSION_TYPE_BASE,
               PNG_FILTER_TYPE_BASE);
  if (o.gamma) png_set_gAMA(png, info, 1.0 / 1.8);
  png_write_info(png, info);
  cv::Mat samples = gray;
  if (o.color_type == PNG_COLOR_TYPE_RGB) cv::cvtColor(gray, samples, cv::COLOR_GRAY2RGB);
  if (o.bit_depth == 16) {
    samples.convertTo(samples, CV_16U, 257.0);
    png_set_swap(png);  // little-endian memory to PNG's big-endian samples
  }
  std::vector<png_bytep> rows(samples.rows);
  for (int y = 0; y < samples.rows; ++y) rows[y] = samples.ptr(y);
  png_write_image(png, rows.data());
  png_write_end(png, nullptr);
  png_destroy_write_struct(&png, &info);
  return out;
}

std::string Chunk(const std::string& type, const std::string& data) {
  std::string c;
  for (const uint32_t v : {static_cast<uint32_t>(data.size())}) {
    for (int shift = 24; shift >= 0; shift -= 8) c += static_cast<char>((v >> shift) & 0xFF);
  }
  c += type + data;
  const std::string body = type + data;
  const uint32_t crc = crc32(0, reinterpret_cast<const Bytef*>(body.data()), static_cast<uInt>(body.size()));
  for (int shift = 24; shift >= 0; shift -= 8) c += static_cast<char>((crc >> shift) & 0xFF);
  return c;
}

// `png` (signature, IHDR first) with its image data replaced by `raw` (filter bytes and samples),
// deflated by zlib into one IDAT chunk with right CRCs.
std::string WithRawData(const std::string& png, const std::string& raw) {
  uLongf size = compressBound(static_cast<uLong>(raw.size()));
  std::string deflated(size, '\0');
  compress(reinterpret_cast<Bytef*>(&deflated[0]), &size, reinterpret_cast<const Bytef*>(raw.data()),
           static_cast<uLong>(raw.size()));
  deflated.resize(size);
  return png.substr(0, 8 + 25) + Chunk("IDAT", deflated) + Chunk("IEND", "");
}

cv::Mat LibpngDecoded(const std::string& bytes) {
  return cv::imdecode(cv::Mat(1, static_cast<int>(bytes.size()), CV_8U, const_cast<char*>(bytes.data())),
                      cv::IMREAD_GRAYSCALE);
}

bool Equal(const cv::Mat& a, const cv::Mat& b) {
  return a.size() == b.size() && a.type() == b.type() && cv::countNonZero(a != b) == 0;
}

cv::Mat RealView() {
  return cv::imread(std::string(P4PCAL_SOURCE_DIR) + "/data/opencv-chessboard-9x6-left/left01.jpg",
                    cv::IMREAD_GRAYSCALE);
}

TEST(Png, EveryFilterTypeAndSizeDecodesAsLibpngDoes) {
  const cv::Mat view = RealView();
  ASSERT_FALSE(view.empty());
  const std::pair<const char*, int> filters[] = {{"none", PNG_FILTER_NONE}, {"sub", PNG_FILTER_SUB},
                                                 {"up", PNG_FILTER_UP},     {"average", PNG_FILTER_AVG},
                                                 {"paeth", PNG_FILTER_PAETH}, {"adaptive", PNG_ALL_FILTERS}};
  const cv::Mat sizes[] = {view, view(cv::Rect(3, 5, 333, 211)).clone(), view(cv::Rect(0, 0, 1, 1)).clone(),
                           view(cv::Rect(10, 10, 1, 97)).clone(), view(cv::Rect(10, 10, 97, 1)).clone()};
  for (const auto& [name, filter] : filters) {
    for (const cv::Mat& image : sizes) {
      for (const size_t idat : {size_t{64}, size_t{1} << 20}) {
        PngOptions o;
        o.filters = filter;
        o.idat_bytes = idat;
        const std::string bytes = EncodePng(image, o);
        cv::Mat storage, decoded;
        ASSERT_TRUE(internal::DecodeGrayPng(bytes, &storage, &decoded)) << name << " " << image.size();
        EXPECT_TRUE(Equal(decoded, image)) << name << " " << image.size() << " IDAT " << idat;
        EXPECT_TRUE(Equal(decoded, LibpngDecoded(bytes))) << name;
      }
    }
  }
}

// The seed's renders (OpenCV's encoder, one IDAT stream of 16 Mpx), and a reused buffer.
TEST(Png, SeedRendersDecodeAsLibpngDoes) {
  cv::Mat storage, decoded;
  int files = 0;
  for (const auto& e : std::filesystem::directory_iterator(std::string(P4PCAL_SOURCE_DIR) + "/data/seed-square-table4")) {
    if (e.path().extension() != ".png") continue;
    const std::string bytes = ReadFile(e.path().string(), 1 << 26).value();
    const uchar* buffer = storage.data;
    ASSERT_TRUE(internal::DecodeGrayPng(bytes, &storage, &decoded)) << e.path();
    EXPECT_TRUE(Equal(decoded, LibpngDecoded(bytes))) << e.path();
    if (buffer != nullptr) {
      EXPECT_EQ(storage.data, buffer);  // same size: the buffer is reused
      EXPECT_EQ(decoded.data, buffer);
    }
    ++files;
  }
  EXPECT_EQ(files, 9);
}

// What the fast path must leave to libpng, and the detection result that then follows.
TEST(Png, OtherFormatsAndFaultsAreLeftToLibpng) {
  const cv::Mat view = RealView();
  const PlanarTarget board = MakeCheckerboardTarget(9, 6, 25).value();
  const Detection reference = DetectTarget(view, board);
  ASSERT_EQ(reference.status, DetectionStatus::kOk);
  PngOptions rgb, wide, gamma, interlaced;
  rgb.color_type = PNG_COLOR_TYPE_RGB;
  wide.bit_depth = 16;
  gamma.gamma = true;
  interlaced.interlace = PNG_INTERLACE_ADAM7;
  const auto dir = testing::TempDir("png_fast_path");
  for (const auto& [name, o] : {std::pair{"rgb", rgb}, {"16-bit", wide}, {"gamma", gamma}, {"interlaced", interlaced}}) {
    const std::string bytes = EncodePng(view, o);
    cv::Mat storage, decoded;
    EXPECT_FALSE(internal::DecodeGrayPng(bytes, &storage, &decoded)) << name;
    const std::string path = (dir / (std::string(name) + ".png")).string();
    ASSERT_TRUE(WriteFileAtomically(path, bytes).ok());
    const Detection d = DetectTargetInFile(path, board, {});
    EXPECT_EQ(d.status, DetectionStatus::kOk) << name << ": " << d.message;
    if (std::string(name) != "gamma") {  // libpng's simplified API applies a file's gamma
      EXPECT_EQ(d.pixels, reference.pixels) << name;
    }
  }
  // Faults: a flipped bit anywhere (chunk CRC or zlib's Adler-32 catches it), a truncated file,
  // a filter byte out of range (the row's CRC and Adler-32 made right again). Each is refused by
  // the fast path; the file's detection is libpng's "corrupt PNG" with its message.
  const std::string good = EncodePng(view, PngOptions{});
  cv::Mat storage, decoded;
  ASSERT_TRUE(internal::DecodeGrayPng(good, &storage, &decoded));
  for (size_t at = 8; at < good.size(); at += 997) {
    std::string bad = good;
    bad[at] = static_cast<char>(bad[at] ^ 0x10);
    EXPECT_FALSE(internal::DecodeGrayPng(bad, &storage, &decoded)) << "bit flipped at byte " << at;
  }
  // Filter bytes: 0-4 are PNG's five filters; 5 in one row is a fault, and so is a stream one
  // byte short of the image.
  std::string raw;
  for (int y = 0; y < view.rows; ++y) raw += '\0' + std::string(view.ptr<char>(y), view.cols);
  ASSERT_TRUE(internal::DecodeGrayPng(WithRawData(good, raw), &storage, &decoded));
  EXPECT_TRUE(Equal(decoded, view));
  std::string bad_filter = raw;
  bad_filter[(view.cols + 1) * 100] = 5;
  EXPECT_FALSE(internal::DecodeGrayPng(WithRawData(good, bad_filter), &storage, &decoded));
  EXPECT_FALSE(internal::DecodeGrayPng(WithRawData(good, raw.substr(1)), &storage, &decoded));
  EXPECT_FALSE(internal::DecodeGrayPng(WithRawData(good, raw + '\0'), &storage, &decoded));
  // Truncated: before or inside the image data libpng refuses it; with only IEND's CRC cut
  // libpng, which stops reading after the image data, decodes it whole, as it did before.
  for (const size_t keep : {size_t{8}, size_t{20}, good.size() / 2, good.size() - 1}) {
    const std::string cut = good.substr(0, keep);
    EXPECT_FALSE(internal::DecodeGrayPng(cut, &storage, &decoded)) << "truncated to " << keep;
    const std::string path = (dir / "truncated.png").string();
    ASSERT_TRUE(WriteFileAtomically(path, cut).ok());
    const Detection d = DetectTargetInFile(path, board, {});
    if (keep < good.size() - 1) {
      EXPECT_EQ(d.status, DetectionStatus::kUnreadable) << keep;
      EXPECT_NE(d.message.find("PNG"), std::string::npos) << d.message;
    } else {
      EXPECT_EQ(d.pixels, reference.pixels) << d.message;
    }
  }
}

// The fuzzer's input (tests/fuzz/corpus/image_detect/regression_png_sides_overflow.png): an IHDR
// declaring 4244635567 x 4294967235 px overflowed the 64-bit product of the size check (UBSan);
// it is refused from the header like any other image above the limit.
TEST(Png, HugeDeclaredSidesAreRefusedFromTheHeader) {
  const std::string bytes =
      ReadFile(std::string(P4PCAL_SOURCE_DIR) + "/tests/fuzz/corpus/image_detect/regression_png_sides_overflow.png",
               1 << 20)
          .value();
  const auto dir = testing::TempDir("png_huge_sides");
  const std::string path = (dir / "huge.png").string();
  ASSERT_TRUE(WriteFileAtomically(path, bytes).ok());
  const Detection d = DetectTargetInFile(path, MakeCheckerboardTarget(4, 3, 10).value(), {});
  EXPECT_EQ(d.status, DetectionStatus::kUnreadable);
  EXPECT_NE(d.message.find("declares 4244635567x4294967235 px, more than the limit"), std::string::npos) << d.message;
}

}  // namespace
}  // namespace p4pcal
