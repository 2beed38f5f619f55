// Map comparison (moved / new / missing tags, the rviz display's highlight)
// and the rigid fit, against hand-made maps with known answers; and the
// anchors file reader (strict: file, line, key).
#include <gtest/gtest.h>

#include <cmath>

#include "visualloc/core/error.h"
#include "visualloc/survey/map_comparison.h"
#include "visualloc/survey/tag_survey.h"

namespace visualloc {
namespace {

MapTag tag(int id, const Eigen::Vector3d& t, double yaw_rad = 0.0) {
  MapTag m;
  m.id = id;
  m.size_m = 0.2;
  m.T_map_tag = makePose(t, Eigen::Quaterniond(Eigen::AngleAxisd(yaw_rad, Eigen::Vector3d::UnitZ())));
  return m;
}

TEST(MapComparison, FindsMovedNewAndMissingTags) {
  TagMap current, survey;
  current.add(tag(1, {0, 0, 1}));
  current.add(tag(2, {5, 0, 1}));
  current.add(tag(3, {10, 0, 1}));  // not in the survey
  survey.add(tag(1, {0.004, 0, 1}));                 // 4 mm: noise
  survey.add(tag(2, {5, 0.3, 1}, 3.0 * M_PI / 180));  // 30 cm and 3 deg: moved
  survey.add(tag(7, {2, 2, 1}));                     // new
  const std::vector<TagDisplacement> d = compareTagMaps(current, survey);
  ASSERT_EQ(d.size(), 4u);
  EXPECT_EQ(d[0].id, 1);
  EXPECT_NEAR(d[0].position_m, 0.004, 1e-12);
  EXPECT_FALSE(tagMoved(d[0], 0.05, 2.0 * M_PI / 180));
  EXPECT_EQ(d[1].id, 2);
  EXPECT_NEAR(d[1].delta_m.y(), 0.3, 1e-12);
  EXPECT_NEAR(d[1].rotation_rad, 3.0 * M_PI / 180, 1e-9);
  EXPECT_TRUE(tagMoved(d[1], 0.05, 2.0 * M_PI / 180));
  EXPECT_TRUE(tagMoved(d[1], 0.5, 2.0 * M_PI / 180));   // by its rotation alone
  EXPECT_FALSE(tagMoved(d[1], 0.5, 0.0));               // rotation test off
  EXPECT_EQ(d[2].id, 3);
  EXPECT_TRUE(d[2].in_current && !d[2].in_other);
  EXPECT_FALSE(tagMoved(d[2], 0.05, 0.0));  // missing is not moved
  EXPECT_EQ(d[3].id, 7);
  EXPECT_TRUE(!d[3].in_current && d[3].in_other);
}

TEST(MapComparison, RigidFitRecoversAKnownTransform) {
  const Pose3 T = makePose(Eigen::Vector3d(3, -2, 0.5),
                           Eigen::Quaterniond(Eigen::AngleAxisd(0.7, Eigen::Vector3d(0.2, 0.3, 1).normalized())));
  std::vector<Eigen::Vector3d> a, b;
  for (const Eigen::Vector3d& p : {Eigen::Vector3d(0, 0, 0), Eigen::Vector3d(4, 0, 1), Eigen::Vector3d(0, 6, 2),
                                   Eigen::Vector3d(1, 1, -1)}) {
    b.push_back(p);
    a.push_back(T * p);
  }
  const Pose3 fit = fitRigidTransform(a, b);
  EXPECT_LT((fit.translation() - T.translation()).norm(), 1e-9);
  EXPECT_LT(rotationAngleBetween(fit.linear(), T.linear()), 1e-9);
  EXPECT_TRUE(fitRigidTransform({}, {}).isApprox(Pose3::Identity()));
}

constexpr const char* kAnchors =
    "frame_id: map\n"
    "default_family: tag36h11\n"
    "default_size: 0.2\n"
    "tags:\n"
    "  - id: 4\n"
    "    position: [1, 2, 1.5]\n"
    "    orientation: [0, 0, 0, 1]\n"
    "    sigma_m: 0.002\n"
    "    sigma_deg: 0.2\n"
    "  - id: 9\n"
    "    size: 0.16\n"
    "    position: [5, 2, 1.5]\n"
    "    orientation: [0, 0, 0, 1]\n";

TEST(SurveyAnchors, ReadsSigmasAndDefaults) {
  const std::vector<SurveyAnchor> a = parseSurveyAnchors(kAnchors, "anchors.yaml", 0.001, 0.1);
  ASSERT_EQ(a.size(), 2u);
  EXPECT_EQ(a[0].id, 4);
  EXPECT_DOUBLE_EQ(a[0].sigma_m, 0.002);
  EXPECT_NEAR(a[0].sigma_rad, 0.2 * M_PI / 180, 1e-15);
  EXPECT_DOUBLE_EQ(a[1].sigma_m, 0.001);  // the default
  EXPECT_NEAR(a[1].sigma_rad, 0.1 * M_PI / 180, 1e-15);
  EXPECT_DOUBLE_EQ(a[1].size_m, 0.16);
  EXPECT_DOUBLE_EQ(a[0].T_map_tag.translation().x(), 1.0);
}

TEST(SurveyAnchors, UnknownOrBadKeysNameFileLineAndKey) {
  std::string bad = kAnchors;
  bad.replace(bad.find("sigma_deg: 0.2"), 14, "sigma_dge: 0.2");
  try {
    parseSurveyAnchors(bad, "anchors.yaml", 0.001, 0.1);
    FAIL() << "an unknown key must be an error";
  } catch (const InputError& e) {
    EXPECT_EQ(e.file(), "anchors.yaml");
    EXPECT_EQ(e.line(), 9);
    EXPECT_NE(std::string(e.what()).find("sigma_dge"), std::string::npos) << e.what();
  }
  std::string negative = kAnchors;
  negative.replace(negative.find("sigma_m: 0.002"), 14, "sigma_m: -0.01");
  try {
    parseSurveyAnchors(negative, "anchors.yaml", 0.001, 0.1);
    FAIL() << "a negative sigma must be an error";
  } catch (const InputError& e) {
    EXPECT_EQ(e.line(), 8);
    EXPECT_NE(e.key().find("sigma_m"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace visualloc
