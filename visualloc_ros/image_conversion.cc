#include "image_conversion.h"

#include <cv_bridge/cv_bridge.h>
#include <opencv2/imgproc.hpp>
#include <sensor_msgs/image_encodings.h>

namespace visualloc_ros {
namespace enc = sensor_msgs::image_encodings;
namespace {

// Checks that the message's buffer holds what its header claims.
bool checkLayout(const sensor_msgs::Image& msg, int bytes_per_pixel, std::string* error) {
  if (msg.width == 0 || msg.height == 0) {
    *error = "zero-size image (" + std::to_string(msg.width) + "x" + std::to_string(msg.height) + ")";
    return false;
  }
  const uint64_t row_bytes = static_cast<uint64_t>(msg.width) * bytes_per_pixel;
  if (msg.step < row_bytes) {
    *error = "step " + std::to_string(msg.step) + " is less than width*" +
             std::to_string(bytes_per_pixel) + " = " + std::to_string(row_bytes);
    return false;
  }
  const uint64_t needed = static_cast<uint64_t>(msg.step) * msg.height;
  if (msg.data.size() < needed) {
    *error = "truncated image: data holds " + std::to_string(msg.data.size()) +
             " bytes, step*height needs " + std::to_string(needed);
    return false;
  }
  return true;
}

cv::Mat wrap(const sensor_msgs::Image& msg, int cv_type) {
  return cv::Mat(static_cast<int>(msg.height), static_cast<int>(msg.width), cv_type,
                 const_cast<uint8_t*>(msg.data.data()), msg.step);
}

}  // namespace

bool toGreyImage(const sensor_msgs::Image& msg, cv::Mat* grey, std::string* error) {
  const std::string& e = msg.encoding;
  if (e == enc::MONO8 || e == enc::TYPE_8UC1) {
    if (!checkLayout(msg, 1, error)) return false;
    *grey = wrap(msg, CV_8UC1);
    return true;
  }
  if (e == enc::BGR8 || e == enc::RGB8 || e == enc::TYPE_8UC3) {
    if (!checkLayout(msg, 3, error)) return false;
    cv::cvtColor(wrap(msg, CV_8UC3), *grey, e == enc::RGB8 ? cv::COLOR_RGB2GRAY : cv::COLOR_BGR2GRAY);
    return true;
  }
  if (e == enc::BGRA8 || e == enc::RGBA8 || e == enc::TYPE_8UC4) {
    if (!checkLayout(msg, 4, error)) return false;
    cv::cvtColor(wrap(msg, CV_8UC4), *grey, e == enc::RGBA8 ? cv::COLOR_RGBA2GRAY : cv::COLOR_BGRA2GRAY);
    return true;
  }
  if (e == enc::MONO16 || e == enc::TYPE_16UC1) {
    if (!checkLayout(msg, 2, error)) return false;
    cv::Mat m16 = wrap(msg, CV_16UC1);
    cv::Mat native;
    if (msg.is_bigendian) {  // byte-swap into host order (the host is little-endian)
      native.create(m16.size(), CV_16UC1);
      for (int r = 0; r < m16.rows; ++r) {
        const uint16_t* src = m16.ptr<uint16_t>(r);
        uint16_t* dst = native.ptr<uint16_t>(r);
        for (int c = 0; c < m16.cols; ++c) dst[c] = static_cast<uint16_t>((src[c] >> 8) | (src[c] << 8));
      }
    } else {
      native = m16;
    }
    double max_value = 0.0;
    cv::minMaxLoc(native, nullptr, &max_value);
    native.convertTo(*grey, CV_8UC1, max_value > 0.0 ? 255.0 / max_value : 0.0);
    return true;
  }
  // Everything else: let cv_bridge try (Bayer patterns, YUV 4:2:2, ...). Its
  // converters trust the layout, so check it first with the encoding's size.
  int bytes_per_pixel = 0;
  try {
    bytes_per_pixel = enc::numChannels(e) * enc::bitDepth(e) / 8;
  } catch (const std::exception&) {
    bytes_per_pixel = 0;
  }
  if (e == enc::YUV422) bytes_per_pixel = 2;
  if (bytes_per_pixel <= 0) {
    *error = "unsupported encoding '" + e + "'";
    return false;
  }
  if (!checkLayout(msg, bytes_per_pixel, error)) return false;
  try {
    cv_bridge::CvImageConstPtr cv = cv_bridge::toCvCopy(msg, enc::MONO8);
    *grey = cv->image;
    return true;
  } catch (const std::exception& ex) {
    *error = "unsupported encoding '" + e + "' (" + ex.what() + ")";
    return false;
  }
}

cv::Mat toBgrForDrawing(const cv::Mat& grey) {
  cv::Mat bgr;
  cv::cvtColor(grey, bgr, cv::COLOR_GRAY2BGR);
  return bgr;
}

}  // namespace visualloc_ros
