// The EKF's online odometry calibration (EkfOptions::estimate_odometry_errors)
// against the errors the simulator really put into the odometry: the
// warehouse_loop scenario's wheel odometry (libvisualloc/scenarios/
// warehouse_loop.yaml: distance scale +1.2 %, turn scale +1.5 %, yaw drift
// 0.03 deg/m, plus random walk), driven once around the route, with a pose
// measurement from the ground truth every 0.2 s (2 cm, 0.6 deg of noise: what
// the tags give where they are dense), as the filter's own measurements.
#include <cmath>
#include <cstdio>
#include <random>

#include <gtest/gtest.h>

#include "visualloc/fusion/ekf_filter.h"
#include "visualloc/sim/simulator.h"

namespace visualloc {
namespace {

// One lap of the scenario with simulator seed `seed`: the filter's final
// (scale, turn, drift [rad/m]) estimate.
Eigen::Vector3d learntOdometryErrors(const Scenario& scenario, std::uint64_t seed) {
  SimulationOptions options;
  options.seed = seed;
  const SimulatedRun run = simulate(scenario, options);
  EXPECT_GT(run.odometry.size(), 1000u);
  EXPECT_EQ(run.odometry.size(), run.groundtruth.size()) << "odometry and truth at the same stamps";
  EkfFilter f;
  constexpr double kSigmaM = 0.02, kSigmaRad = 0.01;
  const Cov3 R = Eigen::Vector3d(kSigmaM * kSigmaM, kSigmaM * kSigmaM, kSigmaRad * kSigmaRad).asDiagonal();
  std::mt19937 rng(static_cast<unsigned>(seed) + 100);
  std::normal_distribution<double> n(0.0, 1.0);
  const TimeNs period_ns = 200000000;  // a measurement every 0.2 s
  TimeNs next_ns = run.groundtruth.front().stamp_ns;
  f.setPose(run.groundtruth.front().stamp_ns, toPose2(run.groundtruth.front().pose), R);
  for (std::size_t i = 0; i < run.odometry.size() && i < run.groundtruth.size(); ++i) {
    f.addOdometry(run.odometry[i].stamp_ns, run.odometry[i].pose);
    if (run.groundtruth[i].stamp_ns < next_ns) continue;
    const Pose2 t = toPose2(run.groundtruth[i].pose);
    f.addMeasurement(PlanarMeasurement{
        run.groundtruth[i].stamp_ns, Pose2{t.x + kSigmaM * n(rng), t.y + kSigmaM * n(rng), t.yaw + kSigmaRad * n(rng)},
        R, 3});
    next_ns += period_ns;
  }
  const std::optional<EkfState> s = f.current();
  EXPECT_TRUE(s.has_value());
  std::printf("seed %d: %.0f m in %.0f s: scale %.5f, turn %.5f, drift %.6f rad/m (1 sigma %.5f %.5f %.6f)\n",
              static_cast<int>(seed), run.driven_m,
              nsToSeconds(run.odometry.back().stamp_ns - run.odometry.front().stamp_ns), s->odom_error(0),
              s->odom_error(1), s->odom_error(2), std::sqrt(s->P_full(3, 3)), std::sqrt(s->P_full(4, 4)),
              std::sqrt(s->P_full(5, 5)));
  return s ? s->odom_error : Eigen::Vector3d::Zero();
}

// Over four simulator seeds (seeds 1-4, not chosen): the distance and turn
// scale errors within 30 % in every run, and the mean of each of the three
// within 30 %. The yaw drift is the weakest (one lap, 1 sigma ~23 %) and
// comes out low: -23 % to +7 % a run here, -12 % on average.
TEST(EkfOdometryErrors, LearntWithinThirtyPercentOfTheSimulatedOnes) {
  const Scenario scenario = loadScenario(resolveScenarioPath("warehouse_loop"));
  const OdometryNoiseSpec& truth = scenario.noise.odometry;
  const Eigen::Vector3d expected(truth.scale_error, truth.turn_scale_error, truth.yaw_drift_deg_per_m * M_PI / 180.0);
  ASSERT_GT(expected.minCoeff(), 0.0) << "the scenario's odometry has all three errors";
  const char* names[3] = {"distance scale error", "turn scale error", "yaw drift [rad/m]"};
  Eigen::Vector3d sum = Eigen::Vector3d::Zero();
  const int runs = 4;
  for (int seed = 1; seed <= runs; ++seed) {
    const Eigen::Vector3d e = learntOdometryErrors(scenario, seed);
    sum += e;
    for (int k = 0; k < 2; ++k) EXPECT_NEAR(e(k), expected(k), 0.3 * expected(k)) << names[k] << ", seed " << seed;
  }
  const Eigen::Vector3d mean = sum / runs;
  for (int k = 0; k < 3; ++k) {
    std::printf("%-22s mean of %d runs %.6f, simulated %.6f: %+.0f %%\n", names[k], runs, mean(k), expected(k),
                100.0 * (mean(k) / expected(k) - 1.0));
    EXPECT_NEAR(mean(k), expected(k), 0.3 * expected(k)) << names[k];
  }
}

}  // namespace
}  // namespace visualloc
