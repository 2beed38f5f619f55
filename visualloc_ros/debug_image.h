// The debug view of one camera (as the thesis's camera windows): each tag
// outlined (green: used in the measurement, red: rejected, with the reason),
// its id, and its axes (x red, y green, z blue, z out of the tag) projected
// through the camera model from the tag pose; a status line at the top.
#pragma once

#include <opencv2/core.hpp>

#include "visualloc/camera/camera_model.h"
#include "visualloc/localizer/localizer.h"
#include "visualloc/map/tag_map.h"

namespace visualloc_ros {

// Draws on `bgr` (CV_8UC3, the camera's raw image). axis_fraction: axis length
// as a fraction of the tag's size (from the map, or its default size).
void drawDetections(const visualloc::ImageReport& report, const visualloc::CameraModel& camera,
                    const visualloc::TagMap& map, double axis_fraction, cv::Mat* bgr);

}  // namespace visualloc_ros
