// The identity of a fiducial: its AprilTag family and its id in the family.
// One type for every place that keys, orders or prints tags (the tag map,
// the map reader's duplicate check, ...), spelled one way: "family:id",
// e.g. "tag36h11:7".
#pragma once

#include <cstddef>
#include <functional>
#include <string>
#include <tuple>

namespace visualloc {

struct TagId {
  std::string family = "tag36h11";
  int id = 0;  // >= 0 for a real tag

  // "family:id".
  std::string toString() const;

  // Reads "family:id" (what toString writes). Throws InputError naming
  // `source` (file, line, key as given) and what is wrong: no ':', an empty
  // family, a family with whitespace or a control character, an id that is
  // not a whole decimal number, out of int range, or negative.
  static TagId parse(const std::string& text, const std::string& source_file = "", int source_line = 0,
                     const std::string& source_key = "");

  // Ordered by family, then id.
  friend bool operator<(const TagId& a, const TagId& b) {
    return std::tie(a.family, a.id) < std::tie(b.family, b.id);
  }
  friend bool operator==(const TagId& a, const TagId& b) { return a.id == b.id && a.family == b.family; }
  friend bool operator!=(const TagId& a, const TagId& b) { return !(a == b); }
};

struct TagIdHash {
  std::size_t operator()(const TagId& t) const {
    return std::hash<std::string>()(t.family) * 1000003u ^ std::hash<int>()(t.id);
  }
};

}  // namespace visualloc

namespace std {
template <>
struct hash<visualloc::TagId> : visualloc::TagIdHash {};
}  // namespace std
