// The EKF against simulated truth it builds itself.
#include "visualloc/fusion/ekf_filter.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <vector>

namespace visualloc {
namespace {

constexpr TimeNs kMs = 1000000;

Cov3 diag(double sx, double sy, double syaw) { return Eigen::Vector3d(sx * sx, sy * sy, syaw * syaw).asDiagonal(); }

// Drives a filter along a circle with noisy odometry and noisy measurements
// drawn from exactly the noise the filter assumes; returns mean NEES.
double meanNees(unsigned seed) {
  EkfOptions o;
  EkfFilter f(o);
  std::mt19937 rng(seed);
  std::normal_distribution<double> n(0.0, 1.0);
  Pose2 truth{0, 0, 0}, odom{0, 0, 0};
  f.setPose(0, truth, diag(0.05, 0.05, 0.02));
  double nees = 0;
  int count = 0;
  for (int k = 1; k <= 3000; ++k) {
    const TimeNs t = k * 20 * kMs;
    const Pose2 step{0.02, 0.0, 0.004};  // 1 m/s, 0.2 rad/s at 50 Hz
    truth = compose(truth, step);
    const double dist = 0.02, rot = 0.004;
    const double floor_t = o.floor_trans_m_per_sqrt_s * o.floor_trans_m_per_sqrt_s * 0.02;
    // Along the step's chord (here the base's x): distance and turn noise;
    // across it, the turn's only (a wheeled base does not slide sideways).
    const double s_along = std::sqrt(o.a_tt * o.a_tt * dist + o.a_tr * o.a_tr * rot + floor_t);
    const double s_across = std::sqrt(o.a_tr * o.a_tr * rot + floor_t);
    const double sr = std::sqrt(o.a_rr * o.a_rr * rot + o.a_rt * o.a_rt * dist + o.floor_rot_rad_per_sqrt_s * o.floor_rot_rad_per_sqrt_s * 0.02);
    // odometry sees the step with noise (what the model assumes)
    odom = compose(odom, Pose2{step.x + s_along * n(rng), step.y + s_across * n(rng), step.yaw + sr * n(rng)});
    f.addOdometry(t, toPose3(odom));
    if (k % 5 == 0) {
      const Cov3 R = diag(0.03, 0.03, 0.01);
      PlanarMeasurement m{t, Pose2{truth.x + 0.03 * n(rng), truth.y + 0.03 * n(rng), truth.yaw + 0.01 * n(rng)}, R, 2};
      f.addMeasurement(m);
    }
    if (k > 100) {
      const auto s = f.current();
      const Eigen::Vector3d e(s->x.x - truth.x, s->x.y - truth.y, wrapAngle(s->x.yaw - truth.yaw));
      nees += e.dot(s->P.ldlt().solve(e));
      ++count;
    }
  }
  return nees / count;
}

TEST(EkfFilter, ConsistentWhenNoiseMatchesModel) {
  double sum = 0;
  for (unsigned s = 1; s <= 4; ++s) sum += meanNees(s);
  const double nees = sum / 4;
  EXPECT_GT(nees, 2.0);
  EXPECT_LT(nees, 4.0);
}

TEST(EkfFilter, DelayedMeasurementEqualsInOrder) {
  // The same measurement applied at its stamp while odometry has moved on
  // gives the same state as applying it in time order.
  auto run = [](bool delayed) {
    EkfFilter f;
    f.setPose(0, Pose2{0, 0, 0}, diag(0.2, 0.2, 0.1));
    const PlanarMeasurement m{500 * kMs, Pose2{0.6, 0.05, 0.02}, diag(0.02, 0.02, 0.01), 3};
    for (int k = 1; k <= 50; ++k) {
      const TimeNs t = k * 20 * kMs;
      if (!delayed && t > m.stamp_ns && t - 20 * kMs <= m.stamp_ns) f.addMeasurement(m);
      f.addOdometry(t, toPose3(Pose2{0.02 * k, 0, 0}));
    }
    if (delayed) EXPECT_EQ(f.addMeasurement(m), MeasurementOutcome::kApplied);
    return *f.current();
  };
  const EkfState a = run(false), b = run(true);
  EXPECT_NEAR(a.x.x, b.x.x, 1e-9);
  EXPECT_NEAR(a.x.y, b.x.y, 1e-9);
  EXPECT_NEAR(a.x.yaw, b.x.yaw, 1e-9);
  EXPECT_NEAR((a.P - b.P).norm(), 0.0, 1e-12);
}

TEST(EkfFilter, MeasurementAheadOfOdometryEqualsDelayed) {
  // An image stamped between two odometry samples that arrives before the
  // second (what the node sees when images come at their stamps) is applied
  // where the robot was at its stamp once the second sample brackets it:
  // the same state as when it arrives after both. The robot drives at 1 m/s
  // and brakes to 0.25 m/s at 500 ms: applied at the older sample's
  // odometry it would be 2.5 mm off, at the odometry extrapolated at 1 m/s
  // 7.5 mm off (what it is applied at until the next sample comes).
  auto odomAt = [](int k) { return k <= 25 ? 0.02 * k : 0.5 + 0.005 * (k - 25); };
  auto run = [&](bool early) {
    EkfFilter f;
    f.setPose(0, Pose2{0, 0, 0}, diag(0.2, 0.2, 0.1));
    const PlanarMeasurement m{510 * kMs, Pose2{0.503, 0.01, 0.0}, diag(0.01, 0.01, 0.01), 3};
    for (int k = 1; k <= 50; ++k) {
      const TimeNs t = k * 20 * kMs;
      f.addOdometry(t, toPose3(Pose2{odomAt(k), 0, 0}));
      if (early && t == 500 * kMs) EXPECT_EQ(f.addMeasurement(m), MeasurementOutcome::kApplied);
    }
    if (!early) EXPECT_EQ(f.addMeasurement(m), MeasurementOutcome::kApplied);
    return *f.current();
  };
  const EkfState a = run(true), b = run(false);
  EXPECT_NEAR(a.x.x, b.x.x, 1e-9);
  EXPECT_NEAR(a.x.y, b.x.y, 1e-9);
  EXPECT_NEAR(a.x.yaw, b.x.yaw, 1e-9);
  EXPECT_NEAR((a.P_full - b.P_full).norm(), 0.0, 1e-12);
}

TEST(EkfFilter, SeveralLateMeasurementsAtOnceEqualInOrder) {
  // Four measurements (two cameras' images of the last second) arrive together
  // after the odometry has moved on, newest first and then shuffled: the
  // filter inserts each at its stamp and replays, and ends exactly where
  // applying them in time order ends, odometry-error states included. The
  // path turns, so that the replayed increments are not all alike.
  const std::vector<PlanarMeasurement> ms = {
      {300 * kMs, Pose2{0.31, 0.02, 0.05}, diag(0.03, 0.03, 0.01), 2},
      {420 * kMs, Pose2{0.43, 0.03, 0.08}, diag(0.02, 0.02, 0.01), 3},
      {430 * kMs, Pose2{0.44, 0.04, 0.09}, diag(0.04, 0.04, 0.02), 2},  // the other camera, 10 ms later
      {700 * kMs, Pose2{0.69, 0.08, 0.14}, diag(0.02, 0.02, 0.01), 2}};
  auto odomAt = [](int k) { return Pose2{0.02 * k, 0.0001 * k * k, 0.004 * k}; };
  auto run = [&](bool late) {
    EkfFilter f;
    f.setPose(0, Pose2{0, 0, 0}, diag(0.2, 0.2, 0.1));
    std::size_t next = 0;
    for (int k = 1; k <= 50; ++k) {
      const TimeNs t = k * 20 * kMs;
      f.addOdometry(t, toPose3(odomAt(k)));
      // In order: each measurement as soon as the odometry reaches its stamp.
      while (!late && next < ms.size() && ms[next].stamp_ns <= t) {
        EXPECT_EQ(f.addMeasurement(ms[next]), MeasurementOutcome::kApplied) << next;
        ++next;
      }
    }
    if (late) {
      for (const int i : {3, 0, 2, 1}) EXPECT_EQ(f.addMeasurement(ms[i]), MeasurementOutcome::kApplied) << i;
    }
    return *f.current();
  };
  const EkfState a = run(false), b = run(true);
  EXPECT_EQ(a.stamp_ns, b.stamp_ns);
  EXPECT_NEAR(a.x.x, b.x.x, 1e-9);
  EXPECT_NEAR(a.x.y, b.x.y, 1e-9);
  EXPECT_NEAR(a.x.yaw, b.x.yaw, 1e-9);
  EXPECT_NEAR((a.odom_error - b.odom_error).norm(), 0.0, 1e-9);
  EXPECT_NEAR((a.P_full - b.P_full).norm(), 0.0, 1e-12);
  // And they did move it: the state is not the odometry's dead reckoning.
  EkfFilter dead;
  dead.setPose(0, Pose2{0, 0, 0}, diag(0.2, 0.2, 0.1));
  for (int k = 1; k <= 50; ++k) dead.addOdometry(k * 20 * kMs, toPose3(odomAt(k)));
  EXPECT_GT(std::hypot(a.x.x - dead.current()->x.x, a.x.y - dead.current()->x.y), 0.01);
}

TEST(EkfFilter, GatesAFarMeasurementAndRelocalizesOnConsistentMultiTagEvidence) {
  EkfFilter f;
  f.setPose(0, Pose2{0, 0, 0}, diag(0.02, 0.02, 0.01));
  TimeNs t = 0;
  Pose2 odom{0, 0, 0};
  auto step = [&] {
    t += 20 * kMs;
    odom = compose(odom, Pose2{0.02, 0, 0});
    f.addOdometry(t, toPose3(odom));
  };
  for (int i = 0; i < 10; ++i) step();
  // The robot was carried 5 m away: the truth is odometry + (0, 5).
  auto truth = [&] { return Pose2{odom.x, odom.y + 5.0, odom.yaw}; };
  // Lone tags never move it.
  for (int i = 0; i < 10; ++i) {
    step();
    EXPECT_EQ(f.addMeasurement({t, truth(), diag(0.02, 0.02, 0.01), 1}), MeasurementOutcome::kGated);
  }
  EXPECT_NEAR(f.current()->x.y, 0.0, 0.05);
  // Multi-tag evidence that agrees with itself does, after reloc_count.
  MeasurementOutcome last = MeasurementOutcome::kGated;
  for (int i = 0; i < 3; ++i) {
    step();
    last = f.addMeasurement({t, truth(), diag(0.02, 0.02, 0.01), 3});
  }
  EXPECT_EQ(last, MeasurementOutcome::kRelocalized);
  EXPECT_NEAR(f.current()->x.y, 5.0, 0.05);
  EXPECT_EQ(f.relocalizations(), 1);
}

// A gated measurement puts the prediction in doubt for doubt_s of robot time
// (the localizer then searches whole frames); an applied one does not; a
// relocalization or an operator's pose ends the doubt.
TEST(EkfFilter, InDoubtForDoubtSecondsAfterAGatedMeasurement) {
  EkfOptions o;
  o.doubt_s = 0.5;
  EkfFilter f(o);
  f.setPose(0, Pose2{0, 0, 0}, diag(0.02, 0.02, 0.01));
  TimeNs t = 0;
  Pose2 odom{0, 0, 0};
  auto step = [&] {
    t += 20 * kMs;
    odom = compose(odom, Pose2{0.02, 0, 0});
    f.addOdometry(t, toPose3(odom));
  };
  for (int i = 0; i < 10; ++i) step();
  EXPECT_EQ(f.addMeasurement({t, odom, diag(0.02, 0.02, 0.01), 2}), MeasurementOutcome::kApplied);
  EXPECT_FALSE(f.inDoubt(t));
  // A lone tag 5 m off (a kidnap, or a moved tag): gated; in doubt from its
  // stamp for 0.5 s, not after.
  step();
  const TimeNs gated_at = t;
  EXPECT_EQ(f.addMeasurement({t, Pose2{odom.x, odom.y + 5.0, 0}, diag(0.02, 0.02, 0.01), 1}),
            MeasurementOutcome::kGated);
  EXPECT_TRUE(f.inDoubt(gated_at));
  EXPECT_TRUE(f.inDoubt(gated_at + 500 * kMs));
  EXPECT_FALSE(f.inDoubt(gated_at + 520 * kMs));
  // An operator's pose ends it.
  f.setPose(t, odom, diag(0.02, 0.02, 0.01));
  EXPECT_FALSE(f.inDoubt(t));
  // Several-tag evidence gated until the filter relocalizes: in doubt all
  // along (however long it takes), and no longer once relocalized.
  for (int i = 0; i < 3; ++i) {
    step();
    const MeasurementOutcome r = f.addMeasurement({t, Pose2{odom.x, odom.y + 5.0, 0}, diag(0.02, 0.02, 0.01), 3});
    if (i < 2) {
      EXPECT_EQ(r, MeasurementOutcome::kGated);
      EXPECT_TRUE(f.inDoubt(t + 2000 * kMs)) << "several-tag evidence gated in a row: in doubt";
    } else {
      EXPECT_EQ(r, MeasurementOutcome::kRelocalized);
    }
  }
  EXPECT_FALSE(f.inDoubt(t));
}

TEST(EkfFilter, LostFilterInitializesOnlyFromSeveralTags) {
  EkfFilter f;
  f.addOdometry(10 * kMs, toPose3(Pose2{}));
  f.addOdometry(30 * kMs, toPose3(Pose2{}));
  EXPECT_EQ(f.addMeasurement({20 * kMs, Pose2{3, 4, 1}, diag(0.02, 0.02, 0.01), 1}), MeasurementOutcome::kIgnoredLost);
  EXPECT_FALSE(f.initialized());
  EXPECT_FALSE(f.current().has_value());
  EXPECT_EQ(f.addMeasurement({20 * kMs, Pose2{3, 4, 1}, diag(0.02, 0.02, 0.01), 2}), MeasurementOutcome::kInitialized);
  ASSERT_TRUE(f.current().has_value());
  EXPECT_NEAR(f.current()->x.x, 3.0, 1e-9);
  EXPECT_EQ(f.current()->stamp_ns, 30 * kMs);
}

TEST(EkfFilter, DropsMeasurementsOlderThanItsHistory) {
  EkfOptions o;
  o.history_s = 1.0;
  EkfFilter f(o);
  f.setPose(0, Pose2{}, diag(0.1, 0.1, 0.1));
  for (int k = 1; k <= 200; ++k) f.addOdometry(k * 20 * kMs, toPose3(Pose2{}));
  EXPECT_EQ(f.addMeasurement({100 * kMs, Pose2{}, diag(0.02, 0.02, 0.01), 2}), MeasurementOutcome::kTooOld);
  EXPECT_EQ(f.droppedTooOld(), 1);
}

TEST(EkfFilter, CovarianceGrowsWithoutMeasurements) {
  EkfFilter f;
  f.setPose(0, Pose2{}, diag(0.01, 0.01, 0.01));
  const double p0 = f.current()->P.trace();
  for (int k = 0; k <= 500; ++k) f.addOdometry(k * 20 * kMs, toPose3(Pose2{0.02 * k, 0, 0}));
  EXPECT_GT(f.current()->P.trace(), p0 * 1.5);
  EXPECT_NEAR(f.current()->x.x, 10.0, 1e-9);
}

}  // namespace
}  // namespace visualloc
