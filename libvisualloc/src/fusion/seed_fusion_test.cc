// The thesis algorithm, rule by rule (doc/seed.md, mode `seed`).
#include "visualloc/fusion/seed_fusion.h"

#include <gtest/gtest.h>

namespace visualloc {
namespace {

TEST(SeedFusion, DistanceWeightsInThreeRanges) {
  SeedFusion f;
  EXPECT_EQ(f.weightFor(0.5), 3.0);
  EXPECT_EQ(f.weightFor(1.5), 2.0);
  EXPECT_EQ(f.weightFor(4.0), 1.0);
}

TEST(SeedFusion, CircularMeanOfYawAcrossPi) {
  SeedFusion f;
  // 179 deg and -179 deg average to 180 deg, not 0.
  f.addVisual({{Pose2{1, 0, 179 * M_PI / 180}, 3.0}, {Pose2{3, 0, -179 * M_PI / 180}, 3.0}});
  ASSERT_TRUE(f.estimate());
  EXPECT_NEAR(std::abs(f.estimate()->yaw), M_PI, 1e-9);
  EXPECT_NEAR(f.estimate()->x, 2.0, 1e-9);
}

TEST(SeedFusion, WeightedMeanOfPositions) {
  SeedFusion f;
  // near (w 3) at x=0 and far (w 1) at x=4: mean 1.
  f.addVisual({{Pose2{0, 0, 0}, 0.5}, {Pose2{4, 0, 0}, 5.0}});
  EXPECT_NEAR(f.estimate()->x, 1.0, 1e-9);
}

TEST(SeedFusion, DiskDropsFarEstimates) {
  SeedFusion f;
  f.setPose(Pose2{0, 0, 0});
  EXPECT_EQ(f.addVisual({{Pose2{3.5, 0, 0}, 1.5}}), 0);                 // beyond 3 m
  EXPECT_EQ(f.addVisual({{Pose2{0.5, 0, 35 * M_PI / 180}, 1.5}}), 0);  // beyond 30 deg
  EXPECT_NEAR(f.estimate()->x, 0.0, 1e-12);
  EXPECT_EQ(f.addVisual({{Pose2{0.5, 0, 0}, 1.5}}), 1);
}

TEST(SeedFusion, OdometryWeightZeroForNearTagsElseFixed) {
  SeedFusion f;
  f.setPose(Pose2{0, 0, 0});
  f.addVisual({{Pose2{1.0, 0, 0}, 0.5}});  // near: odometry weight 0 -> takes the visual
  EXPECT_NEAR(f.estimate()->x, 1.0, 1e-12);
  f.setPose(Pose2{0, 0, 0});
  f.addVisual({{Pose2{1.0, 0, 0}, 5.0}});  // far: w 1 vs odometry 1.5 -> 0.4
  EXPECT_NEAR(f.estimate()->x, 1.0 / 2.5, 1e-12);
}

TEST(SeedFusion, FollowsOdometryAloneWithoutTags) {
  SeedFusion f;
  f.setPose(Pose2{1, 1, M_PI / 2});
  f.addOdometry(0, toPose3(Pose2{5, 5, 0}));
  f.addOdometry(1, toPose3(Pose2{6, 5, 0}));  // 1 m forward in the robot frame
  EXPECT_NEAR(f.estimate()->x, 1.0, 1e-12);
  EXPECT_NEAR(f.estimate()->y, 2.0, 1e-12);
}

}  // namespace
}  // namespace visualloc
