// Randomized worlds (sim/random_world.h): the draws cover the ranges the
// header promises, every draw is a scenario that simulates, and a seed always
// gives the same world.
#include <algorithm>
#include <cmath>
#include <set>

#include <gtest/gtest.h>

#include "visualloc/sim/random_world.h"
#include "visualloc/sim/route_trajectory.h"
#include "visualloc/sim/simulator.h"
#include "visualloc/sim/world.h"

namespace visualloc {
namespace {

TEST(RandomWorld, DrawsCoverTheRanges) {
  std::set<int> counts, models, directions;
  double tag_min = 1, tag_max = 0, hz_min = 1e9, hz_max = 0, eq_fov_max = 0, pin_fov_min = 1e9, pitch_min = 1e9,
         pitch_max = -1e9, height_min = 1e9, height_max = 0;
  int synchronized = 0, unsynchronized = 0, px_small = 0, px_large = 0;
  for (std::uint64_t seed = 0; seed < 200; ++seed) {
    const Scenario s = randomWorldScenario(seed);
    ASSERT_NO_THROW(validateScenario(s)) << seed;
    counts.insert(static_cast<int>(s.robot.cameras.size()));
    tag_min = std::min(tag_min, s.world.tags.size_m);
    tag_max = std::max(tag_max, s.world.tags.size_m);
    EXPECT_GE(s.world.tags.size_m, 0.10);
    EXPECT_LE(s.world.tags.size_m, 0.30);
    EXPECT_GE(s.rates.camera_hz, 5.0);
    EXPECT_LE(s.rates.camera_hz, 30.0);
    hz_min = std::min(hz_min, s.rates.camera_hz);
    hz_max = std::max(hz_max, s.rates.camera_hz);
    bool all_zero = true;
    for (const auto& [name, phase] : s.rates.camera_phase_ms) all_zero = all_zero && phase == 0.0;
    (all_zero ? synchronized : unsynchronized)++;
    for (const auto& row : s.world.tags.wall_rows)
      for (double h : row.heights_m) {
        height_min = std::min(height_min, h);
        height_max = std::max(height_max, h);
      }
    for (const auto& c : s.robot.cameras) {
      models.insert(static_cast<int>(c.model));
      EXPECT_GE(c.width_px, 320);
      EXPECT_LE(c.width_px, 1280);
      EXPECT_GE(c.height_px, 240);
      EXPECT_LE(c.height_px, 1024);
      px_small += c.width_px == 320;
      px_large += c.height_px == 1024;
      if (c.model == DistortionModel::kEquidistant) {
        EXPECT_LE(c.hfov_deg, 180.0);
        eq_fov_max = std::max(eq_fov_max, c.hfov_deg);
      } else {
        pin_fov_min = std::min(pin_fov_min, c.hfov_deg);
      }
      // forward / left / right / backward, from the mount yaw.
      const double y = c.yaw_deg;
      directions.insert(std::fabs(y) <= 45 ? 0 : std::fabs(y) >= 135 ? 3 : y > 0 ? 1 : 2);
      pitch_min = std::min(pitch_min, c.pitch_deg);
      pitch_max = std::max(pitch_max, c.pitch_deg);
    }
    const OdometryNoiseSpec& o = s.noise.odometry;
    EXPECT_LE(std::fabs(o.scale_error), 0.02);
    EXPECT_LE(std::fabs(o.turn_scale_error), 0.03);
    EXPECT_LE(std::fabs(o.yaw_drift_deg_per_m), 0.25);
    EXPECT_LE(o.yaw_noise_deg_per_sqrt_m, 0.15);
    EXPECT_LE(o.yaw_noise_deg_per_sqrt_rad, 0.6);
    EXPECT_GE(o.distance_noise_m_per_sqrt_rad, 0.0);
    EXPECT_LE(o.distance_noise_m_per_sqrt_rad, 0.005);
    EXPECT_GT(o.distance_noise_m_per_sqrt_m, 0.0);
    EXPECT_GT(o.yaw_noise_deg_per_sqrt_m, 0.0);
    EXPECT_GT(o.yaw_noise_deg_per_sqrt_rad, 0.0);
  }
  EXPECT_EQ(counts, (std::set<int>{1, 2, 3, 4}));
  EXPECT_EQ(models.size(), 3u);  // pinhole, plumb_bob, equidistant
  EXPECT_EQ(directions.size(), 4u);
  EXPECT_LT(tag_min, 0.12);
  EXPECT_GT(tag_max, 0.28);
  EXPECT_LT(hz_min, 7.0);
  EXPECT_GT(hz_max, 28.0);
  EXPECT_GT(eq_fov_max, 175.0);
  EXPECT_LT(pin_fov_min, 50.0);
  EXPECT_LT(pitch_min, -5.0);
  EXPECT_GT(pitch_max, 25.0);
  EXPECT_LT(height_min, 0.7);
  EXPECT_GT(height_max, 2.4);
  EXPECT_GT(synchronized, 40);
  EXPECT_GT(unsynchronized, 80);
  EXPECT_GT(px_small, 0);
  EXPECT_GT(px_large, 0);
}

TEST(RandomWorld, EveryDrawSimulates) {
  for (std::uint64_t seed = 0; seed < 20; ++seed) {
    const Scenario s = randomWorldScenario(seed);
    const RouteTrajectory route(s.route, s.source_file);
    EXPECT_GT(route.length_m(), 40.0) << seed;
    const TagMap map = placeTags(s.world, s.source_file);
    EXPECT_GE(map.size(), 20u) << seed;
    SimulationOptions o;
    o.seed = 3;
    o.duration_s = 20.0;
    SimulatedRun run;
    ASSERT_NO_THROW(run = simulate(s, o)) << seed;
    EXPECT_EQ(run.rig.cameras.size(), s.robot.cameras.size());
    EXPECT_FALSE(run.frames.empty());
    for (const auto& sg : run.sightings)
      for (const auto& c : sg.corners_px) {
        const CameraModel* cam = nullptr;
        for (const auto& rc : run.rig.cameras)
          if (rc.name == sg.camera) cam = &rc.model;
        ASSERT_NE(cam, nullptr);
        EXPECT_TRUE(cam->inImage(c, 1.0)) << seed << " " << sg.camera;
      }
  }
}

TEST(RandomWorld, SameSeedSameWorldAndVariantsKeepAllButTheLenses) {
  for (std::uint64_t seed : {1u, 7u, 123456u}) {
    const Scenario a = randomWorldScenario(seed), b = randomWorldScenario(seed);
    EXPECT_EQ(describeRig(a), describeRig(b));
    const TagMap ma = placeTags(a.world), mb = placeTags(b.world);
    ASSERT_EQ(ma.size(), mb.size());
    for (std::size_t i = 0; i < ma.size(); ++i)
      EXPECT_TRUE(ma.tags()[i].T_map_tag.isApprox(mb.tags()[i].T_map_tag, 0.0));
    EXPECT_EQ(a.noise.odometry.yaw_drift_deg_per_m, b.noise.odometry.yaw_drift_deg_per_m);
    EXPECT_EQ(a.rates.camera_hz, b.rates.camera_hz);
    EXPECT_NE(describeRig(a), describeRig(randomWorldScenario(seed + 1)));

    for (RandomRigModels m : {RandomRigModels::kPinholeOnly, RandomRigModels::kEquidistantOnly}) {
      RandomWorldOptions opt;
      opt.models = m;
      const Scenario v = randomWorldScenario(seed, opt);
      ASSERT_EQ(v.robot.cameras.size(), a.robot.cameras.size());
      for (std::size_t c = 0; c < v.robot.cameras.size(); ++c) {
        EXPECT_EQ(v.robot.cameras[c].model,
                  m == RandomRigModels::kPinholeOnly ? DistortionModel::kNone : DistortionModel::kEquidistant);
        EXPECT_EQ(v.robot.cameras[c].position_m, a.robot.cameras[c].position_m);
        EXPECT_EQ(v.robot.cameras[c].yaw_deg, a.robot.cameras[c].yaw_deg);
        EXPECT_EQ(v.robot.cameras[c].width_px, a.robot.cameras[c].width_px);
      }
      EXPECT_EQ(v.route.waypoints, a.route.waypoints);
      EXPECT_EQ(v.world.tags.size_m, a.world.tags.size_m);
    }
  }
}

}  // namespace
}  // namespace visualloc
