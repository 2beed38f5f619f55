// The map of fiducials: where each tag hangs in the building.
//
// A tag is identified by (family, id) (core/tag_id.h). T_map_tag places the tag frame
// (core/tag_geometry.h) in the map frame; size_m is its black-border edge.
#pragma once

#include <string>
#include <unordered_map>
#include <vector>

#include "visualloc/core/tag_id.h"
#include "visualloc/core/transform.h"

namespace visualloc {

struct MapTag {
  int id = 0;
  std::string family = "tag36h11";
  double size_m = 0.0;
  Pose3 T_map_tag = Pose3::Identity();

  TagId tagId() const { return TagId{family, id}; }
};

class TagMap {
 public:
  std::string frame_id = "map";
  std::string default_family = "tag36h11";
  double default_size_m = 0.2;

  // Adds a tag; returns false (and adds nothing) if (family, id) is taken.
  bool add(const MapTag& tag);
  // The tag, or nullptr if the map has none with this family and id. O(1).
  const MapTag* find(const std::string& family, int id) const;
  const MapTag* find(const TagId& tag) const;
  const std::vector<MapTag>& tags() const { return tags_; }
  // Replaces the pose of an existing tag (used by map refinement).
  void setPose(std::size_t index, const Pose3& T_map_tag) { tags_[index].T_map_tag = T_map_tag; }
  std::size_t size() const { return tags_.size(); }

 private:
  std::vector<MapTag> tags_;
  std::unordered_map<TagId, std::size_t> index_;  // into tags_
};

}  // namespace visualloc
