// Reading image files for detection (internal to the core and its tools;
// OpenCV types, so not a public header).
//
// One place for what an image file may be: a regular file that OpenCV
// decodes, at most kMaxImagePixels pixels (a PNG's size is checked in its
// header before anything is decoded, so that a 20000 x 20000 file costs
// nothing), 8-bit with 1 or 3 channels (an alpha channel is dropped: grey +
// alpha and BGRA are read as grey and BGR). Everything else throws InputError
// naming the path and what is wrong, never a crash, a silent conversion that
// loses the signal, or gigabytes of memory.
#pragma once

#include <string>

#include <opencv2/core.hpp>

namespace visualloc {
namespace io_internal {

// 64 Mpixel (8192 x 8192): far above any camera a robot localizes with,
// far below what exhausts memory in libapriltag (~20 bytes a pixel).
constexpr long long kMaxImagePixels = 8192LL * 8192LL;

enum class ImageRead {
  // As stored, less its alpha: 8-bit, 1 (grey) or 3 (BGR) channels, from
  // files of 1, 2 (grey + alpha), 3 or 4 (BGRA) channels; 16-bit is an
  // error (`visualloc detect`: the user sees what it ran on).
  kStrict,
  // Grey for detection: 8-bit BGR and BGRA are converted to grey; a 16-bit
  // grey image is scaled so that its brightest pixel is 255 (as the node
  // does with mono16); 2 channels and other depths are errors.
  kGrey,
};

cv::Mat readImageFile(const std::string& path, ImageRead mode);

}  // namespace io_internal
}  // namespace visualloc
