#include "io/image_file.h"

#include <cstdint>
#include <fstream>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "visualloc/core/error.h"
#include "visualloc/io/atomic_file.h"

namespace visualloc {
namespace io_internal {
namespace {

std::string sizeText(long long w, long long h) { return std::to_string(w) + "x" + std::to_string(h); }

[[noreturn]] void tooLarge(const std::string& path, long long w, long long h) {
  throw InputError(path, 0, "",
                   "image of " + sizeText(w, h) + " pixels is larger than the " + std::to_string(kMaxImagePixels) +
                       "-pixel limit (8192x8192)");
}

// A PNG starts with its 8-byte signature and the IHDR chunk: length, "IHDR",
// width, height (big-endian). Checks the size before decoding.
void checkPngHeader(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  unsigned char h[24] = {};
  if (!in.read(reinterpret_cast<char*>(h), sizeof(h))) return;  // short: let the decoder say it
  static const unsigned char kSignature[8] = {0x89, 'P', 'N', 'G', '\r', '\n', 0x1a, '\n'};
  for (int i = 0; i < 8; ++i)
    if (h[i] != kSignature[i]) return;  // not a PNG
  auto be32 = [&](int at) {
    return (std::uint32_t(h[at]) << 24) | (std::uint32_t(h[at + 1]) << 16) | (std::uint32_t(h[at + 2]) << 8) |
           std::uint32_t(h[at + 3]);
  };
  const long long w = be32(16), hgt = be32(20);
  if (w * hgt > kMaxImagePixels) tooLarge(path, w, hgt);
}

}  // namespace

cv::Mat readImageFile(const std::string& path, ImageRead mode) {
  if (!fileExists(path)) {
    if (directoryExists(path)) throw InputError(path, 0, "", "is a folder, not an image");
    throw InputError(path, 0, "", "image file not found (or not a regular file)");
  }
  checkPngHeader(path);
  cv::Mat m;
  try {
    m = cv::imread(path, cv::IMREAD_UNCHANGED);
  } catch (const cv::Exception& e) {  // OpenCV's own limits (CV_IO_MAX_IMAGE_PIXELS) throw
    throw InputError(path, 0, "", std::string("cannot read the image: ") + e.what());
  }
  if (m.empty()) throw InputError(path, 0, "", "cannot read the image (empty, truncated or not an image)");
  if (static_cast<long long>(m.cols) * m.rows > kMaxImagePixels) tooLarge(path, m.cols, m.rows);
  const int channels = m.channels();
  const char* depth = m.depth() == CV_8U ? "8-bit" : m.depth() == CV_16U ? "16-bit" : "not 8-bit";
  if (mode == ImageRead::kStrict) {
    if (m.depth() != CV_8U)
      throw InputError(path, 0, "", std::string("only 8-bit images are supported, this one is ") + depth +
                                        " (convert it first)");
    // An alpha channel (most screenshots; OpenCV decodes grey + alpha as
    // BGRA too) carries nothing a tag detector reads: it is dropped.
    if (channels == 4) {
      cv::Mat bgr;
      cv::cvtColor(m, bgr, cv::COLOR_BGRA2BGR);
      return bgr;
    }
    if (channels == 2) {  // grey + alpha, should a decoder keep it so
      cv::Mat grey;
      cv::extractChannel(m, grey, 0);
      return grey;
    }
    if (channels != 1 && channels != 3)
      throw InputError(path, 0, "",
                       "expected a grey (1 channel), colour (3 channel) or colour + alpha (4 channel) image, got " +
                           std::to_string(channels) + " channels");
    return m;
  }
  if (m.depth() == CV_16U && channels == 1) {
    double max_value = 0.0;
    cv::minMaxLoc(m, nullptr, &max_value);
    cv::Mat grey;
    m.convertTo(grey, CV_8UC1, max_value > 0.0 ? 255.0 / max_value : 0.0);
    return grey;
  }
  if (m.depth() != CV_8U)
    throw InputError(path, 0, "", std::string("expected an 8-bit image (or 16-bit grey), this one is ") + depth +
                                      " with " + std::to_string(channels) + " channels");
  if (channels == 1) return m;
  cv::Mat grey;
  if (channels == 3) {
    cv::cvtColor(m, grey, cv::COLOR_BGR2GRAY);
  } else if (channels == 4) {
    cv::cvtColor(m, grey, cv::COLOR_BGRA2GRAY);
  } else {
    throw InputError(path, 0, "",
                     "expected a grey, BGR or BGRA image, got " + std::to_string(channels) + " channels");
  }
  return grey;
}

}  // namespace io_internal
}  // namespace visualloc
