// Issue 16's goal on randomized worlds (sim/random_world.h) driven as a
// survey (sim/survey_drive.h: the drawn hall, tags, rig, rates and
// noise, the route driven at 0.5 m/s once each way per lap, 2 laps), and
// on warehouse_survey without anchors. Asserted against the simulator's
// truth: every tag seen in >= 5 frames placed, within 1 cm / 0.5 deg of its
// true pose and within 3 reported sigma; with 3 anchor tags (the 3 most
// seen tags >= 8 m apart, at their true poses), and with none, the map then
// compared after a rigid fit of its tags' corners onto the true corners.
//
// Measured (`visualloc bench survey --random-world N --survey-drive
// [--no-anchors]`, README "Surveying the map"): world 4 max 1.6 mm / 0.08
// deg both ways; warehouse_survey 4 laps without anchors 9.6 mm / 0.17 deg.
// The other worlds of 1..6 do NOT reach 1 cm on this drive (README): worlds
// 2 and 5 (one camera each) are limited by what their rigs see (within 3
// sigma: the sigmas say so); here world 2 is asserted within 3 sigma only.
// Worlds 1, 3, 6 miss by survey faults, open (README). 67-210 s in Release
// on the loaded 2-core machine (hence long_).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>
#include <set>
#include <string>

#include "visualloc/core/tag_geometry.h"
#include "visualloc/core/transform.h"
#include "visualloc/sim/random_world.h"
#include "visualloc/sim/scenario.h"
#include "visualloc/sim/simulator.h"
#include "visualloc/survey/map_comparison.h"
#include "visualloc/sim/survey_drive.h"
#include "visualloc/survey/tag_survey.h"

namespace visualloc {
namespace {

constexpr double kDeg = M_PI / 180.0;

struct Goal {
  bool anchors;
  double max_m, max_rad;  // <= 0: not asserted (only placed and within 3 sigma)
};

void surveyAgainstTruth(const Scenario& scenario, const Goal& g) {
  SCOPED_TRACE(scenario.name + (g.anchors ? ", 3 anchors" : ", no anchor"));
  SimulationOptions so;
  so.seed = 1;
  const SimulatedRun run = simulate(scenario, so);
  using Key = std::pair<std::string, int>;
  std::map<Key, std::set<TimeNs>> frames_of;
  for (const Sighting& s : run.sightings) frames_of[{s.family, s.tag_id}].insert(s.stamp_ns);
  std::vector<SurveyAnchor> anchors;
  if (g.anchors) {
    std::vector<std::pair<int, Key>> by_count;
    for (const auto& [key, stamps] : frames_of) by_count.push_back({-static_cast<int>(stamps.size()), key});
    std::sort(by_count.begin(), by_count.end());
    for (const auto& [neg, key] : by_count) {
      const MapTag* t = run.world_tags.find(key.first, key.second);
      ASSERT_TRUE(t);
      bool far = true;
      for (const SurveyAnchor& a : anchors) far = far && (a.T_map_tag.translation() - t->T_map_tag.translation()).norm() > 8.0;
      if (!far) continue;
      SurveyAnchor a;
      a.family = t->family;
      a.id = t->id;
      a.size_m = t->size_m;
      a.T_map_tag = t->T_map_tag;
      anchors.push_back(a);
      if (anchors.size() == 3) break;
    }
    ASSERT_EQ(anchors.size(), 3u);
  }
  SurveyOptions o;
  o.default_tag_size_m = run.map.default_size_m;
  for (const MapTag& t : run.world_tags.tags()) o.tag_sizes_m[t.family + ":" + std::to_string(t.id)] = t.size_m;
  const SurveyResult r = surveyTags(run.rig, run.sightings, run.odometry, anchors, o);
  for (const std::string& w : r.warnings) ADD_FAILURE() << "warning: " << w;  // e.g. "did not converge"

  std::vector<std::pair<const MapTag*, const SurveyedTag*>> pairs;
  for (const MapTag& truth : run.world_tags.tags()) {
    const auto f = frames_of.find({truth.family, truth.id});
    if (f == frames_of.end() || f->second.size() < 5) continue;
    const auto s = std::find_if(r.tags.begin(), r.tags.end(),
                                [&](const SurveyedTag& t) { return t.id == truth.id && t.family == truth.family; });
    EXPECT_NE(s, r.tags.end()) << "tag " << truth.id << " seen in " << f->second.size() << " frames, not placed";
    if (s != r.tags.end()) pairs.push_back({&truth, &*s});
  }
  ASSERT_GE(pairs.size(), 10u);
  Pose3 T_truth_survey = Pose3::Identity();  // with anchors the map is in the truth's frame
  if (!g.anchors) {
    std::vector<Eigen::Vector3d> a, b;
    for (const auto& [truth, s] : pairs)
      for (const Eigen::Vector3d& c : tagCornersInTag(truth->size_m)) {
        a.push_back(truth->T_map_tag * c);
        b.push_back(s->T_map_tag_surveyed * c);
      }
    T_truth_survey = fitRigidTransform(a, b);
  }
  double max_m = 0.0, max_rad = 0.0;
  for (const auto& [truth, s] : pairs) {
    const Pose3 T = T_truth_survey * s->T_map_tag_surveyed;
    const double dp = (T.translation() - truth->T_map_tag.translation()).norm();
    const double dr = rotationAngleBetween(T.linear(), truth->T_map_tag.linear());
    ASSERT_TRUE(s->has_covariance) << "tag " << truth->id;
    EXPECT_LE(dp, 3.0 * s->sigma_m) << "tag " << truth->id << ": " << dp * 1e3 << " mm, sigma " << s->sigma_m * 1e3;
    EXPECT_LE(dr, 3.0 * s->sigma_rad) << "tag " << truth->id << ": " << dr / kDeg << " deg, sigma " << s->sigma_rad / kDeg;
    max_m = std::max(max_m, dp);
    max_rad = std::max(max_rad, dr);
  }
  std::printf("%s, %s: %zu tags, max %.1f mm / %.3f deg\n", scenario.name.c_str(), g.anchors ? "3 anchors" : "no anchor",
              pairs.size(), max_m * 1e3, max_rad / kDeg);
  if (g.max_m > 0.0) {
    EXPECT_LT(max_m, g.max_m);
    EXPECT_LT(max_rad, g.max_rad);
  }
}

Scenario surveyDriveOfWorld(std::uint64_t seed) {
  SurveyDriveOptions o;
  o.laps = 2;
  return surveyDriveOf(randomWorldScenario(seed), o);
}

TEST(LongSurveyRandomWorld, World4WithThreeAnchorsMeetsTheGoal) {
  surveyAgainstTruth(surveyDriveOfWorld(4), {true, 0.010, 0.5 * kDeg});
}

TEST(LongSurveyRandomWorld, World4WithoutAnchorsMeetsTheGoalAfterAlignment) {
  surveyAgainstTruth(surveyDriveOfWorld(4), {false, 0.010, 0.5 * kDeg});
}

// World 2 (one backward camera, 68 deg hfov): 31 mm / 1.4 deg, NOT the
// goal; asserted: every tag placed and within 3 reported sigma.
TEST(LongSurveyRandomWorld, World2IsWithinItsReportedSigma) {
  surveyAgainstTruth(surveyDriveOfWorld(2), {true, 0.0, 0.0});
}

TEST(LongSurveyRandomWorld, WarehouseSurveyWithoutAnchorsMeetsTheGoalAfterAlignment) {
  Scenario s = loadScenario(resolveScenarioPath("warehouse_survey"));
  s.route.laps = 4;
  surveyAgainstTruth(s, {false, 0.010, 0.5 * kDeg});
}

}  // namespace
}  // namespace visualloc
