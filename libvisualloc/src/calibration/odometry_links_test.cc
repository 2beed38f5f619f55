// The odometry links' noise model against the simulator's odometry
// (sim/odometry_simulator.h), run many times: the covariance propagated
// through the steps (odometry_links.h) is the one the errors really have,
// notably after a turn on the spot followed by a straight run, where the
// heading error of the turn moves the run sideways.
#include "calibration/odometry_links.h"

#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "visualloc/sim/odometry_simulator.h"

namespace visualloc {
namespace {

constexpr double kDeg = M_PI / 180.0;

// The true steps: a 90 deg turn on the spot in 50 steps, then 1.5 m straight in 50.
std::vector<Pose2> trueSteps() {
  std::vector<Pose2> steps;
  for (int i = 0; i < 50; ++i) steps.push_back(Pose2{0.0, 0.0, 0.5 * M_PI / 50});
  for (int i = 0; i < 50; ++i) steps.push_back(Pose2{1.5 / 50, 0.0, 0.0});
  return steps;
}

TEST(OdometryLinks, PropagatedCovarianceMatchesTheSimulatedOdometry) {
  OdometryNoiseSpec noise;  // random walk only: the systematic errors are estimated, not noise
  noise.distance_noise_m_per_sqrt_m = 0.01;
  noise.yaw_noise_deg_per_sqrt_rad = 0.3;
  noise.yaw_noise_deg_per_sqrt_m = 0.05;
  noise.distance_noise_m_per_sqrt_rad = 0.005;  // the turn on the spot drags the base
  CalibrationOptions options;
  options.odom_sigma_per_sqrt_m = 0.01;
  options.odom_sigma_m_per_sqrt_rad = 0.005;
  options.odom_sigma_rad_per_sqrt_rad = 0.3 * kDeg;
  options.odom_sigma_rad_per_sqrt_m = 0.05 * kDeg;
  options.odom_lateral_sigma_per_sqrt_m = 0.0;
  options.odom_min_sigma_m = options.odom_min_lateral_sigma_m = 1e-9;
  options.odom_min_sigma_rad = 1e-9;

  const std::vector<Pose2> truth = trueSteps();
  Pose2 end{0.0, 0.0, 0.0};
  std::vector<Pose3> steps;
  for (const Pose2& s : truth) {
    end = compose(end, s);
    steps.push_back(toPose3(s));
  }
  const Eigen::Matrix3d predicted = calib::odometryCovariance(steps, options);

  // Error of the odometry's end pose in the true end frame: (x, y, yaw).
  constexpr int kRuns = 4000;
  Eigen::Matrix3d empirical = Eigen::Matrix3d::Zero();
  for (int run = 0; run < kRuns; ++run) {
    OdometrySimulator odo(noise, 1000 + run);
    for (const Pose2& s : truth) odo.step(s);
    const Pose2 e = between(end, odo.pose());
    const Eigen::Vector3d v(e.x, e.y, e.yaw);
    empirical += v * v.transpose() / kRuns;
  }
  // The heading error of the turn (0.3 deg/sqrt(rad) * sqrt(pi/2) = 0.38 deg)
  // moves the 1.5 m run sideways by ~1 cm: as much as the distance noise
  // (1.2 cm) moves it forward.
  EXPECT_GT(std::sqrt(predicted(1, 1)), 0.008);
  for (int i = 0; i < 3; ++i)
    EXPECT_NEAR(std::sqrt(empirical(i, i)), std::sqrt(predicted(i, i)), 0.1 * std::sqrt(predicted(i, i)))
        << "axis " << i;
  // The sideways error and the yaw error are correlated (one causes the other).
  const double corr_pred = predicted(1, 2) / std::sqrt(predicted(1, 1) * predicted(2, 2));
  const double corr_emp = empirical(1, 2) / std::sqrt(empirical(1, 1) * empirical(2, 2));
  EXPECT_NEAR(corr_emp, corr_pred, 0.1);
  std::printf("predicted std %.2f mm, %.2f mm, %.3f deg (corr y-yaw %.2f); simulated %.2f mm, %.2f mm, %.3f deg (%.2f)\n",
              std::sqrt(predicted(0, 0)) * 1e3, std::sqrt(predicted(1, 1)) * 1e3, std::sqrt(predicted(2, 2)) / kDeg,
              corr_pred, std::sqrt(empirical(0, 0)) * 1e3, std::sqrt(empirical(1, 1)) * 1e3,
              std::sqrt(empirical(2, 2)) / kDeg, corr_emp);
}

TEST(OdometryLinks, LinksBreakAtOdometryGaps) {
  std::vector<StampedPose> odometry;
  for (int i = 0; i <= 10; ++i) {
    if (i == 6) continue;  // a 40 ms hole
    odometry.push_back({1000000000LL + i * 20000000LL, toPose3(Pose2{0.01 * i, 0.0, 0.0})});
  }
  std::vector<calib::Frame> frames(3);
  frames[0].stamp_ns = 1000000000LL + 10000000LL;   // between samples 0 and 1
  frames[1].stamp_ns = 1000000000LL + 90000000LL;   // between 4 and 5
  frames[2].stamp_ns = 1000000000LL + 190000000LL;  // between 9 and 10, across the hole
  CalibrationOptions options;
  options.max_odometry_gap_s = 0.03;
  const auto links = calib::buildOdometryLinks(frames, odometry, options);
  ASSERT_EQ(links.size(), 1u);
  EXPECT_EQ(links[0].frame_i, 0);
  EXPECT_EQ(links[0].frame_j, 1);
  ASSERT_EQ(links[0].steps.size(), 5u);  // 10 ms, 3 x 20 ms, 10 ms
  Pose3 composed = Pose3::Identity();
  for (const Pose3& s : links[0].steps) composed = composed * s;
  EXPECT_NEAR(composed.translation().x(), 0.04, 1e-12);
  EXPECT_TRUE(composed.isApprox(links[0].increment, 1e-12));
}

}  // namespace
}  // namespace visualloc
