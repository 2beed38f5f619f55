#include "localizer/suspicious_tags.h"

#include <algorithm>

namespace visualloc {

std::vector<std::pair<std::string, int>> SuspiciousTags::flagged() const {
  std::vector<std::pair<std::string, int>> out;
  for (const auto& [key, n] : disagreed_) {
    const auto it = seen_.find(key);
    // A lone tag gated out is rejected without being counted as seen.
    const int seen = it == seen_.end() ? n : std::max(n, it->second);
    if (n >= kMinRejections && n >= kMinShare * seen) out.emplace_back(key, n);
  }
  return out;
}

}  // namespace visualloc
