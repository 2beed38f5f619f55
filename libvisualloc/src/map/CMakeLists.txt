# map: the tags and where they hang.
target_sources(visualloc_core PRIVATE tag_map.cc)
