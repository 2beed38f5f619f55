#include "visualloc/map/tag_map.h"

namespace visualloc {

std::string TagMap::keyOf(const std::string& family, int id) { return family + "#" + std::to_string(id); }

bool TagMap::add(const MapTag& tag) {
  const auto [it, inserted] = index_.emplace(keyOf(tag.family, tag.id), tags_.size());
  if (!inserted) return false;
  tags_.push_back(tag);
  return true;
}

const MapTag* TagMap::find(const std::string& family, int id) const {
  const auto it = index_.find(keyOf(family, id));
  return it == index_.end() ? nullptr : &tags_[it->second];
}

}  // namespace visualloc
