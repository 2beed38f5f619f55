// Pins each convention of the project with a round trip (doc/formats.md,
// "Frames and conventions").
#include <gtest/gtest.h>

#include <cmath>

#include "visualloc/core/covariance.h"
#include "visualloc/core/tag_geometry.h"
#include "visualloc/core/time.h"
#include "visualloc/core/transform.h"

namespace visualloc {
namespace {

TEST(Quaternion, FileOrderIsXyzw) {
  // 90 deg about z: [x, y, z, w] = [0, 0, sin45, cos45].
  const double s = std::sqrt(0.5);
  const Eigen::Quaterniond q = quaternionFromXyzw({0.0, 0.0, s, s});
  const Eigen::Vector3d x_rotated = q * Eigen::Vector3d::UnitX();
  EXPECT_NEAR(x_rotated.y(), 1.0, 1e-12);
  const auto back = quaternionToXyzw(q);
  EXPECT_DOUBLE_EQ(back[2], s);
  EXPECT_DOUBLE_EQ(back[3], s);
}

TEST(Transform, NamingMapsChildIntoParent) {
  // T_map_base: the robot 2 m along map x, turned 90 deg left. A point 1 m in
  // front of the robot (base x) is at map (2, 1).
  const Pose3 T_map_base = toPose3(Pose2{2.0, 0.0, M_PI / 2});
  const Eigen::Vector3d p_map = T_map_base * Eigen::Vector3d(1.0, 0.0, 0.0);
  EXPECT_NEAR(p_map.x(), 2.0, 1e-12);
  EXPECT_NEAR(p_map.y(), 1.0, 1e-12);
}

TEST(Transform, Pose2RoundTripsThroughPose3) {
  const Pose2 a{1.5, -2.0, 3.0};
  const Pose2 b = toPose2(toPose3(a));
  EXPECT_NEAR(a.x, b.x, 1e-12);
  EXPECT_NEAR(a.y, b.y, 1e-12);
  EXPECT_NEAR(a.yaw, b.yaw, 1e-12);
}

TEST(Transform, PlanarComposeMatches3D) {
  const Pose2 a{1.0, 2.0, 0.7}, b{-0.3, 0.4, -2.9};
  const Pose2 ab = compose(a, b);
  const Pose2 ab3 = toPose2(toPose3(a) * toPose3(b));
  EXPECT_NEAR(ab.x, ab3.x, 1e-12);
  EXPECT_NEAR(ab.y, ab3.y, 1e-12);
  EXPECT_NEAR(wrapAngle(ab.yaw - ab3.yaw), 0.0, 1e-12);
  const Pose2 back = between(a, ab);
  EXPECT_NEAR(back.x, b.x, 1e-12);
  EXPECT_NEAR(back.y, b.y, 1e-12);
  EXPECT_NEAR(wrapAngle(back.yaw - b.yaw), 0.0, 1e-12);
}

TEST(Transform, WrapAngleRange) {
  EXPECT_NEAR(wrapAngle(3 * M_PI), M_PI, 1e-12);
  EXPECT_NEAR(wrapAngle(-M_PI), M_PI, 1e-12);
  EXPECT_NEAR(wrapAngle(0.5 + 4 * M_PI), 0.5, 1e-12);
}

TEST(TagFrame, CornerOrderAndFace) {
  // Seen from the front (looking along -z of the tag), x right, y up:
  // corner 0 bottom-left, 1 bottom-right, 2 top-right, 3 top-left.
  const auto c = tagCornersInTag(0.2);
  EXPECT_EQ(c[0], Eigen::Vector3d(-0.1, -0.1, 0));
  EXPECT_EQ(c[1], Eigen::Vector3d(0.1, -0.1, 0));
  EXPECT_EQ(c[2], Eigen::Vector3d(0.1, 0.1, 0));
  EXPECT_EQ(c[3], Eigen::Vector3d(-0.1, 0.1, 0));
  // The corners wind counter-clockwise about +z (the face normal).
  const Eigen::Vector3d n = (c[1] - c[0]).cross(c[2] - c[1]);
  EXPECT_GT(n.z(), 0.0);
}

TEST(Covariance, RosOrderRoundTrip) {
  Cov3 c;
  c << 1, 2, 3, 2, 5, 6, 3, 6, 9;
  const Cov6 c6 = planarToCov6(c);
  EXPECT_EQ(c6(kCovX, kCovRotZ), 3.0);  // x-yaw lands in the (0, 5) entry, as in ROS
  EXPECT_EQ(c6(kCovRotZ, kCovRotZ), 9.0);
  EXPECT_EQ(cov6ToPlanar(c6), c);
}

TEST(Time, NanosecondsRoundTrip) {
  EXPECT_EQ(secondsToNs(1.5), 1500000000);
  EXPECT_DOUBLE_EQ(nsToSeconds(250000000), 0.25);
  EXPECT_EQ(secondsToNs(nsToSeconds(1531196522254671211LL)) / 1000, 1531196522254671211LL / 1000);
}

}  // namespace
}  // namespace visualloc
