// The timeline of a dataset played into ROS (visualloc_sim_node): every
// odometry sample, ground-truth sample and camera frame, in stamp order, and
// the clock arithmetic of playback at a rate factor. ROS-free.
#pragma once

#include <cstddef>
#include <vector>

#include "visualloc/core/time.h"
#include "visualloc/io/dataset.h"

namespace visualloc_ros {

struct PlaybackEvent {
  enum Kind { kOdometry, kGroundTruth, kFrame };
  visualloc::TimeNs stamp_ns = 0;  // dataset time
  Kind kind = kOdometry;
  std::size_t index = 0;           // into Dataset::odometry / groundtruth / frames
};

// All events with stamp <= first stamp + duration_ns (duration_ns <= 0: all),
// sorted by stamp; at equal stamps odometry first, then ground truth, then
// frames (so that the odometry of an image's instant is out before the image).
std::vector<PlaybackEvent> buildTimeline(const visualloc::Dataset& d, visualloc::TimeNs duration_ns);

// Maps dataset time to wall time at `rate` (> 0): dataset t0 is played at
// wall time wall0_s (seconds, any monotonic clock).
struct PlaybackClock {
  visualloc::TimeNs t0_ns = 0;
  double wall0_s = 0.0;
  double rate = 1.0;
  double wallAt(visualloc::TimeNs t_ns) const { return wall0_s + visualloc::nsToSeconds(t_ns - t0_ns) / rate; }
  // Dataset time reached at wall time w (not before t0).
  visualloc::TimeNs datasetAt(double wall_s) const {
    const double dt = (wall_s - wall0_s) * rate;
    return t0_ns + (dt > 0.0 ? visualloc::secondsToNs(dt) : 0);
  }
};

}  // namespace visualloc_ros
