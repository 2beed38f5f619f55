// map.yaml and rig.yaml (doc/formats.md, "File formats"), strict.
//
// Readers throw InputError naming the file, the 1-based line and the key
// path (e.g. "tags[3].orientation", "cameras[1].camera_matrix[6]") on:
// unknown keys, missing keys, duplicate keys, wrong types, duplicate tag ids
// (within one family), non-unit or zero quaternions (|q| outside 1 +- 1e-3),
// non-positive sizes, NaN or infinite numbers, wrong list lengths (position
// 3, orientation 4, camera_matrix 9), unknown distortion models, wrong
// coefficient counts, duplicate camera names, malformed YAML, an empty file,
// several YAML documents.
//
// map.yaml: frame_id, default_family, default_size, tags are required; per
// tag id, position, orientation are required, family and size fall back to
// the defaults. Ids are >= 0. rig.yaml: base_frame and at least one camera;
// every camera key of doc/formats.md is required. camera_matrix is row-major
// [fx, 0, cx, 0, fy, cy, 0, 0, 1] (exact zeros and one: no skew); image sizes
// are integers in 1..65536; distortion_coefficients: plumb_bob 5 (k1 k2 p1 p2 k3) or 4
// (k3 = 0), equidistant 4, none 0 (model names as parseDistortionModel).
// Names (frame ids, families, camera names) must be non-empty and free of
// whitespace and , " ' / \ # (they end up in CSV fields and folder names).
// Quaternions are normalized on reading.
//
// Writers produce files the readers accept (they re-read their own output
// and throw InputError otherwise), numbers with the fewest digits that read
// back bit-exact, quaternions with w >= 0; save* write atomically.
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
