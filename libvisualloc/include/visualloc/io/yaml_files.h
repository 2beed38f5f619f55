// map.yaml and rig.yaml (design.md, "File formats"), strict.
//
// Readers throw InputError naming the file, the line and the key on: unknown
// keys, missing keys, wrong types, duplicate tag ids, non-unit or zero
// quaternions (|q| outside 1 +- 1e-3), non-positive sizes, NaN or infinite
// numbers, wrong list lengths, unknown distortion models, malformed YAML.
// Writers produce files the readers accept (round trip) and write atomically.
#pragma once

#include <string>

#include "visualloc/camera/rig.h"
#include "visualloc/map/tag_map.h"

namespace visualloc {

TagMap loadTagMap(const std::string& path);
// `source_name` is what errors call the text (e.g. a path).
TagMap parseTagMap(const std::string& yaml_text, const std::string& source_name);
void saveTagMap(const TagMap& map, const std::string& path);
std::string tagMapToYaml(const TagMap& map);

Rig loadRig(const std::string& path);
Rig parseRig(const std::string& yaml_text, const std::string& source_name);
void saveRig(const Rig& rig, const std::string& path);
std::string rigToYaml(const Rig& rig);

}  // namespace visualloc
