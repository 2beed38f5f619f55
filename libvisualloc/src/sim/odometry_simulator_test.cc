// Odometry error statistics against the configured noise: the scale error
// from a long straight run, the yaw drift per metre, the turn scale error
// from turns on the spot, and the random walk's spread over many seeds. And
// the route: speeds and yaw rates within the limits, continuous poses.
#include <cmath>
#include <vector>

#include <gtest/gtest.h>

#include "visualloc/sim/odometry_simulator.h"
#include "visualloc/sim/route_trajectory.h"
#include "visualloc/sim/scenario.h"

namespace visualloc {
namespace {

constexpr double kDeg = M_PI / 180.0;

// Drives `route` through an OdometrySimulator at 50 Hz; returns the final
// odometry pose (the route starts at the origin heading +x, like odom).
Pose2 driveOdometry(const RouteSpec& route, const OdometryNoiseSpec& noise, std::uint64_t seed) {
  const RouteTrajectory traj(route);
  OdometrySimulator odo(noise, seed);
  Pose2 prev = traj.at(0.0).pose;
  for (double t = 0.02; t <= traj.duration_s() + 1e-9; t += 0.02) {
    const Pose2 cur = traj.at(t).pose;
    odo.step(between(prev, cur));
    prev = cur;
  }
  return odo.pose();
}

RouteSpec straight(double length_m) {
  RouteSpec r;
  r.waypoints = {Eigen::Vector2d(0, 0), Eigen::Vector2d(length_m, 0)};
  r.closed = false;
  return r;
}

TEST(OdometrySimulator, WithoutNoiseTheTruthComesBack) {
  RouteSpec r;
  r.waypoints = {{0, 0}, {10, 0}, {10, 6}, {0, 6}};
  r.laps = 2;
  const Pose2 end = driveOdometry(r, OdometryNoiseSpec{}, 1);
  const Pose2 truth = RouteTrajectory(r).at(1e9).pose;  // back at the start
  EXPECT_NEAR(end.x, truth.x, 1e-6);
  EXPECT_NEAR(end.y, truth.y, 1e-6);
  EXPECT_NEAR(wrapAngle(end.yaw - truth.yaw), 0.0, 1e-9);
}

TEST(OdometrySimulator, ScaleErrorFromALongStraightRun) {
  OdometryNoiseSpec n;
  n.scale_error = 0.012;
  n.distance_noise_m_per_sqrt_m = 0.01;
  const Pose2 end = driveOdometry(straight(200.0), n, 7);
  // Random walk: std 0.01 * sqrt(200) = 0.14 m, i.e. 0.07 % of 200 m.
  EXPECT_NEAR(end.x / 200.0 - 1.0, 0.012, 3 * 0.01 * std::sqrt(200.0) / 200.0);
  EXPECT_NEAR(end.y, 0.0, 1e-9);
}

TEST(OdometrySimulator, YawDriftGrowsWithDistance) {
  OdometryNoiseSpec n;
  n.yaw_drift_deg_per_m = 0.03;
  n.yaw_noise_deg_per_sqrt_m = 0.05;
  const Pose2 end = driveOdometry(straight(100.0), n, 8);
  // 3 deg expected, random walk std 0.5 deg.
  EXPECT_NEAR(end.yaw / kDeg, 3.0, 3 * 0.05 * 10.0);
  // A heading error growing linearly bends the path: y ~ drift * L^2 / 2.
  EXPECT_NEAR(end.y, 0.03 * kDeg * 100.0 * 100.0 / 2.0, 1.0);
}

TEST(OdometrySimulator, TurnScaleErrorFromTurnsOnTheSpot) {
  // Ten U-turns on the spot (the route goes back and forth 5 times).
  RouteSpec r;
  r.waypoints = {{0, 0}, {2, 0}};
  r.laps = 5;
  r.spin_above_deg = 120;
  OdometryNoiseSpec n;
  n.turn_scale_error = 0.015;
  const Pose2 end = driveOdometry(r, n, 9);
  // The truth turns 9 x 180 deg (the last lap ends without a turn back): count from the spins.
  const double turned = 9.0 * M_PI;
  EXPECT_NEAR(wrapAngle(end.yaw - M_PI), wrapAngle(0.015 * turned), 1e-6);
}

TEST(OdometrySimulator, RandomWalkSpreadMatchesTheConfiguredNoise) {
  OdometryNoiseSpec n;
  n.distance_noise_m_per_sqrt_m = 0.02;
  n.yaw_noise_deg_per_sqrt_m = 0.2;
  const int runs = 200;
  double sum = 0, sum2 = 0, ysum2 = 0;
  for (int i = 0; i < runs; ++i) {
    const Pose2 end = driveOdometry(straight(10.0), n, 100 + i);
    const double e = end.x - 10.0;
    sum += e;
    sum2 += e * e;
    ysum2 += end.yaw * end.yaw;
  }
  const double mean = sum / runs, sd = std::sqrt(sum2 / runs - mean * mean);
  const double want = 0.02 * std::sqrt(10.0);
  EXPECT_NEAR(mean, 0.0, 4 * want / std::sqrt(runs));
  EXPECT_NEAR(sd / want, 1.0, 0.2);  // 200 samples: the sd is known to about 5 %
  EXPECT_NEAR(std::sqrt(ysum2 / runs) / (0.2 * kDeg * std::sqrt(10.0)), 1.0, 0.2);
}

TEST(OdometrySimulator, SameSeedSameOdometry) {
  OdometryNoiseSpec n;
  n.distance_noise_m_per_sqrt_m = 0.02;
  n.yaw_noise_deg_per_sqrt_m = 0.2;
  const Pose2 a = driveOdometry(straight(20.0), n, 5), b = driveOdometry(straight(20.0), n, 5);
  const Pose2 c = driveOdometry(straight(20.0), n, 6);
  EXPECT_EQ(a.x, b.x);
  EXPECT_EQ(a.yaw, b.yaw);
  EXPECT_NE(a.x, c.x);
}

TEST(RouteTrajectory, RespectsSpeedAndYawRateLimitsAndIsContinuous) {
  RouteSpec r;
  r.waypoints = {{4, 3.5}, {36, 3.5}, {36, 16.5}, {4, 16.5}};
  r.laps = 2;
  r.max_speed_mps = 1.4;
  const RouteTrajectory traj(r);
  Pose2 prev = traj.at(0).pose;
  double max_v = 0, max_w = 0, max_jump = 0;
  for (double t = 0.01; t <= traj.duration_s(); t += 0.01) {
    const RobotState s = traj.at(t);
    max_v = std::max(max_v, s.speed_mps);
    max_w = std::max(max_w, std::fabs(s.yaw_rate_rad_s));
    max_jump = std::max(max_jump, std::hypot(s.pose.x - prev.x, s.pose.y - prev.y));
    prev = s.pose;
  }
  EXPECT_LE(max_v, 1.4 + 1e-9);
  EXPECT_GT(max_v, 1.39);
  EXPECT_LE(max_w, 45.0 * kDeg + 1e-9);
  EXPECT_LE(max_jump, 1.4 * 0.01 + 1e-6);
  const RobotState end = traj.at(traj.duration_s());
  EXPECT_NEAR(end.pose.x, 4.0, 1e-6);
  EXPECT_NEAR(end.pose.y, 3.5, 1e-6);
  EXPECT_NEAR(end.speed_mps, 0.0, 1e-9);
  EXPECT_NEAR(traj.length_m(), end.distance_m, 1e-6);
  // Two laps of 2 x (32 + 13) m, minus what the rounded corners cut.
  EXPECT_NEAR(traj.length_m(), 180.0 - 7 * 1.5 * (2 - M_PI / 2), 1e-6);  // 7 corners between the ends
}

}  // namespace
}  // namespace visualloc
