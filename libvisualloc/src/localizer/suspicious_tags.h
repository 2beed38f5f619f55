// Mapped tags that repeatedly disagree with the others: moved since the map
// was made? (LocalizerStatus::suspicious_tags, the node's diagnostics.) A tag
// is flagged once it was rejected against the others at least 3 times and in
// at least 30 % of the measured images it was in. Keys are "family:id".
// Failure modes: none; counts only grow until clear().
#pragma once

#include <map>
#include <string>
#include <utility>
#include <vector>

namespace visualloc {

class SuspiciousTags {
 public:
  // A mapped tag in an image that gave a measurement.
  void seen(const std::string& key) { ++seen_[key]; }
  // Rejected against the others: an outlier of the joint solve, or a lone
  // tag gated out while the filter was sure of itself.
  void disagreed(const std::string& key) { ++disagreed_[key]; }
  // A relocalization: the rejections before were the filter's fault, not the tags'.
  void clear() { disagreed_.clear(); }
  // The flagged tags with how often each was rejected, by key.
  std::vector<std::pair<std::string, int>> flagged() const;

  static constexpr int kMinRejections = 3;
  static constexpr double kMinShare = 0.3;

 private:
  std::map<std::string, int> disagreed_, seen_;
};

}  // namespace visualloc
