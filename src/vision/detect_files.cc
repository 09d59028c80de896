// SPDX-License-Identifier: Apache-2.0
// Detection from image files: reading, decoding and the size check, one image or a batch.
#include <csetjmp>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <iostream>
#include <mutex>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include <jpeglib.h>
#include <jerror.h>
#include <png.h>
#include <opencv2/imgproc.hpp>
#include <opencv2/imgcodecs.hpp>

#include "p4pcal/base/io.h"
#include "p4pcal/base/target.h"
#include "p4pcal/vision/detect.h"
#include "vision/detect_internal.h"
#include "base/parallel.h"
#include "vision/png_gray.h"

namespace p4pcal {
namespace {

Detection Failed(DetectionStatus status, const std::string& message) {
  Detection d;
  d.status = status;
  d.message = message;
  return d;
}

uint32_t BigEndian(const std::string& b, size_t at, int bytes) {
  uint32_t v = 0;
  for (int i = 0; i < bytes; ++i) v = (v << 8) | static_cast<unsigned char>(b[at + i]);
  return v;
}

// The size a PNG or JPEG header declares, read before any decoding (0 x 0 when the format is
// another or the header is not found: the decoder then decides).
std::pair<long long, long long> HeaderSize(const std::string& b) {
  if (b.size() >= 24 && b.compare(0, 8, "\x89PNG\r\n\x1a\n") == 0 && b.compare(12, 4, "IHDR") == 0) {
    return {BigEndian(b, 16, 4), BigEndian(b, 20, 4)};
  }
  if (b.size() >= 4 && static_cast<unsigned char>(b[0]) == 0xFF && static_cast<unsigned char>(b[1]) == 0xD8) {
    size_t at = 2;
    while (at + 9 < b.size()) {
      if (static_cast<unsigned char>(b[at]) != 0xFF) return {0, 0};
      const unsigned char marker = static_cast<unsigned char>(b[at + 1]);
      if (marker == 0xFF) {  // fill byte
        ++at;
        continue;
      }
      const uint32_t length = BigEndian(b, at + 2, 2);
      // Start of frame: every SOFn except DHT (C4), JPG (C8) and DAC (CC).
      if (marker >= 0xC0 && marker <= 0xCF && marker != 0xC4 && marker != 0xC8 && marker != 0xCC) {
        return {BigEndian(b, at + 7, 2), BigEndian(b, at + 5, 2)};
      }
      at += 2 + length;
    }
  }
  return {0, 0};
}

// libjpeg's error manager with p4pcal's handlers: an error jumps back to the decoder instead of
// exiting, and warnings are kept (the first one's text) instead of printed on stderr. Plain data
// only: it lives across setjmp.
struct JpegMessages {
  jpeg_error_mgr manager;
  std::jmp_buf jump;
  char first_warning[JMSG_LENGTH_MAX];  // the first warning, or the first that lost data
  bool data_lost;  // a warning that means missing or skipped image data
};

void JpegError(j_common_ptr info) { std::longjmp(reinterpret_cast<JpegMessages*>(info->err)->jump, 1); }

// Every warning (level -1; trace messages, level > 0, are ignored), not only the first as
// libjpeg's default handler does: a later one may be the one that means data was lost.
void JpegWarning(j_common_ptr info, int level) {
  if (level >= 0) return;
  JpegMessages* messages = reinterpret_cast<JpegMessages*>(info->err);
  const int code = info->err->msg_code;
  const bool lost = code == JWRN_HIT_MARKER || code == JWRN_JPEG_EOF || code == JWRN_MUST_RESYNC;
  if (messages->first_warning[0] == 0 || (lost && !messages->data_lost)) {
    info->err->format_message(info, messages->first_warning);
  }
  messages->data_lost = messages->data_lost || lost;
  ++info->err->num_warnings;
}

// A JPEG decoded to 8-bit gray by libjpeg itself, into *image: cleanly, with data lost (corrupt:
// `warning` says how), with another warning, not at all for want of a conversion to gray (CMYK:
// OpenCV's decoder converts it), or not at all (`warning`: libjpeg's error; OpenCV's decoder,
// on the same libjpeg, would fail too, printing libjpeg's warnings on stderr).
enum class JpegOutcome { kClean, kDataLost, kWarning, kNoGrayConversion, kFailed };
JpegOutcome DecodeJpeg(const std::string& bytes, cv::Mat* image, std::string* warning) {
  JpegMessages messages{};
  jpeg_decompress_struct info{};
  info.err = jpeg_std_error(&messages.manager);
  messages.manager.error_exit = JpegError;
  messages.manager.emit_message = JpegWarning;
  if (setjmp(messages.jump)) {
    char text[JMSG_LENGTH_MAX];
    info.err->format_message(reinterpret_cast<j_common_ptr>(&info), text);
    *warning = text;
    const bool conversion = info.err->msg_code == JERR_CONVERSION_NOTIMPL;
    jpeg_destroy_decompress(&info);
    return conversion ? JpegOutcome::kNoGrayConversion : JpegOutcome::kFailed;
  }
  jpeg_create_decompress(&info);
  jpeg_mem_src(&info, reinterpret_cast<const unsigned char*>(bytes.data()), static_cast<unsigned long>(bytes.size()));
  jpeg_read_header(&info, TRUE);
  info.out_color_space = JCS_GRAYSCALE;
  jpeg_start_decompress(&info);
  image->create(static_cast<int>(info.output_height), static_cast<int>(info.output_width), CV_8UC1);
  while (info.output_scanline < info.output_height) {
    JSAMPROW row = image->ptr(static_cast<int>(info.output_scanline));
    jpeg_read_scanlines(&info, &row, 1);
  }
  jpeg_finish_decompress(&info);
  jpeg_destroy_decompress(&info);
  *warning = messages.first_warning;
  if (messages.data_lost) return JpegOutcome::kDataLost;
  return warning->empty() ? JpegOutcome::kClean : JpegOutcome::kWarning;
}

// A PNG decoded by libpng's simplified API, whose errors and warnings come back as text instead
// of being printed. 8-bit files (gray, colour, palette) are read as 8-bit gray or BGR; 16-bit
// ones as linear 16-bit gray or RGB (their samples as stored), reduced to their high byte as
// OpenCV's 8-bit read does. Colour becomes gray by cv::cvtColor.
enum class PngOutcome { kDecoded, kCorrupt };
PngOutcome DecodePng(const std::string& bytes, cv::Mat* image, std::string* error) {
  png_image png{};
  png.version = PNG_IMAGE_VERSION;
  if (!png_image_begin_read_from_memory(&png, bytes.data(), bytes.size())) {
    *error = png.message;
    return PngOutcome::kCorrupt;
  }
  const bool color = (png.format & PNG_FORMAT_FLAG_COLOR) != 0;
  const bool wide = (png.format & PNG_FORMAT_FLAG_LINEAR) != 0;  // 16-bit samples
  png.format = wide ? (color ? PNG_FORMAT_LINEAR_RGB : PNG_FORMAT_LINEAR_Y) : (color ? PNG_FORMAT_BGR : PNG_FORMAT_GRAY);
  cv::Mat decoded(static_cast<int>(png.height), static_cast<int>(png.width),
                  CV_MAKETYPE(wide ? CV_16U : CV_8U, color ? 3 : 1));
  // The row stride in components (libpng's unit), not bytes.
  const png_int_32 stride = static_cast<png_int_32>(decoded.step[0] / decoded.elemSize1());
  if (!png_image_finish_read(&png, nullptr, decoded.data, stride, nullptr)) {
    *error = png.message;
    png_image_free(&png);
    return PngOutcome::kCorrupt;
  }
  if (color) cv::cvtColor(decoded, decoded, wide ? cv::COLOR_RGB2GRAY : cv::COLOR_BGR2GRAY);
  if (wide) {  // the high byte, as libpng's strip_16 in OpenCV's decoder
    cv::Mat high(decoded.size(), CV_8UC1);
    for (int y = 0; y < decoded.rows; ++y) {
      const uint16_t* in = decoded.ptr<uint16_t>(y);
      unsigned char* out = high.ptr<unsigned char>(y);
      for (int x = 0; x < decoded.cols; ++x) out[x] = static_cast<unsigned char>(in[x] >> 8);
    }
    decoded = high;
  }
  *image = decoded;
  return PngOutcome::kDecoded;
}

// Whether `b` holds `text` at `at` (false, not an exception, when `b` is shorter).
bool HasAt(const std::string& b, size_t at, const char* text, size_t n) {
  return b.size() >= at + n && b.compare(at, n, text, n) == 0;
}

// The format a file's first bytes name, for the message when OpenCV's decoder reads nothing.
std::string SignatureName(const std::string& b) {
  if (HasAt(b, 0, "II*\0", 4) || HasAt(b, 0, "MM\0*", 4)) return "TIFF";
  if (HasAt(b, 0, "BM", 2)) return "BMP";
  if (HasAt(b, 0, "RIFF", 4) && HasAt(b, 8, "WEBP", 4)) return "WebP";
  if (b.size() > 2 && b[0] == 'P' && b[1] >= '1' && b[1] <= '7') return "PNM";
  if (HasAt(b, 0, "v/1\x01", 4)) return "OpenEXR";
  if (HasAt(b, 0, "GIF8", 4)) return "GIF";
  return "";
}

// What the decoders read, for the message on a file they cannot.
constexpr const char* kReadableFormats =
    "PNG, JPEG, TIFF, BMP, PNM (PGM, PPM), WebP, OpenEXR, 8 or 16 bits per sample, gray or colour";

// OpenCV 4.6's imdecode prints its decoders' exceptions ("imdecode_(''): can't read header")
// on std::cerr, not through its logger. While any thread is in OpenCV's decoder, std::cerr has
// no buffer (its output is dropped); the last one out gives it back. Only OpenCV writes std::cerr
// there; a caller's own std::cerr output during a decode would be dropped too.
class SilentCerr {
 public:
  SilentCerr() {
    std::lock_guard<std::mutex> lock(Mutex());
    if (Depth()++ == 0) Saved() = std::cerr.rdbuf(nullptr);
  }
  ~SilentCerr() {
    std::lock_guard<std::mutex> lock(Mutex());
    if (--Depth() == 0) {
      std::cerr.rdbuf(Saved());
      std::cerr.clear();
    }
  }
  SilentCerr(const SilentCerr&) = delete;
  SilentCerr& operator=(const SilentCerr&) = delete;

 private:
  static std::mutex& Mutex() {
    static std::mutex m;
    return m;
  }
  static int& Depth() {
    static int depth = 0;
    return depth;
  }
  static std::streambuf*& Saved() {
    static std::streambuf* saved = nullptr;
    return saved;
  }
};

// A file OpenCV's decoders take (TIFF, BMP, PNM, WebP, EXR, a JPEG libjpeg refused), to 8-bit
// gray: as stored when it has 8 or 16 bits (16: the high byte, as OpenCV's gray read), else
// refused with what it is; "" and *image filled when decoded.
std::string DecodeWithOpenCv(const std::string& bytes, cv::Mat* image) {
  const SilentCerr silent;
  const cv::Mat buffer(1, static_cast<int>(bytes.size()), CV_8U, const_cast<char*>(bytes.data()));
  try {
    *image = cv::imdecode(buffer, cv::IMREAD_GRAYSCALE);
    if (!image->empty()) return "";
    // A valid file of a depth the gray read refuses (32-bit float TIFF, EXR): said as such.
    const cv::Mat any = cv::imdecode(buffer, cv::IMREAD_UNCHANGED);
    const std::string format = SignatureName(bytes);
    if (!any.empty()) {
      const int depth = any.depth();
      const std::string what = depth == CV_32F ? "32-bit float" : depth == CV_64F ? "64-bit float"
                               : depth == CV_32S ? "32-bit integer" : "unusual";
      return "unsupported image: " + what + " samples" + (format.empty() ? "" : " (" + format + ")") +
             "; p4pcal reads " + kReadableFormats;
    }
    if (format.empty()) return std::string("cannot decode: not an image format p4pcal reads (") + kReadableFormats + ")";
    if (format == "GIF") return std::string("unsupported image format: GIF (p4pcal reads ") + kReadableFormats + ")";
    return "corrupt " + format + ": the decoder read no image";
  } catch (const cv::Exception& e) {
    return std::string("cannot decode: ") + e.err;
  }
}

}  // namespace

namespace internal {

namespace {

// What is refused before decoding: a file too short to be an image, a JPEG without its
// end-of-image marker (libjpeg would decode it partly, and warn on stderr), a header that declares
// more pixels than the limit (not decoded to find out) or another size than the camera's.
std::optional<Detection> RefusedBeforeDecoding(const std::string& bytes, int expected_width, int expected_height) {
  if (bytes.empty()) return Failed(DetectionStatus::kUnreadable, "empty file");
  if (bytes.size() < 8) {
    return Failed(DetectionStatus::kUnreadable, "cannot decode: " + std::to_string(bytes.size()) +
                                                    " bytes is too short to be an image");
  }
  const bool jpeg = static_cast<unsigned char>(bytes[0]) == 0xFF && static_cast<unsigned char>(bytes[1]) == 0xD8;
  if (jpeg && bytes.find("\xFF\xD9", bytes.size() > 64 ? bytes.size() - 64 : 0) == std::string::npos) {
    return Failed(DetectionStatus::kUnreadable, "truncated JPEG (no end-of-image marker)");
  }
  const auto [declared_width, declared_height] = HeaderSize(bytes);
  // (Each side first: two 32-bit PNG sides overflow a 64-bit product.)
  if (declared_width > kMaxImagePixels || declared_height > kMaxImagePixels ||
      declared_width * declared_height > kMaxImagePixels) {
    return Failed(DetectionStatus::kUnreadable, "image header declares " + std::to_string(declared_width) + "x" +
                                                    std::to_string(declared_height) + " px, more than the limit of " +
                                                    std::to_string(kMaxImagePixels) + " pixels");
  }
  if (expected_width > 0 && declared_width > 0 &&
      (declared_width != expected_width || declared_height != expected_height)) {
    return Failed(DetectionStatus::kSizeMismatch,
                  "image is " + std::to_string(declared_width) + "x" + std::to_string(declared_height) +
                      ", camera file says " + std::to_string(expected_width) + "x" + std::to_string(expected_height));
  }
  return std::nullopt;
}

// The decoded image: 8-bit gray PNGs by p4pcal's own decoder, other PNGs by libpng, JPEGs by
// libjpeg (a recoverable warning in *jpeg_note), anything else, or what those refuse, by OpenCV.
std::optional<Detection> Decode(const std::string& bytes, DecodeBuffers* buffers, cv::Mat* image, std::string* jpeg_note) {
  const bool png = bytes.compare(0, 8, "\x89PNG\r\n\x1a\n") == 0;
  if (png && !DecodeGrayPng(bytes, &buffers->png, image)) {
    std::string error;
    if (DecodePng(bytes, image, &error) == PngOutcome::kCorrupt) {
      return Failed(DetectionStatus::kUnreadable, "corrupt PNG: " + error);
    }
  }
  if (static_cast<unsigned char>(bytes[0]) == 0xFF && static_cast<unsigned char>(bytes[1]) == 0xD8) {
    std::string warning;
    switch (DecodeJpeg(bytes, &buffers->jpeg, &warning)) {
      case JpegOutcome::kDataLost: return Failed(DetectionStatus::kUnreadable, "corrupt JPEG: " + warning);
      case JpegOutcome::kWarning: *jpeg_note = "; JPEG: " + warning; *image = buffers->jpeg; break;
      case JpegOutcome::kFailed: return Failed(DetectionStatus::kUnreadable, "corrupt JPEG: " + warning);
      case JpegOutcome::kNoGrayConversion: break;  // OpenCV's decoder converts it below
      case JpegOutcome::kClean: *image = buffers->jpeg; break;
    }
  }
  if (image->empty()) {
    if (std::string error = DecodeWithOpenCv(bytes, image); !error.empty()) {
      return Failed(DetectionStatus::kUnreadable, error);
    }
  }
  return std::nullopt;
}

Detection DetectTargetInFileOrThrow(const std::string& path, const PlanarTarget& target, const DetectOptions& options,
                                    int expected_width, int expected_height, DecodeBuffers* buffers,
                                    std::pair<int, int>* size) {
  StatusOr<std::string> bytes = ReadFile(path, kMaxImageFileBytes);
  if (!bytes.ok()) return Failed(DetectionStatus::kUnreadable, bytes.status().message());
  if (std::optional<Detection> refused = RefusedBeforeDecoding(*bytes, expected_width, expected_height)) {
    return *refused;
  }
  cv::Mat image;
  std::string jpeg_note;
  if (std::optional<Detection> failed = Decode(*bytes, buffers, &image, &jpeg_note)) return *failed;
  if (size != nullptr) *size = {image.cols, image.rows};
  if (expected_width > 0 && (image.cols != expected_width || image.rows != expected_height)) {
    return Failed(DetectionStatus::kSizeMismatch,
                  "image is " + std::to_string(image.cols) + "x" + std::to_string(image.rows) +
                      ", camera file says " + std::to_string(expected_width) + "x" + std::to_string(expected_height));
  }
  Detection detection = DetectTarget(image, target, options);
  detection.message += jpeg_note;
  return detection;
}

}  // namespace

Detection DetectTargetInFile(const std::string& path, const PlanarTarget& target, const DetectOptions& options,
                             int expected_width, int expected_height, DecodeBuffers* buffers,
                             std::pair<int, int>* size) {
  // One image's failure, whatever it is, is that image's status: the batch goes on. The buffers
  // may hold a half-decoded image; they are dropped so that the next image starts clean.
  auto failed = [&](const std::string& why) {
    *buffers = DecodeBuffers{};
    return Failed(DetectionStatus::kFailed, why);
  };
  try {
    return DetectTargetInFileOrThrow(path, target, options, expected_width, expected_height, buffers, size);
  } catch (const std::bad_alloc&) {
    return failed(kOutOfMemory);
  } catch (const cv::Exception& e) {
    if (e.code == cv::Error::StsNoMem) {
      return failed(kOutOfMemory);
    }
    return failed(std::string("OpenCV failed on this image: ") + e.err);
  } catch (const std::exception& e) {
    return failed(std::string("internal error on this image: ") + e.what());
  }
}

}  // namespace internal

StatusOr<std::pair<int, int>> ImageFileSize(const std::string& path) {
  StatusOr<std::string> bytes = ReadFile(path, kMaxImageFileBytes);
  if (!bytes.ok()) return bytes.status();
  const auto [width, height] = HeaderSize(*bytes);
  if (width > 0 && height > 0 && width <= kMaxImagePixels && height <= kMaxImagePixels) {
    return std::pair<int, int>(static_cast<int>(width), static_cast<int>(height));
  }
  return Status::FileError(path + ": no PNG or JPEG header to read the image size from");
}

void LimitOpenCvImageSize() { setenv("OPENCV_IO_MAX_IMAGE_PIXELS", std::to_string(kMaxImagePixels).c_str(), 0); }

Detection DetectTargetInFile(const std::string& path, const PlanarTarget& target, const DetectOptions& options,
                             int expected_width_px, int expected_height_px) {
  internal::DecodeBuffers buffers;
  return internal::DetectTargetInFile(path, target, options, expected_width_px, expected_height_px, &buffers);
}

std::vector<Detection> DetectTargetInFiles(const std::vector<std::string>& paths, const PlanarTarget& target,
                                           const DetectOptions& options, const RunControl& run,
                                           std::vector<std::pair<int, int>>* sizes) {
  std::vector<Detection> detections(paths.size());
  std::vector<std::pair<int, int>> found(paths.size(), {0, 0});
  // Each thread calls its own copy of the body (parallel.h), and so keeps its own buffers; images
  // are taken one at a time, their costs differ by orders of magnitude.
  internal::ParallelFor(
      static_cast<int>(paths.size()), run,
      [&, buffers = internal::DecodeBuffers{}](int i) mutable {
        detections[i] = internal::DetectTargetInFile(paths[i], target, options, 0, 0, &buffers, &found[i]);
      },
      /*max_block=*/1);
  if (sizes != nullptr) *sizes = std::move(found);
  return detections;
}

}  // namespace p4pcal
