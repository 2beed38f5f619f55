// Survey drives, then the localizer on their maps. First warehouse_loop
// driven for 6 laps (the localization demo's drive, looped), the
// map surveyed from its sightings + odometry with 3 anchor tags taken from
// the simulator's truth, then the same drive localized from its sightings
// (ekf) on the true map and on the surveyed one. Asserted against the
// simulator's truth: every tag seen in >= 5 frames near its true pose and
// within 3 reported sigma, and the localizer on the surveyed map close to
// what it reaches on the true map.
//
// Issue 16 asks for 1 cm / 0.5 deg and 1.3x. The 6-lap demo drive does not
// reach them (README "Surveying the map", block survey_maps): the survey is
// limited by the information in that drive (the reported sigmas agree with
// the errors: none beyond 3 sigma), so its bounds below are what it
// reaches, with a margin.
//
// Then the survey drives of the built-in maps (scenarios/warehouse_survey,
// sparse_survey: 0.5 m/s, each lap round the racks both ways, as the README
// tells a user to drive a survey): there the 1 cm / 0.5 deg is
// asserted, and the 1.3x (warehouse_survey; sparse_survey is not
// localized: its long stretches without tags are another test's).
//
// Each drive's figures (tags, max and RMS error, tags beyond 3 sigma,
// sightings used, the localizer's RMSE on both maps and their ratio) are
// the README's table survey_maps (doc/figures.yaml survey_maps.*, producer
// survey_maps of scripts/benchmark): checked against it here
// (testing/figures.h). Simulation seed 1 (fixed: the bounds were set on it).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <set>
#include <string>

#include "testing/figures.h"
#include "testing/survey_anchors.h"
#include "visualloc/localizer/dataset_replay.h"
#include "visualloc/eval/trajectory_metrics.h"
#include "visualloc/sim/scenario.h"
#include "visualloc/sim/simulator.h"
#include "visualloc/survey/tag_survey.h"

namespace visualloc {
namespace {

using testing::Band;
using testing::checkFigure;

constexpr double kDeg = M_PI / 180.0;

struct Bounds {
  double max_m, max_rad;          // every tag seen in >= 5 frames
  int min_tags;                   // how many such tags at least
  double max_ratio, max_rmse_m;   // the localizer on the surveyed map (ratio <= 0: not localized)
  double min_used = 1.0;          // share of the sightings used (all: the drives are clean)
};

// `key`: the drive's figures, doc/figures.yaml survey_maps.KEY.*.
void surveyThenLocalize(const std::string& name, int laps, const std::string& key, const Bounds& b) {
  Scenario scenario = loadScenario(resolveScenarioPath(name));
  scenario.route.laps = laps;
  SimulationOptions so;
  so.seed = 1;
  const SimulatedRun run = simulate(scenario, so);

  const std::map<int, std::set<TimeNs>> frames_of = testing::framesOfEachTag(run.sightings);
  // Anchors: the 3 most seen tags at least 8 m apart, at their true poses.
  const std::vector<SurveyAnchor> anchors = testing::mostSeenAnchors(run, 3, 8.0);
  ASSERT_EQ(anchors.size(), 3u);
  SurveyOptions o;
  o.default_tag_size_m = run.map.default_size_m;
  const SurveyResult r = surveyTags(run.rig, run.sightings, run.odometry, anchors, o);
  EXPECT_GE(r.sightings_used, b.min_used * r.sightings_total) << "the sightings of this clean drive are usable";

  double max_m = 0.0, max_rad = 0.0, sum_sq_m = 0.0;
  int checked = 0, beyond_3_sigma = 0;
  for (const MapTag& truth : run.world_tags.tags()) {
    const auto f = frames_of.find(truth.id);
    if (f == frames_of.end() || f->second.size() < 5) continue;
    const auto s = std::find_if(r.tags.begin(), r.tags.end(), [&](const SurveyedTag& t) { return t.id == truth.id; });
    ASSERT_NE(s, r.tags.end()) << "tag " << truth.id << " seen in " << f->second.size() << " frames";
    const double dp = (s->T_map_tag_surveyed.translation() - truth.T_map_tag.translation()).norm();
    const double dr = rotationAngleBetween(s->T_map_tag_surveyed.linear(), truth.T_map_tag.linear());
    ASSERT_TRUE(s->has_covariance) << "tag " << truth.id;
    EXPECT_LE(dp, 3.0 * s->sigma_m) << "tag " << truth.id << ": " << dp * 1e3 << " mm, sigma " << s->sigma_m * 1e3;
    EXPECT_LE(dr, 3.0 * s->sigma_rad) << "tag " << truth.id << ": " << dr / kDeg << " deg, sigma "
                                      << s->sigma_rad / kDeg;
    beyond_3_sigma += dp > 3.0 * s->sigma_m || dr > 3.0 * s->sigma_rad ? 1 : 0;
    max_m = std::max(max_m, dp);
    max_rad = std::max(max_rad, dr);
    sum_sq_m += dp * dp;
    ++checked;
  }
  EXPECT_GE(checked, b.min_tags);
  const double rms_m = checked ? std::sqrt(sum_sq_m / checked) : 0.0;
  std::printf("%s, %d laps: %d tags, max error %.1f mm / %.3f deg, RMS %.1f mm, %d beyond 3 sigma; %d of %d "
              "sightings used\n",
              name.c_str(), laps, checked, max_m * 1e3, max_rad / kDeg, rms_m * 1e3, beyond_3_sigma,
              r.sightings_used, r.sightings_total);
  EXPECT_LT(max_m, b.max_m);
  EXPECT_LT(max_rad, b.max_rad);
  const std::string k = "survey_maps." + key + ".";
  checkFigure(k + "tags", checked, Band::kCount);
  checkFigure(k + "max_pos_m", max_m, Band::kError);
  checkFigure(k + "max_rot_deg", max_rad / kDeg, Band::kError);
  checkFigure(k + "rms_pos_m", rms_m, Band::kError);
  checkFigure(k + "beyond_3_sigma", beyond_3_sigma, Band::kCount);
  checkFigure(k + "sightings", r.sightings_total, Band::kCount);
  checkFigure(k + "sightings_used", r.sightings_used, Band::kCount);
  if (b.max_ratio <= 0.0) return;

  Dataset d = datasetOf(run);
  std::vector<ReplayVariant> variants(2);
  variants[0].map = &run.world_tags;
  variants[1].map = &r.map;
  ReplayOptions replay;
  replay.use_images = false;
  const std::vector<ReplayResult> res = replayDataset(d, variants, replay);
  const TrajectoryMetrics on_truth = evaluateTrajectory(run.groundtruth, res[0].estimates);
  const TrajectoryMetrics on_survey = evaluateTrajectory(run.groundtruth, res[1].estimates);
  ASSERT_GT(on_truth.n, 0);
  ASSERT_GT(on_survey.n, 0);
  const double ratio = on_survey.pos_rmse_m / on_truth.pos_rmse_m;
  std::printf("localizer: RMSE %.1f mm on the true map, %.1f mm on the surveyed map (%.2fx)\n",
              on_truth.pos_rmse_m * 1e3, on_survey.pos_rmse_m * 1e3, ratio);
  EXPECT_LT(ratio, b.max_ratio);
  EXPECT_LT(on_survey.pos_rmse_m, b.max_rmse_m);
  checkFigure(k + "localize.true_map.pos_rmse_m", on_truth.pos_rmse_m, Band::kError);
  checkFigure(k + "localize.surveyed_map.pos_rmse_m", on_survey.pos_rmse_m, Band::kError);
  checkFigure(k + "localize.ratio", ratio, Band::kRatio);
}

TEST(SurveyThenLocalize, SixLapsOfTheWarehouseWithThreeAnchors) {
  surveyThenLocalize("warehouse_loop", 6, "warehouse_loop_6", {0.025, 0.6 * kDeg, 50, 1.8, 0.012});
}

// The goal on the survey drives: 1 cm / 0.5 deg.
TEST(SurveyThenLocalize, SurveyDriveOfTheWarehouseWithThreeAnchors) {
  // Held to 97 % of the sightings used (a fault of the start once set 2.3 %
  // aside as "behind the camera"; fixed, every sighting is now used: the
  // figure sightings_used, doc/notes/survey.md).
  surveyThenLocalize("warehouse_survey", 4, "warehouse_survey_4", {0.010, 0.5 * kDeg, 50, 1.3, 0.008, 0.97});
}

TEST(SurveyThenLocalize, SurveyDriveOfTheSparseMapWithThreeAnchors) {
  surveyThenLocalize("sparse_survey", 2, "sparse_survey_2", {0.010, 0.5 * kDeg, 12, 0.0, 0.0});
}

}  // namespace
}  // namespace visualloc
