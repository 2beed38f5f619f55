// The survey against the simulator's truth (the tags' real poses): a drive
// around the warehouse with 3 anchor tags, the same without anchors (then
// only the shape can be checked: after a rigid alignment), and a survey
// update against a stale map in which one tag has moved (false_positives).
// Their figures are rows of the README's table survey_maps (doc/figures.yaml
// survey_maps.warehouse_loop_100s.*, survey_maps.false_positives.*, producer
// survey_maps_short of scripts/benchmark): checked against it here
// (testing/figures.h). Simulation seed 1 (fixed).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>
#include <set>
#include <string>

#include "testing/figures.h"
#include "visualloc/sim/scenario.h"
#include "visualloc/sim/simulator.h"
#include "visualloc/survey/map_comparison.h"
#include "visualloc/survey/tag_survey.h"

namespace visualloc {
namespace {

using testing::Band;
using testing::checkFigure;

constexpr double kDeg = M_PI / 180.0;
constexpr double kDriveS = 100.0;  // one lap and a bit: the loop closes once

SimulatedRun simulateScenario(const std::string& name, double duration_s) {
  SimulationOptions o;
  o.seed = 1;
  o.duration_s = duration_s;
  return simulate(loadScenario(resolveScenarioPath(name)), o);
}

// Frames (distinct stamps) each tag is seen in.
std::map<int, int> framesPerTag(const std::vector<Sighting>& sightings) {
  std::map<int, std::set<TimeNs>> f;
  for (const Sighting& s : sightings) f[s.tag_id].insert(s.stamp_ns);
  std::map<int, int> n;
  for (const auto& [id, stamps] : f) n[id] = static_cast<int>(stamps.size());
  return n;
}

// Three well-seen anchors at least 8 m apart, from the truth.
std::vector<SurveyAnchor> pickAnchors(const SimulatedRun& run) {
  const std::map<int, int> seen = framesPerTag(run.sightings);
  std::vector<std::pair<int, int>> by_count;
  for (const auto& [id, n] : seen)
    if (run.world_tags.find("tag36h11", id)) by_count.push_back({-n, id});
  std::sort(by_count.begin(), by_count.end());
  std::vector<SurveyAnchor> anchors;
  for (const auto& [neg, id] : by_count) {
    const MapTag* t = run.world_tags.find("tag36h11", id);
    bool far = true;
    for (const SurveyAnchor& a : anchors) far = far && (a.T_map_tag.translation() - t->T_map_tag.translation()).norm() > 8.0;
    if (!far) continue;
    SurveyAnchor a;
    a.id = id;
    a.size_m = t->size_m;
    a.T_map_tag = t->T_map_tag;
    anchors.push_back(a);
    if (anchors.size() == 3) break;
  }
  return anchors;
}

struct Errors {
  double max_pos_m = 0.0, max_rot_rad = 0.0;
  int checked = 0;
  int outside_3_sigma = 0;
};

// Every tag seen in >= 5 frames against the truth, through T_truth_survey.
Errors compare(const SimulatedRun& run, const SurveyResult& r, const Pose3& T_truth_survey) {
  Errors e;
  const std::map<int, int> seen = framesPerTag(run.sightings);
  for (const MapTag& truth : run.world_tags.tags()) {
    const auto it = seen.find(truth.id);
    if (it == seen.end() || it->second < 5) continue;
    const auto s = std::find_if(r.tags.begin(), r.tags.end(), [&](const SurveyedTag& t) { return t.id == truth.id; });
    EXPECT_NE(s, r.tags.end()) << "tag " << truth.id << " seen in " << it->second << " frames is not in the survey";
    if (s == r.tags.end()) continue;
    const Pose3 T = T_truth_survey * s->T_map_tag_surveyed;
    const double dp = (T.translation() - truth.T_map_tag.translation()).norm();
    const double dr = rotationAngleBetween(T.linear(), truth.T_map_tag.linear());
    e.max_pos_m = std::max(e.max_pos_m, dp);
    e.max_rot_rad = std::max(e.max_rot_rad, dr);
    ++e.checked;
    EXPECT_TRUE(s->has_covariance) << "tag " << truth.id;
    if (dp > 3.0 * s->sigma_m || dr > 3.0 * s->sigma_rad) {
      ++e.outside_3_sigma;
      ADD_FAILURE() << "tag " << truth.id << ": error " << dp * 1e3 << " mm / " << dr / kDeg << " deg, sigma "
                    << s->sigma_m * 1e3 << " mm / " << s->sigma_rad / kDeg << " deg";
    }
  }
  return e;
}

// The figures of one survey against the truth: doc/figures.yaml survey_maps.KEY.*.
void checkErrorFigures(const std::string& key, const Errors& e) {
  const std::string k = "survey_maps." + key + ".";
  checkFigure(k + "tags", e.checked, Band::kCount);
  checkFigure(k + "max_pos_m", e.max_pos_m, Band::kError);
  checkFigure(k + "max_rot_deg", e.max_rot_rad / kDeg, Band::kError);
  checkFigure(k + "beyond_3_sigma", e.outside_3_sigma, Band::kCount);
}

TEST(TagSurvey, WarehouseLoopWithThreeAnchors) {
  const SimulatedRun run = simulateScenario("warehouse_loop", kDriveS);
  const std::vector<SurveyAnchor> anchors = pickAnchors(run);
  ASSERT_EQ(anchors.size(), 3u);
  SurveyOptions o;
  o.default_tag_size_m = run.map.default_size_m;
  const SurveyResult r = surveyTags(run.rig, run.sightings, run.odometry, anchors, o);
  EXPECT_FALSE(r.relative);
  EXPECT_EQ(r.anchors_used, 3);
  const Errors e = compare(run, r, Pose3::Identity());
  EXPECT_GT(e.checked, 20);
  std::printf("3 anchors: %d tags, max error %.1f mm / %.3f deg, %d outside 3 sigma, %.1f s\n", e.checked,
              e.max_pos_m * 1e3, e.max_rot_rad / kDeg, e.outside_3_sigma, r.solve_time_s);
  // The goal is 1 cm / 0.5 deg; this drive reaches what the
  // printout says (README, "Surveying the map"): bounded here at 8 cm / 1 deg.
  EXPECT_LT(e.max_pos_m, 0.08);
  EXPECT_LT(e.max_rot_rad, 1.0 * kDeg);
  checkErrorFigures("warehouse_loop_100s.anchors", e);
}

TEST(TagSurvey, WarehouseLoopWithoutAnchorsAfterAlignment) {
  const SimulatedRun run = simulateScenario("warehouse_loop", kDriveS);
  SurveyOptions o;
  o.default_tag_size_m = run.map.default_size_m;
  const SurveyResult r = surveyTags(run.rig, run.sightings, run.odometry, {}, o);
  EXPECT_TRUE(r.relative);
  // The survey's frame is the robot's first pose (base_link at the first
  // frame): aligned onto the truth through the true pose at that stamp, the
  // frame the reported sigmas refer to.
  ASSERT_FALSE(r.frame_poses.empty());
  const StampedPose& first = r.frame_poses.front();
  EXPECT_TRUE(first.pose.isApprox(Pose3::Identity(), 1e-9));
  const auto after = std::lower_bound(run.groundtruth.begin(), run.groundtruth.end(), first.stamp_ns,
                                      [](const StampedPose& p, TimeNs t) { return p.stamp_ns < t; });
  ASSERT_TRUE(after != run.groundtruth.begin() && after != run.groundtruth.end());
  const auto before = after - 1;
  const double w = double(first.stamp_ns - before->stamp_ns) / double(after->stamp_ns - before->stamp_ns);
  const Errors e = compare(run, r, interpolate(before->pose, after->pose, w) * first.pose.inverse());
  EXPECT_GT(e.checked, 20);
  std::printf("no anchor, aligned: %d tags, max error %.1f mm / %.3f deg, %d outside 3 sigma\n", e.checked,
              e.max_pos_m * 1e3, e.max_rot_rad / kDeg, e.outside_3_sigma);
  EXPECT_LT(e.max_pos_m, 0.08);
  EXPECT_LT(e.max_rot_rad, 1.0 * kDeg);
  checkErrorFigures("warehouse_loop_100s.free", e);
}

TEST(TagSurvey, UpdateFindsTheMovedTagAndNoOther) {
  // false_positives: tag 3 hangs 1 m from where the map (stale) puts it, and
  // 5 % of the camera frames hold a spurious decode of an unmapped id.
  const SimulatedRun run = simulateScenario("false_positives", kDriveS);
  SurveyOptions o;
  o.existing = run.map;
  o.has_existing = true;
  o.default_tag_size_m = run.map.default_size_m;  // the spurious ids are sized like the map's (as the CLI does)
  const SurveyResult r = surveyTags(run.rig, run.sightings, run.odometry, {}, o);
  ASSERT_EQ(r.moved.size(), 1u) << "flagged: " << (r.moved.empty() ? -1 : r.moved[0].id);
  EXPECT_EQ(r.moved[0].id, 3);
  const MapTag* truth = run.world_tags.find("tag36h11", 3);
  const MapTag* out = r.map.find("tag36h11", 3);
  ASSERT_TRUE(out);
  EXPECT_LT((out->T_map_tag.translation() - truth->T_map_tag.translation()).norm(), 0.05);
  EXPECT_NEAR(r.moved[0].displacement_m, 1.0, 0.05);
  // Spurious ids are not in the output map.
  int spurious = 0;
  for (const MapTag& t : r.map.tags()) {
    EXPECT_LT(t.id, 500) << "a false decode was placed";
    spurious += t.id >= 500 ? 1 : 0;
  }
  // Unmoved tags are kept exactly as they were.
  int kept = 0, not_kept = 0;
  for (const SurveyedTag& t : r.tags) {
    if (t.id == 3 || t.is_new) continue;
    EXPECT_TRUE(t.kept) << t.id;
    (t.kept ? kept : not_kept) += 1;
  }
  std::printf("update: %zu flagged as moved (tag %d, %.3f m), %d spurious ids placed, %d tags kept, %d changed\n",
              r.moved.size(), r.moved[0].id, r.moved[0].displacement_m, spurious, kept, not_kept);
  const std::string k = "survey_maps.false_positives.";
  checkFigure(k + "moved", static_cast<double>(r.moved.size()), Band::kCount);
  checkFigure(k + "moved_id", r.moved[0].id, Band::kCount);
  checkFigure(k + "displacement_m", r.moved[0].displacement_m, Band::kError);
  checkFigure(k + "spurious_placed", spurious, Band::kCount);
  checkFigure(k + "kept", kept, Band::kCount);
  checkFigure(k + "not_kept", not_kept, Band::kCount);
}

}  // namespace
}  // namespace visualloc
