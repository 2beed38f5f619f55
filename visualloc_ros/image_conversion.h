// sensor_msgs/Image -> an 8-bit grey cv::Mat for the detector, tolerant of
// what real drivers publish and never crashing on a malformed message.
//   mono8 / 8UC1                 used as is (no copy: shares the message's memory)
//   bgr8 rgb8 bgra8 rgba8 8UC3   converted to grey (8UC3 taken as BGR)
//   mono16 / 16UC1               scaled linearly so that the image's maximum is 255
//                                (drivers put 10, 12 or 16 significant bits in it)
//   bayer_*8, yuv422, ...        whatever cv_bridge can turn into mono8
// Anything else, and a message whose width, height, step and data size do not
// agree (zero size, truncated data), is refused with a reason.
#pragma once

#include <string>

#include <opencv2/core.hpp>
#include <sensor_msgs/Image.h>

namespace visualloc_ros {

// On success *grey is CV_8UC1, msg's width x height, and may point into
// msg.data: keep the message alive while using it. On failure returns false and
// *error says why ("zero-size image", "data holds 100 bytes, step*height needs ...",
// "unsupported encoding 'foo'").
bool toGreyImage(const sensor_msgs::Image& msg, cv::Mat* grey, std::string* error);

// A BGR copy of a grey image for drawing on.
cv::Mat toBgrForDrawing(const cv::Mat& grey);

}  // namespace visualloc_ros
