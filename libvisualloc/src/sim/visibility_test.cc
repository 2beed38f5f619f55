// The visibility rules, one at a time, on hand-placed tags: a camera at the
// origin of the map looking along map +x (optical z), tags placed around it.
#include <cmath>

#include <gtest/gtest.h>

#include "visualloc/sim/simulator.h"
#include "visualloc/sim/visibility.h"

namespace visualloc {
namespace {

constexpr double kDeg = M_PI / 180.0;

// The optical frame of a camera at `at` looking along map +x, level.
Pose3 cameraLookingAlongX(const Eigen::Vector3d& at = Eigen::Vector3d(0, 0, 0.5)) {
  Pose3 T = Pose3::Identity();
  T.linear().col(0) = Eigen::Vector3d(0, -1, 0);  // optical x right
  T.linear().col(1) = Eigen::Vector3d(0, 0, -1);  // optical y down
  T.linear().col(2) = Eigen::Vector3d(1, 0, 0);   // optical z forward
  T.translation() = at;
  return T;
}

// A tag at (x, y, z) whose normal points along yaw `normal_deg` in the map
// (180 = facing a camera on the -x side), y up.
MapTag tagAt(double x, double y, double z, double normal_deg) {
  MapTag t;
  t.id = 1;
  t.size_m = 0.2;
  const Eigen::Vector3d n(std::cos(normal_deg * kDeg), std::sin(normal_deg * kDeg), 0.0), up(0, 0, 1);
  t.T_map_tag.linear().col(0) = up.cross(n);
  t.T_map_tag.linear().col(1) = up;
  t.T_map_tag.linear().col(2) = n;
  t.T_map_tag.translation() = Eigen::Vector3d(x, y, z);
  return t;
}

class Visibility : public ::testing::Test {
 protected:
  Visibility() {
    RobotSpec robot;
    CameraSpec c;
    c.name = "c";
    c.distortion = {-0.05, 0.01, 0.0, 0.0, 0.0};
    robot.cameras.push_back(c);
    camera_ = buildRig(robot).cameras[0].model;
    rules_.min_edge_px = 0.0;  // each test looks at one rule; TooSmall sets it
  }
  TagVisibility see(const MapTag& t, const World* world = nullptr) const {
    return viewTag(camera_, cameraLookingAlongX(), t, world, rules_).visibility;
  }
  CameraModel camera_;
  VisibilityRules rules_;  // defaults: 9 m, 72 deg, margin 4 px
};

TEST_F(Visibility, ATagStraightAheadIsVisibleAndProjectsWhereThePinholeSays) {
  const MapTag t = tagAt(4.0, 0.0, 0.5, 180.0);
  const TagView v = viewTag(camera_, cameraLookingAlongX(), t, nullptr, rules_);
  ASSERT_EQ(v.visibility, TagVisibility::kVisible);
  EXPECT_NEAR(v.distance_m, 4.0, 1e-9);
  // Edge length about f * 0.2 / 4 (distortion is tiny near the centre).
  const double f = 320.0 / std::tan(30.0 * kDeg);
  EXPECT_NEAR(v.min_edge_px, f * 0.2 / 4.0, 0.5);
  // Corner 0 is bottom-left in the image (x smaller, y larger than corner 2).
  EXPECT_LT(v.corners_px[0].x(), v.corners_px[2].x());
  EXPECT_GT(v.corners_px[0].y(), v.corners_px[2].y());
}

TEST_F(Visibility, BehindTheCamera) { EXPECT_EQ(see(tagAt(-4.0, 0.0, 0.5, 0.0)), TagVisibility::kBehindCamera); }

TEST_F(Visibility, FacingAway) { EXPECT_EQ(see(tagAt(4.0, 0.0, 0.5, 0.0)), TagVisibility::kBackFacing); }

TEST_F(Visibility, BeyondMaxRange) {
  EXPECT_EQ(see(tagAt(8.9, 0.0, 0.5, 180.0)), TagVisibility::kVisible);
  EXPECT_EQ(see(tagAt(9.1, 0.0, 0.5, 180.0)), TagVisibility::kTooFar);
}

TEST_F(Visibility, GrazingAngle) {
  // The camera sits on the tag's normal turned by the angle: 70 deg is seen, 74 deg is not.
  EXPECT_EQ(see(tagAt(3.0, 0.0, 0.5, 180.0 - 70.0)), TagVisibility::kVisible);
  EXPECT_EQ(see(tagAt(3.0, 0.0, 0.5, 180.0 - 74.0)), TagVisibility::kGrazing);
  EXPECT_EQ(see(tagAt(3.0, 0.0, 0.5, 180.0 + 74.0)), TagVisibility::kGrazing);
}

TEST_F(Visibility, OutsideTheImage) {
  EXPECT_EQ(see(tagAt(3.0, 3.0, 0.5, 180.0)), TagVisibility::kOutsideImage);  // 45 deg left, HFOV 60
  EXPECT_EQ(see(tagAt(3.0, 0.0, 3.0, 180.0)), TagVisibility::kOutsideImage);  // far above
}

TEST_F(Visibility, TooSmall) {
  rules_.min_edge_px = 20.0;
  EXPECT_EQ(see(tagAt(4.0, 0.0, 0.5, 180.0)), TagVisibility::kVisible);  // ~27.7 px
  EXPECT_EQ(see(tagAt(7.0, 0.0, 0.5, 180.0)), TagVisibility::kTooSmall);  // ~15.8 px
}

TEST_F(Visibility, OccludedByAWallOrAColumnButNotByItsOwnSurface) {
  const MapTag t = tagAt(5.0, 0.0, 0.5, 180.0);
  const World wall({WallSpec{"w", Eigen::Vector2d(2.5, -1.0), Eigen::Vector2d(2.5, 1.0)}}, {});
  EXPECT_EQ(see(t, &wall), TagVisibility::kOccluded);
  const World column({}, {ColumnSpec{"c", Eigen::Vector2d(2.5, 0.0), Eigen::Vector2d(0.4, 0.4)}});
  EXPECT_EQ(see(t, &column), TagVisibility::kOccluded);
  const World aside({}, {ColumnSpec{"c", Eigen::Vector2d(2.5, 1.0), Eigen::Vector2d(0.4, 0.4)}});
  EXPECT_EQ(see(t, &aside), TagVisibility::kVisible);
  // The tag hangs 5 mm in front of the wall it is on.
  const World own({WallSpec{"w", Eigen::Vector2d(5.005, -1.0), Eigen::Vector2d(5.005, 1.0)}}, {});
  EXPECT_EQ(see(t, &own), TagVisibility::kVisible);
  VisibilityRules no_occlusion = rules_;
  no_occlusion.occlusion = false;
  EXPECT_EQ(viewTag(camera_, cameraLookingAlongX(), t, &wall, no_occlusion).visibility, TagVisibility::kVisible);
}

TEST_F(Visibility, PlacedTagsHangOnTheirWallFacingTheRoom) {
  WorldSpec spec;
  spec.walls.push_back(WallSpec{"south", Eigen::Vector2d(0, 0), Eigen::Vector2d(10, 0)});
  spec.columns.push_back(ColumnSpec{"c", Eigen::Vector2d(5, 5), Eigen::Vector2d(0.4, 0.6)});
  spec.tags.wall_rows.push_back(WallTagRow{"south", true, 1.0, -1.0, 4.0, {1.2, 1.7}});
  spec.tags.column_rules.push_back(ColumnTagRule{{"c"}, {"+x", "-y"}, {1.1, 1.6}});
  const TagMap map = placeTags(spec);
  ASSERT_EQ(map.size(), 3u + 4u);  // walls at 1, 5, 9 m; two faces x two heights
  for (int i = 0; i < 3; ++i) {
    const MapTag& t = map.tags()[static_cast<std::size_t>(i)];
    EXPECT_EQ(t.id, i);
    EXPECT_NEAR(t.T_map_tag.translation().x(), 1.0 + 4.0 * i, 1e-12);
    EXPECT_NEAR(t.T_map_tag.translation().y(), 0.005, 1e-12);
    EXPECT_NEAR(t.T_map_tag.translation().z(), i % 2 ? 1.7 : 1.2, 1e-12);
    EXPECT_NEAR(t.T_map_tag.linear().col(2).y(), 1.0, 1e-12);  // facing north, into the room
    EXPECT_NEAR(t.T_map_tag.linear().determinant(), 1.0, 1e-12);
  }
  EXPECT_NEAR(map.tags()[3].T_map_tag.translation().x(), 5.205, 1e-12);
  EXPECT_NEAR(map.tags()[5].T_map_tag.translation().y(), 4.695, 1e-12);
  EXPECT_NEAR(map.tags()[5].T_map_tag.linear().col(2).y(), -1.0, 1e-12);
}

}  // namespace
}  // namespace visualloc
