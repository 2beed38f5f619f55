#include "sim_player.h"

#include <algorithm>
#include <limits>

namespace visualloc_ros {

std::vector<PlaybackEvent> buildTimeline(const visualloc::Dataset& d, visualloc::TimeNs duration_ns) {
  std::vector<PlaybackEvent> events;
  events.reserve(d.odometry.size() + d.groundtruth.size() + d.frames.size());
  for (std::size_t i = 0; i < d.odometry.size(); ++i) {
    events.push_back({d.odometry[i].stamp_ns, PlaybackEvent::kOdometry, i});
  }
  for (std::size_t i = 0; i < d.groundtruth.size(); ++i) {
    events.push_back({d.groundtruth[i].stamp_ns, PlaybackEvent::kGroundTruth, i});
  }
  for (std::size_t i = 0; i < d.frames.size(); ++i) {
    events.push_back({d.frames[i].stamp_ns, PlaybackEvent::kFrame, i});
  }
  std::stable_sort(events.begin(), events.end(), [](const PlaybackEvent& a, const PlaybackEvent& b) {
    return a.stamp_ns != b.stamp_ns ? a.stamp_ns < b.stamp_ns : a.kind < b.kind;
  });
  if (duration_ns > 0 && !events.empty()) {
    const visualloc::TimeNs end = events.front().stamp_ns + duration_ns;
    events.erase(std::find_if(events.begin(), events.end(),
                              [end](const PlaybackEvent& e) { return e.stamp_ns > end; }),
                 events.end());
  }
  return events;
}

}  // namespace visualloc_ros
