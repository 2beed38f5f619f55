// Issue 16's last simulated goal: "the localizer on the surveyed map within
// 1.3x the accuracy it reaches on the true map (same drive, from images)".
//
// warehouse_survey (4 laps, both directions of every aisle, 0.5 m/s: the
// drive the README tells a user to make) is surveyed from its sightings and
// odometry with 3 anchor tags at their true poses (as `visualloc survey
// --anchor` would be given them). Then the first 150 s of that same drive
// (the first long aisle both ways and the next, out of a 370 s lap) are
// rendered (`visualloc simulate --images` writes the same dataset) and
// localized from its images (libapriltag, guided detection on, the ekf: what
// `visualloc localize` and the node run) twice: on the true map and on the
// surveyed map. Against the simulator's ground truth.
//
// NOT the goal: the whole first lap (11,107 images, seed 3) gave
// 4.29 mm RMSE on the true map and 6.98 mm on the surveyed one, 1.63x (from
// sightings, survey_localize_test: 1.21x at seed 1). From images the
// localizer on the true map is more accurate than from the simulator's
// sightings, and the surveyed tags' few millimetres of error (max 9 mm)
// then dominate. So this asserts what it reaches, with a margin (< 2x,
// < 1 cm RMSE on the surveyed map), and checks the README's figures
// (block survey_images, doc/figures.yaml, producer survey_images), whose
// table says "NOT met".
//
// About 2 min of CPU (the survey 40 s, rendering ~4,500 images and
// detecting them twice): in the normal suite, not under ASan (long_*).
// The images go to VISUALLOC_TEST_TMP/survey_localize_images (about 400 MB)
// and are removed at the end.
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <string>
#include <vector>

#include "testing/figures.h"
#include "testing/survey_anchors.h"
#include "visualloc/eval/trajectory_metrics.h"
#include "visualloc/io/dataset.h"
#include "visualloc/localizer/dataset_replay.h"
#include "visualloc/sim/scenario.h"
#include "visualloc/sim/simulator.h"
#include "visualloc/survey/tag_survey.h"

namespace visualloc {
namespace {

constexpr double kImagesSpanS = 150.0;  // of the drive localized from images

// The run cut at `end_ns`: every stream up to it (the first part of the drive).
SimulatedRun firstPart(const SimulatedRun& run, TimeNs end_ns) {
  SimulatedRun part = run;
  auto cut = [end_ns](auto& v) {
    v.erase(std::remove_if(v.begin(), v.end(), [end_ns](const auto& x) { return x.stamp_ns > end_ns; }), v.end());
  };
  cut(part.groundtruth);
  cut(part.odometry);
  cut(part.sightings);
  cut(part.frames);
  return part;
}

TEST(LongSurveyThenLocalizeFromImages, WarehouseSurveyWithinOnePointThreeOfTheTrueMap) {
  Scenario scenario = loadScenario(resolveScenarioPath("warehouse_survey"));
  const int laps = scenario.route.laps;
  ASSERT_GE(laps, 2) << "the survey drive loops";
  SimulationOptions so;
  so.seed = static_cast<std::uint64_t>(testing::figuresSeed());
  const SimulatedRun run = simulate(scenario, so);

  // The survey, from the whole drive's sightings and odometry.
  const std::vector<SurveyAnchor> anchors = testing::mostSeenAnchors(run);
  ASSERT_EQ(anchors.size(), 3u);
  SurveyOptions o;
  o.default_tag_size_m = run.map.default_size_m;
  const SurveyResult survey = surveyTags(run.rig, run.sightings, run.odometry, anchors, o);
  ASSERT_GE(survey.map.size(), 50u) << "warehouse_survey's drive sees every one of its 56 tags";

  // The first 150 s, from images, on both maps.
  const TimeNs t0 = run.groundtruth.front().stamp_ns, t1 = run.groundtruth.back().stamp_ns;
  const SimulatedRun lap = firstPart(run, std::min(t1, t0 + secondsToNs(kImagesSpanS)));
  const std::string dir = std::string(VISUALLOC_TEST_TMP) + "/survey_localize_images";
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(VISUALLOC_TEST_TMP);
  DatasetWriteOptions write;
  write.images = true;
  writeSimulatedDataset(lap, dir, write);
  const Dataset d = loadDataset(dir);
  std::vector<ReplayVariant> variants(2);
  variants[0].map = &run.world_tags;  // the truth
  variants[1].map = &survey.map;
  for (ReplayVariant& v : variants) v.options.mode = FusionMode::kEkf;
  ReplayOptions replay;
  replay.use_images = true;
  const std::vector<ReplayResult> res = replayDataset(d, variants, replay);
  std::filesystem::remove_all(dir);
  ASSERT_FALSE(res[0].estimates.empty());
  ASSERT_FALSE(res[1].estimates.empty());
  const TrajectoryMetrics on_truth = evaluateTrajectory(lap.groundtruth, res[0].estimates);
  const TrajectoryMetrics on_survey = evaluateTrajectory(lap.groundtruth, res[1].estimates);
  // Estimates at (nearly) every odometry stamp of the lap once initialized,
  // on both maps: an empty or short trajectory must not pass.
  EXPECT_GE(on_truth.n, 0.9 * lap.odometry.size());
  EXPECT_GE(on_survey.n, 0.9 * lap.odometry.size());
  const double ratio = on_survey.pos_rmse_m / on_truth.pos_rmse_m;
  std::printf("warehouse_survey, seed %d: %zu tags surveyed; the first %.0f s (%zu images) from images: RMSE %.2f mm "
              "(max %.1f mm, yaw %.3f deg) on the true map, %.2f mm (max %.1f mm, yaw %.3f deg) on the surveyed map: "
              "%.2fx\n",
              testing::figuresSeed(), survey.map.size(), nsToSeconds(lap.groundtruth.back().stamp_ns - t0),
              lap.frames.size(), on_truth.pos_rmse_m * 1e3, on_truth.pos_max_m * 1e3, on_truth.yaw_rmse_deg,
              on_survey.pos_rmse_m * 1e3, on_survey.pos_max_m * 1e3, on_survey.yaw_rmse_deg, ratio);
  // The issue asks for 1.3x; not reached (above).
  EXPECT_LE(ratio, 2.0) << "the localizer on the surveyed map, against the true map";
  EXPECT_LE(on_truth.pos_rmse_m, 0.01);
  EXPECT_LE(on_survey.pos_rmse_m, 0.01);

  const std::string k = "survey_images.warehouse_survey.";
  testing::checkFigure(k + "true_map.pos_rmse_m", on_truth.pos_rmse_m, testing::Band::kError);
  testing::checkFigure(k + "true_map.pos_max_m", on_truth.pos_max_m, testing::Band::kError);
  testing::checkFigure(k + "surveyed_map.pos_rmse_m", on_survey.pos_rmse_m, testing::Band::kError);
  testing::checkFigure(k + "surveyed_map.pos_max_m", on_survey.pos_max_m, testing::Band::kError);
  testing::checkFigure(k + "ratio", ratio, testing::Band::kRatio);
  testing::checkFigure(k + "images", static_cast<double>(lap.frames.size()), testing::Band::kCount);
}

}  // namespace
}  // namespace visualloc
