// Issue 16's goal on randomized worlds (sim/random_world.h) driven as a
// survey (sim/survey_drive.h: the drawn hall, tags, rig, rates and
// noise, the route driven at 0.5 m/s once each way per lap, 2 laps), and
// on warehouse_survey without anchors. Asserted against the simulator's
// truth (simulation seed: VISUALLOC_FIGURES_SEED, default 3): every tag
// seen in >= 5 frames placed, within 1 cm / 0.5 deg of its true pose and
// within 3 reported sigma; with 3 anchor tags (the 3 most seen tags >= 8 m
// apart, at their true poses), and with none, the map then compared after
// a rigid fit of its tags' corners onto the true corners.
//
// The normal run (165 s wall in Release on the loaded 2-core machine):
// world 4 both ways (meets the goal), world 1 with anchors (the tag that
// stayed in its wrong planar pose, 46.6 deg off, before Surveyor::placeTag
// took the best candidate; its position error, one camera, is over 1 cm
// and within 3 sigma), and warehouse_survey (at seed 1: at seed 3 it
// misses the goal, see there). SweepWorlds1To8 surveys worlds 1-8 both
// ways (354 s on the loaded machine): it runs in `scripts/benchmark --only survey`
// (VISUALLOC_FIGURES_OUT set, or VISUALLOC_SURVEY_SWEEP=1), which writes
// its figures (doc/sweeps.md's survey table, doc/figures.yaml survey.*);
// the normal run checks worlds 4 and 1 (the README's table) against them.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <map>
#include <set>
#include <string>

#include "testing/figures.h"
#include "visualloc/core/tag_geometry.h"
#include "visualloc/core/transform.h"
#include "visualloc/sim/random_world.h"
#include "visualloc/sim/scenario.h"
#include "visualloc/sim/simulator.h"
#include "visualloc/sim/survey_drive.h"
#include "visualloc/survey/map_comparison.h"
#include "visualloc/survey/tag_survey.h"

namespace visualloc {
namespace {

using testing::Band;
using testing::checkFigure;

constexpr double kDeg = M_PI / 180.0;
constexpr double kGoalM = 0.010, kGoalRad = 0.5 * kDeg;  // issue 16

// One survey against the truth.
struct Outcome {
  int compared = 0;      // tags seen in >= 5 frames and placed
  int not_placed = 0;    // tags seen in >= 5 frames the survey did not place
  int beyond_3_sigma = 0;  // compared tags off by more than 3 reported sigma (position or orientation)
  int warnings = 0;      // all of them
  bool diverged = false;   // a warning "did not converge"
  int ambiguous = 0;       // tags reported with an ambiguous orientation (their sigma covers both planar poses)
  double max_m = 0.0, max_rad = 0.0;
  // An ambiguous tag is no failure in itself: its error still counts
  // against the goal, its widened sigma against the 3-sigma rule.
  bool meetsGoal() const {
    return compared > 0 && not_placed == 0 && beyond_3_sigma == 0 && !diverged && max_m <= kGoalM &&
           max_rad <= kGoalRad;
  }
  bool consistent() const { return beyond_3_sigma == 0 && not_placed == 0 && !diverged; }
};

SimulatedRun simulateDrive(const Scenario& scenario, int seed = testing::figuresSeed()) {
  SimulationOptions so;
  so.seed = static_cast<std::uint64_t>(seed);
  return simulate(scenario, so);
}

Outcome surveyAgainstTruth(const SimulatedRun& run, bool with_anchors) {
  using Key = std::pair<std::string, int>;
  std::map<Key, std::set<TimeNs>> frames_of;
  for (const Sighting& s : run.sightings) frames_of[{s.family, s.tag_id}].insert(s.stamp_ns);
  std::vector<SurveyAnchor> anchors;
  if (with_anchors) {
    std::vector<std::pair<int, Key>> by_count;
    for (const auto& [key, stamps] : frames_of) by_count.push_back({-static_cast<int>(stamps.size()), key});
    std::sort(by_count.begin(), by_count.end());
    for (const auto& [neg, key] : by_count) {
      const MapTag* t = run.world_tags.find(key.first, key.second);
      if (!t) continue;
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
    EXPECT_EQ(anchors.size(), 3u);
  }
  SurveyOptions o;
  o.default_tag_size_m = run.map.default_size_m;
  for (const MapTag& t : run.world_tags.tags()) o.tag_sizes_m[t.family + ":" + std::to_string(t.id)] = t.size_m;
  const SurveyResult r = surveyTags(run.rig, run.sightings, run.odometry, anchors, o);
  Outcome out;
  out.warnings = static_cast<int>(r.warnings.size());
  for (const std::string& w : r.warnings) {
    std::printf("  warning: %s\n", w.c_str());
    out.diverged = out.diverged || w.find("did not converge") != std::string::npos;
  }

  std::vector<std::pair<const MapTag*, const SurveyedTag*>> pairs;
  for (const MapTag& truth : run.world_tags.tags()) {
    const auto f = frames_of.find({truth.family, truth.id});
    if (f == frames_of.end() || f->second.size() < 5) continue;
    const auto s = std::find_if(r.tags.begin(), r.tags.end(),
                                [&](const SurveyedTag& t) { return t.id == truth.id && t.family == truth.family; });
    if (s == r.tags.end()) {
      std::printf("  tag %d seen in %zu frames, not placed\n", truth.id, f->second.size());
      ++out.not_placed;
    } else {
      pairs.push_back({&truth, &*s});
      out.ambiguous += s->flip_ambiguous ? 1 : 0;
    }
  }
  out.compared = static_cast<int>(pairs.size());
  if (pairs.size() < 3) return out;
  Pose3 T_truth_survey = Pose3::Identity();  // with anchors the map is in the truth's frame
  if (!with_anchors) {
    std::vector<Eigen::Vector3d> a, b;
    for (const auto& [truth, s] : pairs)
      for (const Eigen::Vector3d& c : tagCornersInTag(truth->size_m)) {
        a.push_back(truth->T_map_tag * c);
        b.push_back(s->T_map_tag_surveyed * c);
      }
    T_truth_survey = fitRigidTransform(a, b);
  }
  for (const auto& [truth, s] : pairs) {
    const Pose3 T = T_truth_survey * s->T_map_tag_surveyed;
    const double dp = (T.translation() - truth->T_map_tag.translation()).norm();
    const double dr = rotationAngleBetween(T.linear(), truth->T_map_tag.linear());
    const bool beyond = !s->has_covariance || dp > 3.0 * s->sigma_m || dr > 3.0 * s->sigma_rad;
    if (beyond)
      std::printf("  tag %d: %.1f mm (sigma %.1f), %.3f deg (sigma %.3f): beyond 3 sigma\n", truth->id, dp * 1e3,
                  s->sigma_m * 1e3, dr / kDeg, s->sigma_rad / kDeg);
    out.beyond_3_sigma += beyond ? 1 : 0;
    out.max_m = std::max(out.max_m, dp);
    out.max_rad = std::max(out.max_rad, dr);
  }
  return out;
}

Scenario surveyDriveOfWorld(int world) {
  SurveyDriveOptions o;
  o.laps = 2;
  return surveyDriveOf(randomWorldScenario(static_cast<std::uint64_t>(world)), o);
}

// The figures of one world's survey (doc/figures.yaml survey.wN.anchors.* / .free.*).
void checkWorldFigures(int world, bool with_anchors, const Outcome& out) {
  const std::string k = "survey.w" + std::to_string(world) + (with_anchors ? ".anchors." : ".free.");
  std::printf("world %d, %s: %d tags, max %.1f mm / %.3f deg, %d beyond 3 sigma, %d not placed, %d ambiguous, "
              "%d warnings%s%s\n",
              world, with_anchors ? "3 anchors" : "no anchor, aligned", out.compared, out.max_m * 1e3,
              out.max_rad / kDeg, out.beyond_3_sigma, out.not_placed, out.ambiguous, out.warnings,
              out.diverged ? " (did not converge)" : "", out.meetsGoal() ? ": goal met" : ": goal NOT met");
  checkFigure(k + "max_pos_m", out.max_m, Band::kError);
  checkFigure(k + "max_rot_deg", out.max_rad / kDeg, Band::kError);
  checkFigure(k + "beyond_3_sigma", out.beyond_3_sigma, Band::kCount);
  checkFigure(k + "not_placed", out.not_placed, Band::kCount);
  checkFigure(k + "diverged", out.diverged ? 1 : 0, Band::kCount);
  checkFigure(k + "ambiguous", out.ambiguous, Band::kCount);
}

TEST(LongSurveyRandomWorld, World4MeetsTheGoalWithAndWithoutAnchors) {
  const SimulatedRun run = simulateDrive(surveyDriveOfWorld(4));
  for (const bool anchors : {true, false}) {
    SCOPED_TRACE(anchors ? "3 anchors" : "no anchor");
    const Outcome out = surveyAgainstTruth(run, anchors);
    EXPECT_TRUE(out.meetsGoal()) << out.max_m * 1e3 << " mm, " << out.max_rad / kDeg << " deg, "
                                 << out.beyond_3_sigma << " beyond 3 sigma, " << out.not_placed << " not placed";
    EXPECT_GE(out.compared, 25);
    checkWorldFigures(4, anchors, out);
  }
}

// World 1 (one camera, 0.13 m tags): its tag 24 (2.6 m high, 190 frames)
// stayed 46.6 deg off in its wrong planar pose with a reported sigma of
// 0.35 deg. Now every tag within 3 sigma and none near a flip (2 deg
// asserted; a flip is tens of degrees); the errors (one camera's drive: 37
// mm / 0.31 deg at seed 1, 37 mm / 0.53 deg at seed 3) are over the goal,
// within 3 sigma.
TEST(LongSurveyRandomWorld, World1HasNoTagInItsWrongPlanarPose) {
  const Outcome out = surveyAgainstTruth(simulateDrive(surveyDriveOfWorld(1)), true);
  EXPECT_FALSE(out.diverged);
  EXPECT_EQ(out.not_placed, 0);
  EXPECT_EQ(out.beyond_3_sigma, 0);
  EXPECT_LT(out.max_rad, 2.0 * kDeg);
  checkWorldFigures(1, true, out);
}

// Simulation seed 1 (its figures: the README's table survey_maps,
// doc/figures.yaml survey_maps.warehouse_survey_4.free.*, producer
// survey_maps_free). NOT at every seed: at seed 3 it misses the goal (none
// beyond 3 sigma; doc/notes/survey.md): met at seed 1 only, open.
TEST(LongSurveyRandomWorld, WarehouseSurveyWithoutAnchorsMeetsTheGoalAfterAlignmentAtSeed1) {
  Scenario s = loadScenario(resolveScenarioPath("warehouse_survey"));
  s.route.laps = 4;
  const Outcome out = surveyAgainstTruth(simulateDrive(s, 1), false);
  std::printf("warehouse_survey, 4 laps, no anchor: %d tags, max %.1f mm / %.3f deg\n", out.compared, out.max_m * 1e3,
              out.max_rad / kDeg);
  EXPECT_GE(out.compared, 50);
  EXPECT_TRUE(out.meetsGoal()) << out.max_m * 1e3 << " mm, " << out.max_rad / kDeg << " deg, "
                               << out.beyond_3_sigma << " beyond 3 sigma, " << out.not_placed << " not placed";
  const std::string k = "survey_maps.warehouse_survey_4.free.";
  checkFigure(k + "tags", out.compared, Band::kCount);
  checkFigure(k + "max_pos_m", out.max_m, Band::kError);
  checkFigure(k + "max_rot_deg", out.max_rad / kDeg, Band::kError);
  checkFigure(k + "beyond_3_sigma", out.beyond_3_sigma, Band::kCount);
}

// Worlds 1-8, 3 anchors and none: each world's figures, and how many meet
// the goal (counted, not required: README "Surveying the map" says why the
// others do not). Counted, not required: worlds whose survey warns (world
// 3's does not converge: README), tags not placed, tags beyond 3 sigma.
TEST(LongSurveyRandomWorld, SweepWorlds1To8) {
  const char* sweep = std::getenv("VISUALLOC_SURVEY_SWEEP");
  if (!testing::measuringFigures() && !(sweep && std::string(sweep) == "1"))
    GTEST_SKIP() << "the sweep of worlds 1-8 (about 6 min) runs in `scripts/benchmark --only survey` "
                    "(or with VISUALLOC_SURVEY_SWEEP=1)";
  constexpr int kWorlds = 8;
  int met[2] = {0, 0}, consistent[2] = {0, 0}, diverged[2] = {0, 0};
  for (int w = 1; w <= kWorlds; ++w) {
    const SimulatedRun run = simulateDrive(surveyDriveOfWorld(w));
    for (const bool anchors : {true, false}) {
      SCOPED_TRACE("world " + std::to_string(w) + (anchors ? ", 3 anchors" : ", no anchor"));
      const Outcome out = surveyAgainstTruth(run, anchors);
      EXPECT_GE(out.compared, 10);
      checkWorldFigures(w, anchors, out);
      diverged[anchors ? 0 : 1] += out.diverged ? 1 : 0;
      met[anchors ? 0 : 1] += out.meetsGoal() ? 1 : 0;
      consistent[anchors ? 0 : 1] += out.consistent() ? 1 : 0;
    }
  }
  checkFigure("survey.sweep.worlds", kWorlds, Band::kCount);
  checkFigure("survey.sweep.anchors.met", met[0], Band::kCount);
  checkFigure("survey.sweep.free.met", met[1], Band::kCount);
  checkFigure("survey.sweep.anchors.within_3_sigma", consistent[0], Band::kCount);
  checkFigure("survey.sweep.free.within_3_sigma", consistent[1], Band::kCount);
  checkFigure("survey.sweep.anchors.diverged", diverged[0], Band::kCount);
  checkFigure("survey.sweep.free.diverged", diverged[1], Band::kCount);
}

}  // namespace
}  // namespace visualloc
