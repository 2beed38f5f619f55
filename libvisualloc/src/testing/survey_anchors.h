// Test support (header-only, tests only): the anchors of a simulated survey.
//
// A user anchors a survey with a few tags whose poses were measured by hand
// (`visualloc survey --anchor`). The tests take them from the simulator's
// truth: the most-seen tags, at least `min_separation_m` apart (anchors close
// together pin the map's rotation badly), at their true poses.
#pragma once

#include <algorithm>
#include <map>
#include <set>
#include <utility>
#include <vector>

#include "visualloc/sim/simulator.h"
#include "visualloc/survey/tag_survey.h"

namespace visualloc::testing {

// Frames (distinct stamps) in which each tag id is seen (one family per scenario).
inline std::map<int, std::set<TimeNs>> framesOfEachTag(const std::vector<Sighting>& sightings) {
  std::map<int, std::set<TimeNs>> frames_of;
  for (const Sighting& s : sightings) frames_of[s.tag_id].insert(s.stamp_ns);
  return frames_of;
}

// Up to `count` anchors: the most-seen tags of `run` (family tag36h11) with
// every pair more than `min_separation_m` apart, at their true poses
// (run.world_tags). Fewer when the run does not have that many.
inline std::vector<SurveyAnchor> mostSeenAnchors(const SimulatedRun& run, std::size_t count = 3,
                                                 double min_separation_m = 8.0) {
  std::vector<std::pair<int, int>> by_count;  // (-frames, id): most seen first, then the lower id
  for (const auto& [id, stamps] : framesOfEachTag(run.sightings)) {
    by_count.push_back({-static_cast<int>(stamps.size()), id});
  }
  std::sort(by_count.begin(), by_count.end());
  std::vector<SurveyAnchor> anchors;
  for (const auto& entry : by_count) {
    const MapTag* t = run.world_tags.find("tag36h11", entry.second);
    if (!t) continue;
    bool far = true;
    for (const SurveyAnchor& a : anchors) {
      far = far && (a.T_map_tag.translation() - t->T_map_tag.translation()).norm() > min_separation_m;
    }
    if (!far) continue;
    SurveyAnchor a;
    a.id = entry.second;
    a.size_m = t->size_m;
    a.T_map_tag = t->T_map_tag;
    anchors.push_back(a);
    if (anchors.size() == count) break;
  }
  return anchors;
}

}  // namespace visualloc::testing
