// The sightings log the node writes on request (service ~log_sightings): one
// row per tag detected, in the sightings.csv format `visualloc calibrate`
// reads (doc/formats.md):
//   stamp_ns,camera,family,tag_id,c0x,c0y,c1x,c1y,c2x,c2y,c3x,c3y
// Raw (distorted) pixels, OpenCV convention, libapriltag corner order.
//
// The file must be sorted by stamp, but the cameras' workers finish images in
// any order; rows are therefore held for `hold_ns` (longer than any image's
// processing lag) and written sorted. A row that arrives after newer rows were
// written (an image that lagged by more than hold_ns) is dropped and counted.
// The odometry log beside it starts with the samples of the last hold_ns
// before start() (kept while not logging), so that it covers the images in
// flight when logging began: `visualloc survey` / `calibrate` interpolate
// the robot pose of every sighting between odometry samples.
// Thread-safe.
#pragma once

#include <cstdio>
#include <deque>
#include <mutex>
#include <utility>
#include <string>
#include <vector>

#include "visualloc/core/sighting.h"
#include "visualloc/core/transform.h"

namespace visualloc_ros {

class SightingsLog {
 public:
  explicit SightingsLog(visualloc::TimeNs hold_ns = 1000000000LL) : hold_ns_(hold_ns) {}
  ~SightingsLog() { stop(); }

  // Opens a new file: `path` itself if it does not exist, else the first free
  // "<stem>_<n><ext>" (an existing log is never overwritten). Returns the path
  // opened, or throws std::runtime_error naming the path and the reason.
  std::string start(const std::string& path);
  // Writes every held row and closes the file (no-op when not logging).
  void stop();
  bool active() const;
  std::string path() const;

  void add(const std::vector<visualloc::Sighting>& rows);
  // One odometry sample (newer than the previous one: the core accepted it);
  // also while not logging (kept for hold_ns, for the next start()).
  void addOdometry(visualloc::TimeNs stamp_ns, const visualloc::Pose3& T_odom_base);
  std::string odometryPath() const;
  // Writes the rows older than the newest stamp minus hold_ns and flushes the file.
  void flush();

  long rowsWritten() const;
  long rowsDropped() const;

 private:
  void writeLocked(bool all);
  void writeOdometryLocked(visualloc::TimeNs stamp_ns, const visualloc::Pose3& T_odom_base);

  const visualloc::TimeNs hold_ns_;
  mutable std::mutex mutex_;
  std::FILE* file_ = nullptr;
  std::FILE* odometry_file_ = nullptr;
  std::string path_, odometry_path_;
  std::vector<visualloc::Sighting> held_;
  std::deque<std::pair<visualloc::TimeNs, visualloc::Pose3>> recent_odometry_;  // the last hold_ns
  visualloc::TimeNs newest_ns_ = 0;
  visualloc::TimeNs last_written_ns_ = 0;
  long written_ = 0;
  long dropped_ = 0;
};

}  // namespace visualloc_ros
