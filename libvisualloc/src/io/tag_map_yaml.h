// Internal to the core: the map.yaml reader (io/yaml_files.h) with extra
// per-tag keys, for files that are a map plus a few fields per tag (the
// survey's anchors: sigma_m, sigma_deg). Everything else is as strict as
// parseTagMap: any key neither a map key nor in extra_tag_keys is an error
// naming the file, line and key.
#pragma once

#include <cstddef>
#include <functional>
#include <string>
#include <vector>

#include "io/strict_yaml.h"
#include "visualloc/map/tag_map.h"

namespace visualloc::io_internal {

// on_tag(i, keys) is called for tags[i] after it has been read and added to
// the map (tag i of the result), with its mapping, to read the extra keys
// (keys.has(...), keys.get(...)); it may throw through YamlField::fail.
TagMap parseTagMapWithExtraKeys(const std::string& yaml_text, const std::string& source_name,
                                const std::vector<std::string>& extra_tag_keys,
                                const std::function<void(std::size_t, const YamlMapping&)>& on_tag);

}  // namespace visualloc::io_internal
