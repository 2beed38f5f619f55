// calibrationDriveOf (sim/calibration_drive.h): checked on the driven
// trajectory (sim/route_trajectory.h), not on the waypoint list alone:
// every side of the drawn loop is passed both ways (up and down), the robot
// turns on the spot (turning with no forward speed) at least 2 + 6
// turns_at_ends times per side, never above 0.5 m/s nor 30 deg/s; the world,
// rig and noise are kept; bad options throw.
#include <gtest/gtest.h>

#include <cmath>
#include <stdexcept>

#include "visualloc/core/transform.h"
#include "visualloc/sim/calibration_drive.h"
#include "visualloc/sim/random_world.h"
#include "testing/route_passes.h"
#include "visualloc/sim/route_trajectory.h"

namespace visualloc {
namespace {

using testing::passesNear;

TEST(CalibrationDrive, EverySideUpAndDownWithTurnsOnTheSpotSlowly) {
  for (std::uint64_t seed : {1, 2, 6}) {
    const Scenario world = randomWorldScenario(seed);
    const CalibrationDriveOptions o;  // 3 passes, 2 more turns at each end
    const Scenario drive = calibrationDriveOf(world, o);
    const RouteTrajectory route(drive.route, drive.source_file);
    const auto& w = world.route.waypoints;
    for (std::size_t i = 0; i < w.size(); ++i) {
      const Eigen::Vector2d a = w[i], b = w[(i + 1) % w.size()], mid = 0.5 * (a + b);
      const double dir = std::atan2((b - a).y(), (b - a).x());
      EXPECT_EQ(passesNear(route, mid, dir), 2) << "world " << seed << ", side " << i << " up";
      EXPECT_EQ(passesNear(route, mid, wrapAngle(dir + M_PI)), 1) << "world " << seed << ", side " << i << " down";
    }
    // Turns on the spot: spans turning faster than 10 deg/s at under 1 cm/s.
    int spins = 0;
    bool spinning = false;
    double vmax = 0.0, wmax = 0.0;
    for (double t = 0.0; t <= route.duration_s(); t += 0.02) {
      const RobotState s = route.at(t);
      const bool spin = std::abs(s.yaw_rate_rad_s) > 10.0 * M_PI / 180.0 && std::abs(s.speed_mps) < 0.01;
      spins += spin && !spinning;
      spinning = spin;
      vmax = std::max(vmax, std::abs(s.speed_mps));
      wmax = std::max(wmax, std::abs(s.yaw_rate_rad_s));
    }
    // Per side: the 2 U-turns between its 3 passes and 2 turns_at_ends
    // U-turns after each pass (then the corner, turned on the spot too).
    EXPECT_GE(spins, static_cast<int>(w.size()) * (2 + 3 * 2 * o.turns_at_ends)) << "world " << seed;
    EXPECT_LE(vmax, 0.5 + 1e-6) << "world " << seed;
    EXPECT_LE(wmax, 30.0 * M_PI / 180.0 + 1e-6) << "world " << seed;
    // The world, rig and noise as drawn.
    EXPECT_EQ(drive.world.tags.size_m, world.world.tags.size_m);
    ASSERT_EQ(drive.robot.cameras.size(), world.robot.cameras.size());
    for (std::size_t c = 0; c < world.robot.cameras.size(); ++c) {
      EXPECT_EQ(drive.robot.cameras[c].position_m, world.robot.cameras[c].position_m);
      EXPECT_EQ(drive.robot.cameras[c].yaw_deg, world.robot.cameras[c].yaw_deg);
    }
    EXPECT_EQ(drive.noise.odometry.distance_noise_m_per_sqrt_rad, world.noise.odometry.distance_noise_m_per_sqrt_rad);
    EXPECT_EQ(drive.rates.camera_hz, world.rates.camera_hz);
  }
}

TEST(CalibrationDrive, BadOptionsThrow) {
  const Scenario s = randomWorldScenario(1);
  CalibrationDriveOptions o;
  o.passes = 0;
  EXPECT_THROW(calibrationDriveOf(s, o), std::invalid_argument);
  o = {};
  o.turns_at_ends = -1;
  EXPECT_THROW(calibrationDriveOf(s, o), std::invalid_argument);
  o = {};
  o.turn_step_m = 0.4;  // waypoints must be 0.5 m apart
  EXPECT_THROW(calibrationDriveOf(s, o), std::invalid_argument);
  o = {};
  o.max_speed_mps = 0.0;
  EXPECT_THROW(calibrationDriveOf(s, o), std::invalid_argument);
  Scenario one = s;
  one.route.waypoints.resize(1);
  EXPECT_THROW(calibrationDriveOf(one, CalibrationDriveOptions{}), std::invalid_argument);
}

}  // namespace
}  // namespace visualloc
