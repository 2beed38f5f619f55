// The localizer's online API on a synthetic scene: starts lost, initializes
// from several tags, follows odometry, reports bad input instead of failing.
#include "visualloc/localizer/localizer.h"

#include <gtest/gtest.h>

#include <random>

#include "localizer/localizer_test_scene.h"

namespace visualloc {
namespace {

constexpr TimeNs kMs = 1000000;

// Published at once (output_delay_s 0): these tests look at the estimate
// right after each input; the delay has its own tests
// (online_localizer_test OutputDelay..., localizer_arrival_model_test).
LocalizerOptions atOnce() {
  LocalizerOptions o;
  o.online.output_delay_s = 0.0;
  return o;
}

TagMap sceneMap() { return testing::wallOfSixTags(); }
const auto& detect = testing::detectionsAt;

TEST(Localizer, StartsLostThenInitializesAndTracks) {
  const TagMap map = sceneMap();
  const Rig rig = testing::testRig();
  Localizer loc(map, rig, atOnce());
  std::mt19937 rng(5);
  Pose2 truth{0.5, 0.0, 0.0};
  const Pose2 odom0{10.0, -3.0, 1.0};  // odometry has its own origin
  loc.addOdometry(0, toPose3(odom0));
  EXPECT_FALSE(loc.estimate().has_value());  // nothing before the first measurement
  for (int k = 1; k <= 100; ++k) {
    truth = compose(truth, Pose2{0.01, 0, 0.002});
    const Pose2 odom = compose(odom0, between(Pose2{0.5, 0, 0}, truth));
    loc.addOdometry(k * 20 * kMs, toPose3(odom));
    if (k % 3 == 0) {
      const int cam = (k / 3) % 2;
      loc.addDetections(k * 20 * kMs - 10 * kMs, cam, detect(map, rig, cam, truth, &rng));
    }
  }
  const auto est = loc.estimate();
  ASSERT_TRUE(est.has_value());
  EXPECT_NEAR(est->T_map_base.translation().x(), truth.x, 0.03);
  EXPECT_NEAR(est->T_map_base.translation().y(), truth.y, 0.03);
  EXPECT_TRUE(loc.status().initialized);
  // REP-105: map->odom composed with odom->base is map->base.
  const Pose3 T_map_base = est->T_map_odom * toPose3(compose(odom0, between(Pose2{0.5, 0, 0}, truth)));
  EXPECT_NEAR((T_map_base.translation() - est->T_map_base.translation()).norm(), 0.0, 1e-9);
}

TEST(Localizer, NoPlanarFlipWithALoneFarFaceOnTag) {
  // The case where single-tag PnP flips: one 0.20 m tag 7 m away, face on,
  // 0.2 px corner noise, the two IPPE candidates close in error. The robot
  // stands still, tracked; frame after frame the estimate must not jump.
  TagMap map;
  map.add(testing::wallTag(0, 8.0, 0.0, 0.5));
  Rig rig;
  rig.cameras.push_back(RigCamera{"front", testing::testCamera(), testing::forwardCamera(0.3, 0.0, 0.5, 0.0)});
  LocalizerOptions options = atOnce();
  options.measurement.pixel_sigma_px = 0.2;
  Localizer loc(map, rig, options);
  const Pose2 truth{0.7, 0.0, 0.0};
  loc.setPose(0, truth, Eigen::Vector3d(0.03 * 0.03, 0.03 * 0.03, 0.017 * 0.017).asDiagonal());
  std::mt19937 rng(2);
  double worst_m = 0, worst_rad = 0;
  for (int k = 1; k <= 300; ++k) {
    loc.addOdometry(k * 20 * kMs, Pose3::Identity());
    if (k % 2 == 0) {
      const auto px = testing::projectTag(rig, 0, toPose3(truth), map.tags()[0], 0.2, &rng);
      ASSERT_TRUE(px.has_value());
      TagDetection d;
      d.family = "tag36h11";
      d.id = 0;
      d.corners_px = *px;
      loc.addDetections(k * 20 * kMs - 5 * kMs, 0, {d});
    }
    const auto est = loc.estimate();
    ASSERT_TRUE(est.has_value());
    const Pose2 p = toPose2(est->T_map_base);
    worst_m = std::max(worst_m, std::hypot(p.x - truth.x, p.y - truth.y));
    worst_rad = std::max(worst_rad, std::abs(wrapAngle(p.yaw - truth.yaw)));
  }
  EXPECT_GT(loc.status().measurements_applied, 100);  // it did use the tag
  EXPECT_LT(worst_m, 0.05);
  EXPECT_LT(worst_rad, 1.0 * M_PI / 180.0);
}

TEST(Localizer, PublishesAFixFromALoneFarTagOnlyOnceSure) {
  // A fisheye-like case: one 0.16 m tag 3.3 m away, 0.5 px corner noise, so
  // a single measurement is 0.5-0.7 m uncertain; the operator's pose is a
  // rough "about here" (EkfOptions::init_sigma_m, 1 m). Nothing is published
  // until the filter's position sigma is <= first_fix_max_sigma_m, and what
  // is then published is better than one measurement (< 0.3 m). NOT asserted,
  // because it does not hold: within 3 of its sigmas. With this noise draw
  // (seed 7) it is; over seeds 1-30, 13 runs leave 3 sigma at some point
  // and 3 end 0.43-0.74 m off at a 4.2-4.6 cm sigma. A lone far tag seen
  // face-on is the degenerate case of the joint pose: its tilt is not
  // observable to first order, each measurement is linearized at one of
  // the two flips, and the filter, which keeps the flip nearest its state,
  // walks towards it (the measurements' error lies on an arc around the
  // tag, which no Gaussian in x, y, yaw averages away). An open problem of
  // ekf.lone_tags_while_unsure. (Built by clang the noise was drawn in
  // another order, which made the two builds differ; fixed in
  // testing/synthetic_scene.h.) With the gate off, the rough pose is
  // published at once.
  TagMap map;
  map.add(testing::wallTag(0, 3.8, 0.3, 0.6, 0.16));
  Rig rig;
  rig.cameras.push_back(RigCamera{"front", testing::testCamera(), testing::forwardCamera(0.3, 0.0, 0.5, 0.0)});
  const Pose2 truth{0.2, -0.1, 0.05};
  for (const double gate_m : {0.05, 0.0}) {
    LocalizerOptions options = atOnce();
    options.first_fix_max_sigma_m = gate_m;
    options.measurement.pixel_sigma_px = 0.5;
    options.ekf.lone_tags_while_unsure = true;
    Localizer loc(map, rig, options);
    loc.setPose(0, truth, Eigen::Vector3d(1.0, 1.0, 0.35 * 0.35).asDiagonal());
    loc.addOdometry(0, Pose3::Identity());
    if (gate_m == 0.0) {
      EXPECT_TRUE(loc.estimate().has_value()) << "gate off: the operator's pose is published at once";
      continue;
    }
    EXPECT_FALSE(loc.estimate().has_value()) << "a 1 m operator pose is a prior, not a fix";
    std::mt19937 rng(7);
    int first_published = -1;
    for (int k = 1; k <= 400; ++k) {
      loc.addOdometry(k * 20 * kMs, Pose3::Identity());
      const auto px = testing::projectTag(rig, 0, toPose3(truth), map.tags()[0], 0.5, &rng);
      ASSERT_TRUE(px.has_value());
      TagDetection d;
      d.family = "tag36h11";
      d.id = 0;
      d.corners_px = *px;
      loc.addDetections(k * 20 * kMs - 5 * kMs, 0, {d});
      const auto est = loc.estimate();
      if (!est) {
        ASSERT_LT(first_published, 0) << "once published, the estimate stays published (step " << k << ")";
        continue;
      }
      if (first_published < 0) first_published = k;
      const Pose2 p = toPose2(est->T_map_base);
      const double sigma = std::sqrt(est->covariance(0, 0) + est->covariance(1, 1));
      // (the estimate is at the newest odometry stamp: a little prediction since the check)
      if (k == first_published) EXPECT_LE(sigma, 1.05 * gate_m) << "step " << k;
      EXPECT_LT(std::hypot(p.x - truth.x, p.y - truth.y), 0.3) << "step " << k << ", sigma " << sigma;
    }
    EXPECT_GT(first_published, 1) << "a single lone-tag measurement is not sure enough";
    EXPECT_LT(first_published, 400) << "the fix never became sure enough";
  }
}

TEST(Localizer, ReportsAWrongSizedImageInsteadOfFailing) {
  Localizer loc(sceneMap(), testing::testRig(), atOnce());
  std::vector<std::uint8_t> pixels(320 * 240, 128);
  const ImageReport r = loc.addImage(0, 0, ImageView{320, 240, 1, 320, pixels.data()});
  EXPECT_FALSE(r.measured);
  EXPECT_EQ(r.outcome, ImageOutcome::kBadImage);
  EXPECT_NE(r.outcomeText().find("320x240"), std::string::npos) << r.outcomeText();
}

TEST(Localizer, NonFiniteOdometryIsRejectedAndCounted) {
  Localizer loc(sceneMap(), testing::testRig(), atOnce());
  Pose3 bad = Pose3::Identity();
  bad.translation().x() = std::nan("");
  loc.addOdometry(0, bad);
  loc.addOdometry(10, Pose3::Identity());
  loc.addOdometry(5, Pose3::Identity());  // backwards in time
  EXPECT_EQ(loc.status().odometry_rejected, 2);
}

TEST(Localizer, ParsesFusionModes) {
  FusionMode m;
  EXPECT_TRUE(parseFusionMode("seed", &m));
  EXPECT_EQ(m, FusionMode::kSeed);
  EXPECT_FALSE(parseFusionMode("kalman", &m));
}

}  // namespace
}  // namespace visualloc
