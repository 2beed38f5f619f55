// The domain type of a pose at a time: ground truth, odometry, estimates
// (io/csv_files.h reads and writes lists of them as the poses CSV files).
#pragma once

#include "visualloc/core/time.h"
#include "visualloc/core/transform.h"

namespace visualloc {

// A pose at a stamp. Which frames `pose` maps between is the container's
// (e.g. T_map_base for ground truth and estimates, T_odom_base for odometry;
// doc/formats.md); translation in metres.
struct StampedPose {
  TimeNs stamp_ns = 0;  // [ns]
  Pose3 pose = Pose3::Identity();
};

}  // namespace visualloc
