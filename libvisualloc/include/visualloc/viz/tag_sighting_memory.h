// What a 3-D view shows about each tag of the map: used by the localizer,
// rejected, or not seen lately. Remembers the last sighting of each tag per
// outcome and lets it fade after a decay time.
//
// Not thread-safe (one display owns one). Times in the core's TimeNs (the
// display passes the wall or ROS clock converted at its edge).
#pragma once

#include <string>
#include <unordered_map>

#include "visualloc/core/tag_id.h"
#include "visualloc/core/time.h"

namespace visualloc {

enum class TagViewState {
  kNotSeen,   // no sighting within the decay time
  kRejected,  // seen, but the localizer did not use it (outlier, high residual, ...)
  kUsed,      // seen and used in a robot-pose measurement
};

class TagSightingMemory {
 public:
  // decay_ns: how long a sighting keeps its colour; <= 0 means forever.
  explicit TagSightingMemory(TimeNs decay_ns = secondsToNs(1.0)) : decay_ns_(decay_ns) {}

  void setDecay(TimeNs decay_ns) { decay_ns_ = decay_ns; }
  TimeNs decay() const { return decay_ns_; }

  // Records that (family, id) was seen at `stamp`, used or not. An older
  // sighting than the one stored for the same outcome changes nothing.
  void record(const std::string& family, int id, bool used, TimeNs stamp);

  // The state at time `now`: kUsed if the tag was used within the decay time
  // (even if some camera rejected it since: the localizer trusted it lately),
  // else kRejected if it was rejected within it, else kNotSeen. Sightings
  // stamped after `now` count as fresh.
  TagViewState state(const std::string& family, int id, TimeNs now) const;

  // The age [ns] of the latest sighting of either kind at `now`, or -1 if never seen.
  TimeNs ageOfLastSighting(const std::string& family, int id, TimeNs now) const;

  void clear() { last_.clear(); }

 private:
  struct Last {
    bool has_used = false, has_rejected = false;
    TimeNs used = 0, rejected = 0;
  };
  bool fresh(TimeNs stamp, TimeNs now) const { return decay_ns_ <= 0 || now - stamp <= decay_ns_; }
  static std::string keyOf(const std::string& family, int id) { return TagId{family, id}.toString(); }

  TimeNs decay_ns_;
  std::unordered_map<std::string, Last> last_;
};

}  // namespace visualloc
