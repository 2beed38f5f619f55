#include "visualloc/viz/tag_sighting_memory.h"

#include <algorithm>

namespace visualloc {

void TagSightingMemory::record(const std::string& family, int id, bool used, TimeNs stamp) {
  Last& last = last_[keyOf(family, id)];
  if (used) {
    if (!last.has_used || stamp > last.used) last.used = stamp;
    last.has_used = true;
  } else {
    if (!last.has_rejected || stamp > last.rejected) last.rejected = stamp;
    last.has_rejected = true;
  }
}

TagViewState TagSightingMemory::state(const std::string& family, int id, TimeNs now) const {
  const auto it = last_.find(keyOf(family, id));
  if (it == last_.end()) return TagViewState::kNotSeen;
  const Last& last = it->second;
  if (last.has_used && fresh(last.used, now)) return TagViewState::kUsed;
  if (last.has_rejected && fresh(last.rejected, now)) return TagViewState::kRejected;
  return TagViewState::kNotSeen;
}

TimeNs TagSightingMemory::ageOfLastSighting(const std::string& family, int id, TimeNs now) const {
  const auto it = last_.find(keyOf(family, id));
  if (it == last_.end()) return -1;
  const Last& last = it->second;
  TimeNs latest = last.has_used ? last.used : last.rejected;
  if (last.has_used && last.has_rejected) latest = std::max(last.used, last.rejected);
  return std::max<TimeNs>(0, now - latest);
}

}  // namespace visualloc
