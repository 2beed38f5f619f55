// surveyDriveOf (sim/survey_drive.h): the drawn world is kept, and the
// drive really goes round both ways, slowly, for the laps asked. Checked on
// the driven trajectory (sim/route_trajectory.h), not on the waypoint list
// alone: the robot passes the middle of every side of the loop heading
// both ways in each lap, never above 0.5 m/s.
#include <gtest/gtest.h>

#include <cmath>
#include <stdexcept>

#include "visualloc/core/transform.h"
#include "visualloc/sim/random_world.h"
#include "testing/route_passes.h"
#include "visualloc/sim/route_trajectory.h"
#include "visualloc/sim/simulator.h"
#include "visualloc/sim/survey_drive.h"

namespace visualloc {
namespace {

using testing::passesNear;

TEST(SurveyDrive, RandomWorldsAreDrivenBothWaysSlowlyForTheLapsAsked) {
  for (std::uint64_t seed : {1, 2, 5}) {
    const Scenario world = randomWorldScenario(seed);
    SurveyDriveOptions o;
    o.laps = 2;
    const Scenario drive = surveyDriveOf(world, o);
    const RouteTrajectory route(drive.route, drive.source_file);
    const auto& w = world.route.waypoints;  // the drawn loop, one way
    for (std::size_t i = 0; i < w.size(); ++i) {
      const Eigen::Vector2d a = w[i], b = w[(i + 1) % w.size()], mid = 0.5 * (a + b);
      const double dir = std::atan2((b - a).y(), (b - a).x());
      EXPECT_EQ(passesNear(route, mid, dir), 2) << "world " << seed << ", side " << i << " the drawn way";
      EXPECT_EQ(passesNear(route, mid, wrapAngle(dir + M_PI)), 2) << "world " << seed << ", side " << i << " the other way";
    }
    double vmax = 0.0;
    for (double t = 0.0; t <= route.duration_s(); t += 0.05) vmax = std::max(vmax, std::abs(route.at(t).speed_mps));
    EXPECT_LE(vmax, 0.5 + 1e-6) << "world " << seed;
    EXPECT_GT(vmax, 0.45) << "world " << seed;
  }
}

TEST(SurveyDrive, KeepsTheDrawnWorldRigAndNoise) {
  const Scenario world = randomWorldScenario(6);
  const Scenario drive = surveyDriveOf(world);
  SimulationOptions so;
  so.duration_s = 2.0;  // the world and rig only
  const SimulatedRun a = simulate(world, so), b = simulate(drive, so);
  ASSERT_EQ(a.world_tags.size(), b.world_tags.size());
  for (std::size_t i = 0; i < a.world_tags.size(); ++i) {
    EXPECT_EQ(a.world_tags.tags()[i].id, b.world_tags.tags()[i].id);
    EXPECT_TRUE(a.world_tags.tags()[i].T_map_tag.isApprox(b.world_tags.tags()[i].T_map_tag, 1e-12));
    EXPECT_EQ(a.world_tags.tags()[i].size_m, b.world_tags.tags()[i].size_m);
  }
  ASSERT_EQ(a.rig.cameras.size(), b.rig.cameras.size());
  for (std::size_t i = 0; i < a.rig.cameras.size(); ++i)
    EXPECT_TRUE(a.rig.cameras[i].T_base_camera.isApprox(b.rig.cameras[i].T_base_camera, 1e-12));
  EXPECT_EQ(world.noise.pixel_noise_px, drive.noise.pixel_noise_px);
  EXPECT_EQ(world.noise.odometry.scale_error, drive.noise.odometry.scale_error);
  EXPECT_EQ(world.noise.odometry.yaw_drift_deg_per_m, drive.noise.odometry.yaw_drift_deg_per_m);
  EXPECT_EQ(world.rates.odometry_hz, drive.rates.odometry_hz);
}

TEST(SurveyDrive, OpenRoutesGoOutAndBackAndBadOptionsThrow) {
  Scenario s = randomWorldScenario(1);
  s.route.closed = false;
  s.route.laps = 1;
  SurveyDriveOptions o;
  o.laps = 3;
  const Scenario d = surveyDriveOf(s, o);
  EXPECT_TRUE(d.route.closed);
  ASSERT_EQ(d.route.waypoints.size(), 2 * s.route.waypoints.size() - 2);
  EXPECT_TRUE(d.route.waypoints[s.route.waypoints.size()].isApprox(s.route.waypoints[s.route.waypoints.size() - 2]));
  EXPECT_EQ(d.route.laps, 3);
  o.laps = 0;
  EXPECT_THROW(surveyDriveOf(s, o), std::invalid_argument);
  s.route.waypoints.resize(1);
  EXPECT_THROW(surveyDriveOf(s, SurveyDriveOptions{}), std::invalid_argument);
}

}  // namespace
}  // namespace visualloc
