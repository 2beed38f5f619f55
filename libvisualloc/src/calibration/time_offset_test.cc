// Camera time offsets (calibration/time_offset.h) recovered in simulation:
// warehouse_loop (two unsynchronised cameras, odometry) with its cameras'
// stamps shifted by the scenario's camera_time_offset_ms from the true
// capture time, against those injected offsets; and nothing changes when
// no offset is injected and none estimated; the localizer with the
// estimated offsets as accurate as with the true ones.
#include "visualloc/calibration/time_offset.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <map>
#include <string>
#include <tuple>

#include "visualloc/localizer/dataset_replay.h"
#include "visualloc/eval/trajectory_metrics.h"
#include "visualloc/sim/scenario.h"
#include "visualloc/sim/simulator.h"
#include "testing/figures.h"

namespace visualloc {
namespace {

using testing::Band;
using testing::checkFigure;

SimulatedRun simulateWithOffsets(double left_ms, double right_ms) {
  Scenario s = parseScenario("extends: warehouse_loop\n", "time_offset_test", builtinScenarioDirs().front());
  if (left_ms != 0.0) s.rates.camera_time_offset_ms["left"] = left_ms;
  if (right_ms != 0.0) s.rates.camera_time_offset_ms["right"] = right_ms;
  validateScenario(s);
  SimulationOptions so;
  so.seed = 3;
  return simulate(s, so);
}

TEST(TimeOffset, InjectedOffsetsAreRecoveredWithin1ms) {
  // Convention: true capture time = stamp + offset. The scenario shifts the
  // stamps by -offset, so +25 ms / -15 ms are what must come back.
  const SimulatedRun run = simulateWithOffsets(25.0, -15.0);
  CalibrationOptions opt;
  opt.fixed_cameras = {"left"};
  const TimeOffsetEstimate e = estimateTimeOffsets(run.map, run.rig, run.sightings, run.odometry, opt);
  const int l = run.rig.indexOf("left"), r = run.rig.indexOf("right");
  std::printf("left %.2f ms (sigma %.2f), right %.2f ms (sigma %.2f); %d calibrations\n", e.offset_s[l] * 1e3,
              e.sigma_s[l] * 1e3, e.offset_s[r] * 1e3, e.sigma_s[r] * 1e3, e.evaluations);
  ASSERT_TRUE(e.estimated[l] && e.estimated[r]);
  EXPECT_NEAR(e.offset_s[l], 0.025, 0.001);
  EXPECT_NEAR(e.offset_s[r], -0.015, 0.001);
  // The README's figures (calibration_time_offset.*): each offset's error
  // against the injected one and its sigma, in ms.
  checkFigure("calibration_time_offset.left_error_ms", std::abs(e.offset_s[l] - 0.025) * 1e3, Band::kError);
  checkFigure("calibration_time_offset.right_error_ms", std::abs(e.offset_s[r] + 0.015) * 1e3, Band::kError);
  checkFigure("calibration_time_offset.left_sigma_ms", e.sigma_s[l] * 1e3, Band::kError);
  checkFigure("calibration_time_offset.right_sigma_ms", e.sigma_s[r] * 1e3, Band::kError);
  // With the offsets applied, the extrinsics as good as without any offset.
  Rig with = run.rig;
  with.cameras[l].time_offset_s = e.offset_s[l];
  with.cameras[r].time_offset_s = e.offset_s[r];
  const CalibrationResult cal = calibrateExtrinsics(run.map, with, run.sightings, run.odometry, opt);
  ASSERT_TRUE(cal.errors.empty());
  const Pose3& got = cal.rig.cameras[r].T_base_camera;
  const Pose3& want = run.rig.cameras[r].T_base_camera;
  EXPECT_LT((got.translation() - want.translation()).norm(), 0.003);
  EXPECT_LT(rotationAngleBetween(got.linear(), want.linear()), 0.1 * M_PI / 180.0);

  // The localizer (ekf, from the sightings) fuses each image at stamp +
  // time_offset_s: with the estimated offsets as accurate as with the true
  // ones, and both better than ignoring them.
  auto localize = [&](double left_s, double right_s) {
    Dataset d = datasetOf(run);
    d.rig.cameras[l].time_offset_s = left_s;
    d.rig.cameras[r].time_offset_s = right_s;
    ReplayOptions replay;
    replay.use_images = false;
    const std::vector<ReplayResult> res = replayDataset(d, {ReplayVariant{}}, replay);
    return evaluateTrajectory(run.groundtruth, res.front().estimates);
  };
  const TrajectoryMetrics none = localize(0.0, 0.0), truth = localize(0.025, -0.015),
                          estimated = localize(e.offset_s[l], e.offset_s[r]);
  std::printf("localizer pos RMSE / yaw RMSE: offsets ignored %.2f mm / %.3f deg, true %.2f mm / %.3f deg, "
              "estimated %.2f mm / %.3f deg\n", 1e3 * none.pos_rmse_m, none.yaw_rmse_deg, 1e3 * truth.pos_rmse_m,
              truth.yaw_rmse_deg, 1e3 * estimated.pos_rmse_m, estimated.yaw_rmse_deg);
  EXPECT_LE(estimated.pos_rmse_m, 1.1 * truth.pos_rmse_m + 0.0002);
  EXPECT_LE(estimated.yaw_rmse_deg, 1.1 * truth.yaw_rmse_deg + 0.002);
  EXPECT_GT(none.pos_rmse_m, truth.pos_rmse_m) << "the offsets should matter to the localizer";
  checkFigure("calibration_time_offset.localizer_estimated_pos_rmse_m", estimated.pos_rmse_m, Band::kError);
  checkFigure("calibration_time_offset.localizer_true_pos_rmse_m", truth.pos_rmse_m, Band::kError);
  checkFigure("calibration_time_offset.localizer_ignored_pos_rmse_m", none.pos_rmse_m, Band::kError);
}

TEST(TimeOffset, TheScenarioShiftsOnlyTheStampsOfItsCameras) {
  // The same drive: the offsets move each camera's stamps by -offset and
  // nothing else; the same tags at the same true times, their corners the
  // same up to the pixel noise (drawn in stamp order, which the shift
  // reorders; 0.25 px per coordinate: 3 px is > 8 sigma of a difference).
  const SimulatedRun a = simulateWithOffsets(0.0, 0.0);
  const SimulatedRun b = simulateWithOffsets(25.0, -15.0);
  ASSERT_EQ(a.sightings.size(), b.sightings.size());
  ASSERT_EQ(a.odometry.size(), b.odometry.size());
  // Sightings are written in stamp order; match them by (camera, tag, true time).
  std::map<std::tuple<std::string, int, TimeNs>, const Sighting*> by_key;
  for (const Sighting& s : a.sightings) by_key[{s.camera, s.tag_id, s.stamp_ns}] = &s;
  for (const Sighting& s : b.sightings) {
    const TimeNs shift = s.camera == "left" ? -25000000 : 15000000;
    const auto it = by_key.find({s.camera, s.tag_id, s.stamp_ns - shift});
    ASSERT_NE(it, by_key.end()) << s.camera << " " << s.tag_id << " " << s.stamp_ns;
    for (int k = 0; k < 4; ++k) EXPECT_LT((s.corners_px[k] - it->second->corners_px[k]).norm(), 3.0);
  }
  for (std::size_t i = 0; i < a.odometry.size(); ++i) EXPECT_EQ(a.odometry[i].stamp_ns, b.odometry[i].stamp_ns);
  for (const RigCamera& c : b.rig.cameras) EXPECT_EQ(c.time_offset_s, 0.0);  // rig.yaml: the user's start
}

}  // namespace
}  // namespace visualloc
