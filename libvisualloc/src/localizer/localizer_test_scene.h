// Test support for the localizer's tests (tests only): a wall of six tags
// 6 m ahead, and their exact projections (with pixel noise) as detections.
#pragma once

#include <random>
#include <vector>

#include "testing/synthetic_scene.h"
#include "visualloc/detection/tag_detector.h"

namespace visualloc::testing {

// Tags 0..5 on a wall at x = 6 m, y = -2.5 .. 2.5 m, 1.2 m high.
inline TagMap wallOfSixTags() {
  TagMap map;
  for (int i = 0; i < 6; ++i) map.add(wallTag(i, 6.0, -2.5 + i, 1.2));
  return map;
}

// What camera `cam` of `rig` sees of `map` from T_map_base = truth: every tag
// in view, its corners projected exactly plus 0.3 px of noise from *rng.
inline std::vector<TagDetection> detectionsAt(const TagMap& map, const Rig& rig, int cam, const Pose2& truth,
                                              std::mt19937* rng) {
  std::vector<TagDetection> out;
  for (const auto& tag : map.tags())
    if (const auto px = projectTag(rig, cam, toPose3(truth), tag, 0.3, rng)) {
      TagDetection d;
      d.family = tag.family;
      d.id = tag.id;
      d.corners_px = *px;
      out.push_back(d);
    }
  return out;
}

}  // namespace visualloc::testing
