// evaluate's figures on hand-made trajectories whose errors are known.
#include <cmath>

#include <gtest/gtest.h>

#include "visualloc/core/error.h"
#include "visualloc/eval/trajectory_metrics.h"

namespace visualloc {
namespace {

constexpr double kDeg = M_PI / 180.0;
constexpr TimeNs kT0 = 5'000'000'000LL;

// Truth: 1 m/s along x, heading +x, at 10 Hz for `seconds`.
std::vector<StampedPose> straightTruth(double seconds) {
  std::vector<StampedPose> out;
  for (int i = 0; i <= static_cast<int>(seconds * 10); ++i)
    out.push_back(StampedPose{kT0 + i * 100'000'000LL, toPose3(Pose2{0.1 * i, 0.0, 0.0})});
  return out;
}

TEST(TrajectoryMetrics, ConstantOffsetAndYawError) {
  const auto truth = straightTruth(10.0);
  std::vector<StampedPose> est;
  // Between truth samples (interpolation), 0.3 m to the left, 2 deg off.
  for (int i = 0; i < 50; ++i) {
    const TimeNs t = kT0 + 50'000'000LL + i * 200'000'000LL;
    est.push_back(StampedPose{t, toPose3(Pose2{nsToSeconds(t - kT0), 0.3, 2.0 * kDeg})});
  }
  const TrajectoryMetrics m = evaluateTrajectory(truth, est);
  EXPECT_EQ(m.n, 50u);
  EXPECT_NEAR(m.pos_rmse_m, 0.3, 1e-9);
  EXPECT_NEAR(m.pos_max_m, 0.3, 1e-9);
  EXPECT_NEAR(m.yaw_rmse_deg, 2.0, 1e-9);
  EXPECT_FALSE(m.jump_ns.has_value());
  EXPECT_FALSE(m.converge_s.has_value());
}

TEST(TrajectoryMetrics, RmseAndMaxOfKnownErrors) {
  const auto truth = straightTruth(10.0);
  // Errors 0.1, 0.2, 0.3, 0.4 m (along y) and yaw -1, +1, -1, +1 deg.
  std::vector<StampedPose> est;
  for (int i = 0; i < 4; ++i) {
    const TimeNs t = kT0 + (i + 1) * 1'000'000'000LL;
    est.push_back(StampedPose{t, toPose3(Pose2{nsToSeconds(t - kT0), 0.1 * (i + 1), (i % 2 ? 1 : -1) * kDeg})});
  }
  const TrajectoryMetrics m = evaluateTrajectory(truth, est);
  EXPECT_NEAR(m.pos_rmse_m, std::sqrt((0.01 + 0.04 + 0.09 + 0.16) / 4), 1e-9);
  EXPECT_NEAR(m.pos_mean_m, 0.25, 1e-9);
  EXPECT_NEAR(m.pos_max_m, 0.4, 1e-9);
  EXPECT_EQ(m.pos_max_stamp_ns, kT0 + 4'000'000'000LL);
  EXPECT_NEAR(m.yaw_rmse_deg, 1.0, 1e-9);
}

TEST(TrajectoryMetrics, YawErrorWrapsAroundPi) {
  std::vector<StampedPose> truth{{kT0, toPose3(Pose2{0, 0, 179 * kDeg})}, {kT0 + 1'000'000'000, toPose3(Pose2{0, 0, 179 * kDeg})}};
  const std::vector<StampedPose> est{{kT0 + 500'000'000, toPose3(Pose2{0, 0, -179 * kDeg})}};
  EXPECT_NEAR(evaluateTrajectory(truth, est).yaw_rmse_deg, 2.0, 1e-6);
}

TEST(TrajectoryMetrics, SkipsEarlyAndUnmatchedEstimates) {
  const auto truth = straightTruth(10.0);
  std::vector<StampedPose> est;
  est.push_back({kT0 - 1, truth[0].pose});                                         // before the truth
  est.push_back({kT0 + 1'000'000'000LL, toPose3(Pose2{1.0, 5.0, 0.0})});            // in the skipped second
  est.push_back({kT0 + 3'000'000'000LL, toPose3(Pose2{3.0, 0.2, 0.0})});            // counted
  est.push_back({truth.back().stamp_ns + 1, truth.back().pose});                    // after the truth
  EvaluationOptions o;
  o.skip_s = 2.0;
  const TrajectoryMetrics m = evaluateTrajectory(truth, est, o);
  EXPECT_EQ(m.n, 1u);
  EXPECT_EQ(m.n_unmatched, 3u);
  EXPECT_NEAR(m.pos_rmse_m, 0.2, 1e-9);
  EXPECT_THROW(evaluateTrajectory(truth, {est.front()}), InputError);
}

TEST(TrajectoryMetrics, KidnapIsDetectedInTheTruthAndConvergenceTimed) {
  // Truth jumps 5 m at t = 4 s. The estimate follows the old track for 3 s
  // (error 5 m), then is back on the truth (error 0.05 m) from t = 7 s.
  std::vector<StampedPose> truth, est;
  for (int i = 0; i <= 100; ++i) {
    const double t = 0.1 * i;
    const double x = t + (t >= 4.0 - 1e-9 ? 5.0 : 0.0);
    truth.push_back({kT0 + i * 100'000'000LL, toPose3(Pose2{x, 0, 0})});
    const double ex = t < 4.0 - 1e-9 ? t : t < 7.0 - 1e-9 ? t : x;
    est.push_back({kT0 + i * 100'000'000LL, toPose3(Pose2{ex, 0.05, 0})});
  }
  const TrajectoryMetrics m = evaluateTrajectory(truth, est);
  ASSERT_TRUE(m.jump_ns.has_value());
  EXPECT_EQ(m.jump_source, "truth");
  EXPECT_EQ(*m.jump_ns, kT0 + 40 * 100'000'000LL);
  ASSERT_TRUE(m.converge_s.has_value());
  EXPECT_NEAR(*m.converge_s, 3.0, 1e-9);
  EXPECT_NEAR(m.pos_max_m, std::hypot(5.0, 0.05), 1e-9);
}

TEST(TrajectoryMetrics, ASparseTruthIsNotASeriesOfJumps) {
  // Truth at 1 Hz of a robot at 1.2 m/s: every step is 1.2 m.
  std::vector<StampedPose> truth, est;
  for (int i = 0; i <= 20; ++i) truth.push_back({kT0 + i * 1'000'000'000LL, toPose3(Pose2{1.2 * i, 0, 0})});
  for (int i = 0; i < 40; ++i) {
    const double t = 0.5 * i + 0.25;
    est.push_back({kT0 + static_cast<TimeNs>(t * 1e9), toPose3(Pose2{1.2 * t, 0.1, 0})});
  }
  const TrajectoryMetrics m = evaluateTrajectory(truth, est);
  EXPECT_EQ(m.n, 40u);
  EXPECT_FALSE(m.jump_ns.has_value());
  EXPECT_NEAR(m.pos_rmse_m, 0.1, 1e-9);
}

TEST(TrajectoryMetrics, BadStartConvergenceAndAGivenJump) {
  // Starts 3 m off, error shrinks by 0.5 m a second; under 0.1 m from 6 s on.
  const auto truth = straightTruth(12.0);
  std::vector<StampedPose> est;
  for (int i = 0; i <= 120; ++i) {
    const double t = 0.1 * i;
    const double err = std::max(0.05, 3.0 - 0.5 * t);
    est.push_back({kT0 + i * 100'000'000LL, toPose3(Pose2{t, err, 0})});
  }
  const TrajectoryMetrics m = evaluateTrajectory(truth, est);
  ASSERT_TRUE(m.jump_ns.has_value());
  EXPECT_EQ(m.jump_source, "start");
  ASSERT_TRUE(m.converge_s.has_value());
  EXPECT_NEAR(*m.converge_s, 5.9, 0.1 + 1e-9);  // 3 - 0.5 t < 0.1  <=>  t > 5.8
  EvaluationOptions o;
  o.jump_at_ns = kT0 + 2'000'000'000LL;
  const TrajectoryMetrics g = evaluateTrajectory(truth, est, o);
  EXPECT_EQ(g.jump_source, "given");
  EXPECT_NEAR(*g.converge_s, *m.converge_s - 2.0, 1e-9);
}

TEST(TrajectoryMetrics, NoConvergenceWhenTheErrorStaysHighOrComesBack) {
  const auto truth = straightTruth(10.0);
  std::vector<StampedPose> est;
  for (int i = 0; i <= 100; ++i) {
    const double t = 0.1 * i;
    // Under the threshold for 0.5 s only (shorter than the 1 s hold), then off again.
    const double err = (t >= 3.0 && t < 3.5) ? 0.05 : 2.0;
    est.push_back({kT0 + i * 100'000'000LL, toPose3(Pose2{t, err, 0})});
  }
  const TrajectoryMetrics m = evaluateTrajectory(truth, est);
  EXPECT_EQ(m.jump_source, "start");
  EXPECT_FALSE(m.converge_s.has_value());
}

TEST(TrajectoryMetrics, OdometryAlignedAtTheFirstTruthPose) {
  // Odometry starts at the odom origin; the truth at (2, 3) facing +y.
  std::vector<StampedPose> truth, odo;
  for (int i = 0; i <= 10; ++i) {
    truth.push_back({kT0 + i * 100'000'000LL, toPose3(Pose2{2.0, 3.0 + 0.1 * i, M_PI / 2})});
    odo.push_back({kT0 + i * 100'000'000LL, toPose3(Pose2{0.1 * i, 0.0, 0.0})});
  }
  const auto aligned = alignOdometryAtStart(odo, truth);
  ASSERT_EQ(aligned.size(), odo.size());
  const TrajectoryMetrics m = evaluateTrajectory(truth, aligned);
  EXPECT_NEAR(m.pos_max_m, 0.0, 1e-12);
  EXPECT_NEAR(m.yaw_rmse_deg, 0.0, 1e-9);
}

}  // namespace
}  // namespace visualloc
