// A tag seen only far away and from one direction has two planar poses
// that explain its corners almost alike (IPPE's two candidates, mirrored
// about the line of sight). The survey must say so and report a sigma that
// covers the truth, not the tight local sigma of the minimum it settled in;
// a tag seen also from a second direction must not be flagged. Ground
// truth: the scene below, projected exactly (testing/synthetic_scene.h).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <random>
#include <string>
#include <vector>

#include "testing/synthetic_scene.h"
#include "visualloc/survey/tag_survey.h"

namespace visualloc {
namespace {

constexpr double kDeg = 3.14159265358979 / 180.0;
constexpr int kTarget = 7;

// A tag at `centre` whose normal (its z axis points into the wall; the face
// looks along -z) faces the viewer at the origin turned by `turn` about the
// vertical: 0 = face-on to a viewer on the -x side.
MapTag turnedTag(int id, const Eigen::Vector3d& centre, double turn, double size) {
  MapTag t = testing::wallTag(id, centre.x(), centre.y(), centre.z(), size);
  t.T_map_tag.linear() = Eigen::AngleAxisd(turn, Eigen::Vector3d::UnitZ()).toRotationMatrix() * t.T_map_tag.linear();
  return t;
}

struct Scene {
  Rig rig;
  std::vector<MapTag> tags;  // the truth
  std::vector<SurveyAnchor> anchors;
};

// One hand-held camera (no odometry) at 0.5 m; three 0.3 m anchors 3 m
// ahead and a fourth 9 m ahead; the target, 0.16 m, 9 m ahead beside the
// fourth and turned 30 deg: a 9-12 px tag from the first drive.
Scene makeScene() {
  Scene s;
  s.rig.cameras.push_back(RigCamera{"cam", testing::testCamera(), testing::forwardCamera(0.0, 0.0, 0.5, 0.0)});
  const Eigen::Vector3d at[4] = {{3.0, -0.9, 0.3}, {3.0, -0.1, 0.6}, {3.0, 0.7, 0.9}, {9.0, -0.6, 0.6}};
  for (int k = 0; k < 4; ++k) {
    s.tags.push_back(turnedTag(k + 1, at[k], 0.1 * (k - 1), 0.3));
    SurveyAnchor a;
    a.id = k + 1;
    a.size_m = 0.3;
    a.T_map_tag = s.tags.back().T_map_tag;
    s.anchors.push_back(a);
  }
  s.tags.push_back(turnedTag(kTarget, Eigen::Vector3d(9.0, 0.6, 0.6), 30.0 * kDeg, 0.16));
  return s;
}

// Frames with the camera at T_map_base for each pose, every tag in view
// seen with 0.3 px corner noise.
void addFrames(const Scene& s, const std::vector<Pose3>& poses, TimeNs* stamp, std::mt19937* rng,
               std::vector<Sighting>* out) {
  for (const Pose3& T_map_base : poses) {
    for (const MapTag& tag : s.tags) {
      const auto c = testing::projectTag(s.rig, 0, T_map_base, tag, 0.3, rng);
      if (!c) continue;
      Sighting x;
      x.stamp_ns = *stamp;
      x.camera = "cam";
      x.tag_id = tag.id;
      x.corners_px = *c;
      out->push_back(x);
    }
    *stamp += 100'000'000;  // 10 Hz
  }
}

Pose3 basePose(double x, double y, double yaw) {
  Pose3 T = Pose3::Identity();
  T.linear() = Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  T.translation() = Eigen::Vector3d(x, y, 0.0);
  return T;
}

// From one direction: 80 frames on a 0.6 m line across, at x = 0.
std::vector<Pose3> oneDirection() {
  std::vector<Pose3> p;
  for (int k = 0; k < 80; ++k) p.push_back(basePose(0.0, -0.3 + 0.6 * k / 79.0, 0.0));
  return p;
}

struct Outcome {
  const SurveyedTag* target = nullptr;
  double rot_error_rad = 0.0;
  bool warned = false;
};

Outcome survey(const Scene& s, const std::vector<Sighting>& sightings, SurveyResult* r) {
  SurveyOptions o;
  o.default_tag_size_m = 0.16;
  *r = surveyTags(s.rig, sightings, {}, s.anchors, o);
  Outcome out;
  for (const SurveyedTag& t : r->tags)
    if (t.id == kTarget) out.target = &t;
  if (!out.target) return out;
  const Eigen::Matrix3d dR = out.target->T_map_tag.linear() * s.tags.back().T_map_tag.linear().transpose();
  out.rot_error_rad = Eigen::AngleAxisd(dR).angle();
  for (const std::string& w : r->warnings)
    if (w.find("tag36h11:" + std::to_string(kTarget)) != std::string::npos && w.find("ambiguous") != std::string::npos)
      out.warned = true;
  std::printf("target: %.2f deg off, sigma %.2f deg, %.1f mm off, sigma %.1f mm, ambiguous %d, warned %d\n",
              out.rot_error_rad / kDeg, out.target->sigma_rad / kDeg,
              (out.target->T_map_tag.translation() - s.tags.back().T_map_tag.translation()).norm() * 1e3,
              out.target->sigma_m * 1e3, out.target->flip_ambiguous ? 1 : 0, out.warned ? 1 : 0);
  return out;
}

TEST(SurveyFlipAmbiguity, AFarTagSeenFromOneDirectionIsFlaggedAndItsSigmaCoversTheTruth) {
  const Scene s = makeScene();
  // Over several noise draws: whichever of its two poses the solve settles
  // in, the target is flagged and its reported orientation sigma covers the
  // error (the 3-sigma rule the survey's figures use).
  int flagged = 0, draws = 0;
  for (unsigned seed = 1; seed <= 4; ++seed) {
    std::mt19937 rng(seed);
    std::vector<Sighting> sightings;
    TimeNs stamp = 1'000'000'000;
    addFrames(s, oneDirection(), &stamp, &rng, &sightings);
    SurveyResult r;
    const Outcome o = survey(s, sightings, &r);
    ASSERT_NE(o.target, nullptr) << "seed " << seed << ": the target was not placed";
    ++draws;
    if (o.target->flip_ambiguous) ++flagged;
    EXPECT_EQ(o.target->flip_ambiguous, o.warned) << "seed " << seed << ": flagged and warned go together";
    EXPECT_LE(o.rot_error_rad, 3.0 * o.target->sigma_rad) << "seed " << seed;
    // The anchors are not examined, and no tag but the target is flagged.
    for (const SurveyedTag& t : r.tags)
      if (t.id != kTarget) EXPECT_FALSE(t.flip_ambiguous) << "seed " << seed << ": tag " << t.id;
  }
  EXPECT_EQ(flagged, draws) << "the target's two poses fit alike from this drive: it must be flagged every time";
}

TEST(SurveyFlipAmbiguity, TheSameTagSeenAlsoFromASecondDirectionIsNotFlagged) {
  const Scene s = makeScene();
  std::mt19937 rng(1);
  std::vector<Sighting> sightings;
  TimeNs stamp = 1'000'000'000;
  std::vector<Pose3> poses = oneDirection();
  // Then 40 frames from 5.5 m ahead and 2 m to the side, looking at the
  // target (about 4 m away, some 35 deg off the first direction: its other
  // pose then fits badly); anchor 4 beside it poses those frames.
  for (int k = 0; k < 40; ++k) {
    const Eigen::Vector2d at(5.5 + 0.01 * k, -2.0 + 0.02 * k);
    const double yaw = std::atan2(0.6 - at.y(), 9.0 - at.x());
    poses.push_back(basePose(at.x(), at.y(), yaw));
  }
  addFrames(s, poses, &stamp, &rng, &sightings);
  SurveyResult r;
  const Outcome o = survey(s, sightings, &r);
  ASSERT_NE(o.target, nullptr);
  EXPECT_FALSE(o.target->flip_ambiguous);
  EXPECT_FALSE(o.warned);
  EXPECT_LT(o.rot_error_rad, 1.0 * kDeg);
  EXPECT_LE(o.rot_error_rad, 3.0 * o.target->sigma_rad);
}

}  // namespace
}  // namespace visualloc
