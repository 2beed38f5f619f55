// The published pose's rules (localizer/output_smoother.h) against values
// computed by hand: a correction spread out at the speed limit, what is
// taken at once, the first fix withheld until sure.
#include "localizer/output_smoother.h"

#include <gtest/gtest.h>

#include <cmath>

namespace visualloc {
namespace {

constexpr TimeNs kMs = 1000000;

EkfState state(const Pose2& x, double sigma_m) {
  EkfState s;
  s.x = x;
  s.P = Eigen::Vector3d(sigma_m * sigma_m, sigma_m * sigma_m, 1e-4).asDiagonal();
  return s;
}

Pose2 published(const OutputSmoother& o, TimeNs t, const Pose2& odom, const EkfState& s) {
  const auto e = o.estimate(t, odom, s, 2);
  EXPECT_TRUE(e.has_value());
  return e ? toPose2(e->T_map_base) : Pose2{};
}

TEST(OutputSmoother, ACorrectionIsSpreadOutAtTheSpeedLimitAndItsRestReported) {
  LocalizerOptions o;
  o.max_correction_speed_mps = 0.5;
  OutputSmoother sm(o);
  const Pose2 odom{0, 0, 0};  // standing still: only the filter moves
  for (int k = 0; k < 5; ++k) sm.update(k * 20 * kMs, odom, state({1.0, 2.0, 0.0}, 0.02), 0, 0);
  // The filter corrects by 0.2 m (tags seen again): 0.5 m/s * 20 ms = 10 mm a step.
  const EkfState corrected = state({1.2, 2.0, 0.0}, 0.02);
  sm.update(5 * 20 * kMs, odom, corrected, 0, 0);
  Pose2 p = published(sm, 5 * 20 * kMs, odom, corrected);
  EXPECT_NEAR(p.x, 1.01, 1e-9);
  EXPECT_NEAR(p.y, 2.0, 1e-9);
  // The 0.19 m not yet applied is in the covariance.
  const auto e = sm.estimate(5 * 20 * kMs, odom, corrected, 2);
  EXPECT_NEAR(e->covariance(0, 0), 0.02 * 0.02 + 0.19 * 0.19, 1e-9);
  for (int k = 6; k <= 24; ++k) sm.update(k * 20 * kMs, odom, corrected, 0, 0);
  p = published(sm, 24 * 20 * kMs, odom, corrected);
  EXPECT_NEAR(p.x, 1.2, 1e-9) << "20 steps of 10 mm";
}

TEST(OutputSmoother, OperatorPosesAndFarRelocalizationsAreTakenAtOnce) {
  LocalizerOptions o;
  o.max_smoothed_relocalization_m = 1.0;
  const Pose2 odom{0, 0, 0};
  for (const bool operator_pose : {true, false}) {
    OutputSmoother sm(o);
    for (int k = 0; k < 5; ++k) sm.update(k * 20 * kMs, odom, state({1.0, 2.0, 0.0}, 0.02), 0, 0);
    const EkfState moved = state({4.0, 2.0, 0.0}, 0.02);  // 3 m away
    sm.update(5 * 20 * kMs, odom, moved, operator_pose ? 0 : 1, operator_pose ? 1 : 0);
    EXPECT_NEAR(published(sm, 5 * 20 * kMs, odom, moved).x, 4.0, 1e-9) << operator_pose;
  }
  // A relocalization by 0.3 m (< 1 m) is a correction like any other: spread out.
  OutputSmoother sm(o);
  for (int k = 0; k < 5; ++k) sm.update(k * 20 * kMs, odom, state({1.0, 2.0, 0.0}, 0.02), 0, 0);
  const EkfState near = state({1.3, 2.0, 0.0}, 0.02);
  sm.update(5 * 20 * kMs, odom, near, 1, 0);
  EXPECT_NEAR(published(sm, 5 * 20 * kMs, odom, near).x, 1.01, 1e-9);
}

TEST(OutputSmoother, AFixFromTagsIsWithheldUntilSureThenTakenAsIs) {
  LocalizerOptions o;
  o.first_fix_max_sigma_m = 0.05;
  OutputSmoother sm(o);
  const Pose2 odom{0, 0, 0};
  const EkfState unsure = state({1.0, 2.0, 0.0}, 0.2);  // sigma_xy = 0.28 m
  sm.startFixFromTags(unsure);
  sm.update(0, odom, unsure, 0, 0);
  EXPECT_FALSE(sm.estimate(0, odom, unsure, 1).has_value());
  const EkfState sure = state({1.1, 2.0, 0.0}, 0.03);  // sigma_xy = 0.042 m
  sm.update(20 * kMs, odom, sure, 0, 0);
  EXPECT_NEAR(published(sm, 20 * kMs, odom, sure).x, 1.1, 1e-9) << "the first published pose is the filter's";
  // A rough operator pose (1 m) is a prior, not a fix; a precise one is published at once.
  sm.operatorPose(Eigen::Vector3d(1.0, 1.0, 0.1).asDiagonal());
  const EkfState rough = state({5.0, 5.0, 0.0}, 1.0);
  sm.update(40 * kMs, odom, rough, 0, 1);
  EXPECT_FALSE(sm.estimate(40 * kMs, odom, rough, 0).has_value());
  sm.operatorPose(Eigen::Vector3d(1e-4, 1e-4, 1e-4).asDiagonal());
  const EkfState precise = state({5.0, 5.0, 0.0}, 0.01);
  sm.update(60 * kMs, odom, precise, 0, 2);
  EXPECT_NEAR(published(sm, 60 * kMs, odom, precise).x, 5.0, 1e-9);
}

TEST(OutputSmoother, TheOdometryCarriesThePublishedPoseAndALostFilterResetsIt) {
  LocalizerOptions o;
  OutputSmoother sm(o);
  for (int k = 0; k < 5; ++k) sm.update(k * 20 * kMs, Pose2{0.02 * k, 0, 0}, state({1.0 + 0.02 * k, 2.0, 0.0}, 0.02), 0, 0);
  // The filter agrees with the odometry: the published pose is the filter's, T_map_odom consistent.
  const EkfState s = state({1.08, 2.0, 0.0}, 0.02);
  const auto e = sm.estimate(4 * 20 * kMs, Pose2{0.08, 0, 0}, s, 2);
  ASSERT_TRUE(e.has_value());
  EXPECT_NEAR(e->T_map_base.translation().x(), 1.08, 1e-9);
  EXPECT_NEAR(e->T_map_odom.translation().x(), 1.0, 1e-9);
  sm.update(5 * 20 * kMs, Pose2{0.1, 0, 0}, std::nullopt, 0, 0);
  EXPECT_FALSE(sm.estimate(5 * 20 * kMs, Pose2{0.1, 0, 0}, std::nullopt, 0).has_value());
}

}  // namespace
}  // namespace visualloc
