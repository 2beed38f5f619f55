#include "visualloc/map/tag_map.h"

namespace visualloc {

bool TagMap::add(const MapTag& tag) {
  const auto [it, inserted] = index_.emplace(tag.tagId(), tags_.size());
  if (!inserted) return false;
  tags_.push_back(tag);
  return true;
}

const MapTag* TagMap::find(const TagId& tag) const {
  const auto it = index_.find(tag);
  return it == index_.end() ? nullptr : &tags_[it->second];
}

const MapTag* TagMap::find(const std::string& family, int id) const { return find(TagId{family, id}); }

}  // namespace visualloc
