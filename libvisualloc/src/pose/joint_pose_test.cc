// The measurement against ground truth built here: known robot poses, tags
// projected through the rig, pixel noise; what the solve returns must be the
// truth within what its covariance says.
#include "visualloc/pose/joint_pose.h"

#include <gtest/gtest.h>

#include <random>

#include "testing/synthetic_scene.h"

namespace visualloc {
namespace {

using testing::projectTag;
using testing::testRig;
using testing::wallTag;

TagMap wallOfTags() {
  TagMap map;
  for (int i = 0; i < 6; ++i) map.add(wallTag(i, 6.0, -2.5 + i, 1.2 + 0.3 * (i % 2)));
  return map;
}

std::vector<TagObservation> observe(const TagMap& map, const Rig& rig, const Pose3& T_map_base, double noise,
                                    std::mt19937* rng) {
  std::vector<TagObservation> obs;
  for (int c = 0; c < static_cast<int>(rig.cameras.size()); ++c)
    for (const auto& tag : map.tags())
      if (const auto px = projectTag(rig, c, T_map_base, tag, noise, rng))
        obs.push_back(TagObservation{c, tag.family, tag.id, *px});
  return obs;
}

TEST(JointPose, RecoversTruthFromSeveralTagsInTwoCameras) {
  const TagMap map = wallOfTags();
  const Rig rig = testRig();
  std::mt19937 rng(1);
  const Pose2 truth{1.0, 0.2, 0.1};
  const auto obs = observe(map, rig, toPose3(truth), 0.3, &rng);
  ASSERT_GE(obs.size(), 3u);
  const auto r = solveJointPose(map, rig, obs, std::nullopt);
  ASSERT_TRUE(r.valid);
  EXPECT_EQ(r.tags_used, static_cast<int>(obs.size()));
  EXPECT_NEAR(r.T_map_base.x, truth.x, 0.02);
  EXPECT_NEAR(r.T_map_base.y, truth.y, 0.02);
  EXPECT_NEAR(r.T_map_base.yaw, truth.yaw, 0.005);
}

TEST(JointPose, CovarianceIsHonestOverMonteCarlo) {
  // NEES = e^T P^-1 e averages 3 (its dimension) if the covariance is right.
  const TagMap map = wallOfTags();
  const Rig rig = testRig();
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> ux(0.5, 3.0), uy(-1.0, 1.0), uyaw(-0.3, 0.3);
  JointPoseOptions o;
  o.pixel_sigma_px = 0.5;
  double nees = 0;
  int n = 0;
  for (int trial = 0; trial < 300; ++trial) {
    const Pose2 truth{ux(rng), uy(rng), uyaw(rng)};
    const auto obs = observe(map, rig, toPose3(truth), 0.5, &rng);
    if (obs.size() < 2) continue;
    const auto r = solveJointPose(map, rig, obs, std::nullopt, o);
    if (!r.valid) continue;
    const Eigen::Vector3d e(r.T_map_base.x - truth.x, r.T_map_base.y - truth.y, wrapAngle(r.T_map_base.yaw - truth.yaw));
    nees += e.dot(r.covariance.ldlt().solve(e));
    ++n;
  }
  ASSERT_GT(n, 100);
  nees /= n;
  EXPECT_GT(nees, 1.5);
  EXPECT_LT(nees, 4.5);
}

TEST(JointPose, MovedTagIsRejectedAmongAgreeingTags) {
  TagMap map = wallOfTags();
  const Rig rig = testRig();
  std::mt19937 rng(3);
  const Pose2 truth{1.5, 0.0, 0.0};
  // The world: tag 2 hangs 1 m to the side of where the map says.
  TagMap world = map;
  TagMap moved;
  for (const auto& t : world.tags()) {
    MapTag m = t;
    if (m.id == 2) m.T_map_tag.translation().y() += 1.0;
    moved.add(m);
  }
  const auto obs = observe(moved, rig, toPose3(truth), 0.3, &rng);
  const auto r = solveJointPose(map, rig, obs, std::nullopt);
  ASSERT_TRUE(r.valid);
  bool found = false;
  for (std::size_t i = 0; i < obs.size(); ++i) {
    if (obs[i].tag_id != 2) continue;
    found = true;
    EXPECT_NE(r.tags[i].verdict, TagVerdict::kUsed);
  }
  EXPECT_TRUE(found);
  EXPECT_NEAR(r.T_map_base.x, truth.x, 0.03);
  EXPECT_NEAR(r.T_map_base.y, truth.y, 0.03);
}

TEST(JointPose, UnmappedTagIsReportedNotUsed) {
  const TagMap map = wallOfTags();
  const Rig rig = testRig();
  const Pose2 truth{1.0, 0.0, 0.0};
  auto obs = observe(map, rig, toPose3(truth), 0.0, nullptr);
  ASSERT_FALSE(obs.empty());
  obs.push_back(obs.front());
  obs.back().tag_id = 99;  // a decode of an id the map does not have
  const auto r = solveJointPose(map, rig, obs, std::nullopt);
  ASSERT_TRUE(r.valid);
  EXPECT_EQ(r.tags.back().verdict, TagVerdict::kNotInMap);
}

TEST(JointPose, LoneFarFaceOnTagCovarianceCoversTheTruth) {
  // One tag, 7 m away, seen face on: its two IPPE candidates fit almost
  // equally well and its yaw is barely observable. The measurement may be
  // uncertain, but never confidently wrong: the truth stays inside its
  // covariance (chi^2, 3 dof, 99.9 %) in at least 97 % of the trials.
  TagMap map;
  map.add(wallTag(0, 8.0, 0.0, 0.5));
  Rig rig;
  rig.cameras.push_back(RigCamera{"front", testing::testCamera(), testing::forwardCamera(0.3, 0.0, 0.5, 0.0)});
  std::mt19937 rng(11);
  int inconsistent = 0, solved = 0;
  for (int trial = 0; trial < 200; ++trial) {
    const Pose2 truth{0.7, 0.0, 0.0};
    const auto obs = observe(map, rig, toPose3(truth), 0.2, &rng);
    ASSERT_EQ(obs.size(), 1u);
    const std::pair<Pose2, Cov3> prior{Pose2{0.72, 0.02, 0.01}, Cov3(Eigen::Vector3d(0.01, 0.01, 0.003).asDiagonal())};
    JointPoseOptions o;
    o.pixel_sigma_px = 0.2;
    const auto r = solveJointPose(map, rig, obs, prior, o);
    if (!r.valid) continue;
    ++solved;
    const Eigen::Vector3d e(r.T_map_base.x - truth.x, r.T_map_base.y - truth.y, wrapAngle(r.T_map_base.yaw - truth.yaw));
    if (e.dot(r.covariance.ldlt().solve(e)) > 16.27) ++inconsistent;
  }
  EXPECT_GT(solved, 190);
  EXPECT_LE(inconsistent, 6);  // 3 %: the lone far tag is far from Gaussian
}

}  // namespace
}  // namespace visualloc
