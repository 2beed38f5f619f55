// ros::Time <-> the core's time (integer nanoseconds, core/time.h): the one
// place the node converts stamps. ROS stamps are unsigned; the core's are
// signed 64-bit, so every stamp ROS can express fits (until year 2262).
#pragma once

#include <ros/time.h>

#include "visualloc/core/time.h"

namespace visualloc_ros {

inline visualloc::TimeNs toTimeNs(const ros::Time& t) {
  return static_cast<visualloc::TimeNs>(t.toNSec());
}

// Negative stamps (never produced by the node) clamp to ros::Time(0).
inline ros::Time toRosTime(visualloc::TimeNs t_ns) {
  ros::Time t;
  t.fromNSec(t_ns > 0 ? static_cast<uint64_t>(t_ns) : 0u);
  return t;
}

}  // namespace visualloc_ros
