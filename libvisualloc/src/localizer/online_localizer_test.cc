// The online loop's rules (localizer/online_localizer.h), each against the
// truth of a synthetic drive or a hand-computed value: what the node used
// to decide alone (odometry gaps, stale odometry, time jumps, the operator's
// pose, faults, image admission) and that several cameras detected in
// parallel give the serialized result.
#include "visualloc/localizer/online_localizer.h"

#include <gtest/gtest.h>

#include <cmath>
#include <map>
#include <random>
#include <thread>

#include "localizer/localizer_test_scene.h"
#include "visualloc/core/error.h"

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

// A drive towards the tags, turning: the truth at step k (20 ms steps).
Pose2 truthAt(int k) { return Pose2{0.5 + 0.01 * k, 0.0 + 0.002 * k, 0.004 * k}; }
const Pose2 kOdom0{10.0, -3.0, 1.0};  // odometry has its own origin
Pose3 odomAt(int k) { return toPose3(compose(kOdom0, between(truthAt(0), truthAt(k)))); }

double errorM(const OnlineEstimate& e, const Pose2& truth) {
  const Pose2 p = toPose2(e.estimate.T_map_base);
  return std::hypot(p.x - truth.x, p.y - truth.y);
}

TEST(OnlineLocalizer, TracksTheTruthLikeTheLocalizerWhenNothingGoesWrong) {
  const TagMap map = sceneMap();
  const Rig rig = testing::testRig();
  OnlineLocalizer online(map, rig, atOnce());
  Localizer plain(map, rig, atOnce());
  std::mt19937 rng_a(5), rng_b(5);
  for (int k = 0; k <= 150; ++k) {
    EXPECT_EQ(online.addOdometry(k * 20 * kMs + 1, odomAt(k), k * 20 * kMs + 1), OdometryOutcome::kAccepted);
    plain.addOdometry(k * 20 * kMs + 1, odomAt(k));
    if (k % 3 == 0 && k > 0) {
      const int cam = (k / 3) % 2;
      const TimeNs stamp = k * 20 * kMs - 10 * kMs;
      const ImageReport r = online.addDetections(stamp, cam, detect(map, rig, cam, truthAt(k), &rng_a));
      EXPECT_FALSE(r.withheld) << r.outcomeText();
      plain.addDetections(stamp, cam, detect(map, rig, cam, truthAt(k), &rng_b));
    }
  }
  const auto e = online.estimate(150 * 20 * kMs + 1);
  ASSERT_TRUE(e.has_value());
  EXPECT_FALSE(e->stale);
  EXPECT_LT(errorM(*e, truthAt(150)), 0.03);
  const auto p = plain.estimate();
  ASSERT_TRUE(p.has_value());
  EXPECT_EQ((p->T_map_base.matrix() - e->estimate.T_map_base.matrix()).norm(), 0.0);
  EXPECT_EQ((p->covariance - e->estimate.covariance).norm(), 0.0);
}

TEST(OnlineLocalizer, ImagesInAnOdometryGapAreNotFused) {
  const TagMap map = sceneMap();
  const Rig rig = testing::testRig();
  OnlineLocalizer loc(map, rig, atOnce());
  std::mt19937 rng(7);
  int withheld = 0;
  for (int k = 0; k <= 200; ++k) {
    const TimeNs stamp = k * 20 * kMs + 1;
    // Odometry stalls from step 80 to 130 (1 s, > odom_timeout_s 0.5 s) while
    // the robot keeps turning; the images of the gap are processed after it.
    if (k < 80 || k >= 130) loc.addOdometry(stamp, odomAt(k), stamp);
    if (k == 130) {
      for (int j = 90; j < 125; j += 5) {
        const auto seen = detect(map, rig, 1, truthAt(j), &rng);  // the right camera, turning left
        ASSERT_FALSE(seen.empty());
        const ImageReport r = loc.addDetections(j * 20 * kMs, 1, seen);
        EXPECT_TRUE(r.withheld);
        EXPECT_EQ(r.outcome, ImageOutcome::kNotFused);
        EXPECT_NE(r.outcomeText().find("gap of the odometry"), std::string::npos) << r.outcomeText();
        EXPECT_EQ(r.tags.size(), seen.size());  // still reported
        ++withheld;
      }
    }
    if (k % 3 == 0 && k > 0 && (k < 80 || k > 130)) {
      const ImageReport r = loc.addDetections(stamp - 10 * kMs, k % 2, detect(map, rig, k % 2, truthAt(k), &rng));
      EXPECT_FALSE(r.withheld) << k << ": " << r.outcomeText();
    }
  }
  const OnlineStatus s = loc.status(200 * 20 * kMs + 1);
  EXPECT_EQ(s.images_withheld, withheld);
  EXPECT_EQ(s.odometry_gap_from_ns, 79 * 20 * kMs + 1);
  EXPECT_EQ(s.odometry_gap_to_ns, 130 * 20 * kMs + 1);
  const auto e = loc.estimate(200 * 20 * kMs + 1);
  ASSERT_TRUE(e.has_value());
  EXPECT_LT(errorM(*e, truthAt(200)), 0.03);
}

TEST(OnlineLocalizer, AnImageFarAheadOfTheOdometryIsNotFused) {
  const TagMap map = sceneMap();
  const Rig rig = testing::testRig();
  OnlineLocalizer loc(map, rig, atOnce());
  std::mt19937 rng(3);
  const ImageReport none = loc.addDetections(10 * kMs, 0, detect(map, rig, 0, truthAt(0), &rng));
  EXPECT_TRUE(none.withheld);
  EXPECT_EQ(none.outcome, ImageOutcome::kNotFused);
  EXPECT_EQ(none.outcomeText(), "not fused: no odometry yet");
  loc.addOdometry(20 * kMs, odomAt(1), 20 * kMs);
  // 0.25 s ahead of the newest odometry (max_image_ahead_s 0.1): withheld...
  const ImageReport ahead = loc.addDetections(270 * kMs, 0, detect(map, rig, 0, truthAt(13), &rng));
  EXPECT_TRUE(ahead.withheld);
  EXPECT_NE(ahead.outcomeText().find("0.250 s after the newest odometry"), std::string::npos) << ahead.outcomeText();
  // ...0.05 s ahead: fused.
  const ImageReport near = loc.addDetections(70 * kMs, 0, detect(map, rig, 0, truthAt(3), &rng));
  EXPECT_FALSE(near.withheld) << near.outcomeText();
  EXPECT_TRUE(near.measured);
}

TEST(OnlineLocalizer, OutputDelayPublishesEachSampleWithTheImagesStampedBeforeIt) {
  // output_delay_s 0.1: each image (stamped 10 ms before an odometry sample)
  // arrives after that sample. The estimate published for a sample must be
  // what the loop publishes at once when every image arrives in time (just
  // after the sample before its stamp), and it goes out 0.1 s later (odometry
  // stamps); when the odometry stops, the held samples go out after 0.1 s of clock.
  const TagMap map = sceneMap();
  const Rig rig = testing::testRig();
  LocalizerOptions delayed_options;
  delayed_options.online.output_delay_s = 0.1;
  OnlineLocalizer delayed(map, rig, delayed_options), in_time(map, rig, atOnce());
  std::mt19937 rng(5);
  std::map<TimeNs, OnlineEstimate> want, got;
  const auto stampOf = [](int k) { return k * 20 * kMs + 1; };
  for (int k = 0; k <= 150; ++k) {
    const TimeNs t = stampOf(k);
    std::vector<TagDetection> det;
    const bool image = k % 3 == 2 && k < 150;  // stamped 10 ms before sample k + 1
    if (image) det = detect(map, rig, (k / 3) % 2, truthAt(k) /* near enough */, &rng);
    in_time.addOdometry(t, odomAt(k), t);
    if (image) in_time.addDetections(t + 10 * kMs, (k / 3) % 2, det);
    if (const auto e = in_time.estimate(t)) want[e->estimate.stamp_ns] = *e;
    delayed.addOdometry(t, odomAt(k), t);
    if (const auto e = delayed.estimate(t)) {
      EXPECT_LE(e->estimate.stamp_ns, t - 100 * kMs) << "published before the delay";
      EXPECT_GT(e->estimate.stamp_ns, t - 120 * kMs) << "held longer than the delay and one sample";
      got[e->estimate.stamp_ns] = *e;
    }
    if (image) {
      // Arrives after the sample it precedes: 10 ms late.
      const ImageReport r = delayed.addDetections(t + 10 * kMs, (k / 3) % 2, det);
      EXPECT_FALSE(r.withheld) << r.outcomeText();
    }
  }
  ASSERT_GT(got.size(), 100u);
  long compared = 0;
  for (const auto& [stamp, e] : got) {
    const auto it = want.find(stamp);
    ASSERT_NE(it, want.end());
    const Pose2 a = toPose2(e.estimate.T_map_base), b = toPose2(it->second.estimate.T_map_base);
    EXPECT_NEAR(a.x, b.x, 1e-6) << stamp;
    EXPECT_NEAR(a.y, b.y, 1e-6) << stamp;
    EXPECT_NEAR(a.yaw, b.yaw, 1e-6) << stamp;
    ++compared;
  }
  EXPECT_GT(compared, 100);
  EXPECT_LT(errorM(got.rbegin()->second, truthAt(145)), 0.03);
  EXPECT_EQ(delayed.status(stampOf(150)).localizer.images_after_output, 0);
  // The odometry stops at stampOf(150): 50 ms of clock later still held, 100 ms later all out.
  EXPECT_EQ(delayed.estimate(stampOf(150) + 50 * kMs)->estimate.stamp_ns, stampOf(145));
  EXPECT_EQ(delayed.estimate(stampOf(150) + 100 * kMs)->estimate.stamp_ns, stampOf(150));
}

TEST(OnlineLocalizer, StaleOdometryGrowsTheCovarianceAtTheAssumedTopSpeeds) {
  const TagMap map = sceneMap();
  const Rig rig = testing::testRig();
  LocalizerOptions o = atOnce();
  o.online.stale_odom_speed_mps = 1.5;
  o.online.stale_odom_yaw_rate_rad_s = 1.0;
  o.online.odom_timeout_s = 0.5;
  o.first_fix_max_sigma_m = 0.0;  // the operator's 0.28 m pose published at once (that rule: localizer_test)
  OnlineLocalizer loc(map, rig, o);
  const Cov3 P0 = Eigen::Vector3d(0.04, 0.04, 0.01).asDiagonal();
  loc.addOdometry(1000 * kMs, odomAt(0), 1000 * kMs);
  loc.setPose(1000 * kMs, truthAt(0), P0);
  const auto fresh = loc.estimate(1400 * kMs);  // 0.4 s: not stale yet
  ASSERT_TRUE(fresh.has_value());
  EXPECT_FALSE(fresh->stale);
  const auto stale = loc.estimate(3000 * kMs);  // 2 s without odometry
  ASSERT_TRUE(stale.has_value());
  EXPECT_TRUE(stale->stale);
  EXPECT_DOUBLE_EQ(stale->stale_s, 2.0);
  // sigma grows by 1.5 m/s * 2 s = 3 m and 1 rad/s * 2 s = 2 rad.
  EXPECT_NEAR(stale->estimate.covariance(0, 0), fresh->estimate.covariance(0, 0) + 9.0, 1e-12);
  EXPECT_NEAR(stale->estimate.covariance(1, 1), fresh->estimate.covariance(1, 1) + 9.0, 1e-12);
  EXPECT_NEAR(stale->estimate.covariance(2, 2), fresh->estimate.covariance(2, 2) + 4.0, 1e-12);
  EXPECT_EQ(stale->estimate.T_map_base.matrix(), fresh->estimate.T_map_base.matrix());
  EXPECT_EQ(fresh->stale_velocity_covariance, Cov3::Zero());
  EXPECT_EQ(stale->stale_velocity_covariance, Cov3(Eigen::Vector3d(2.25, 2.25, 1.0).asDiagonal()));
  EXPECT_DOUBLE_EQ(loc.status(3000 * kMs).odometry_stale_s, 2.0);
  // Odometry resumes: no longer stale.
  loc.addOdometry(3000 * kMs, odomAt(0), 3000 * kMs);
  EXPECT_FALSE(loc.estimate(3000 * kMs)->stale);
}

TEST(OnlineLocalizer, TimeJumpsBackResetAndTheTagsReinitialize) {
  const TagMap map = sceneMap();
  const Rig rig = testing::testRig();
  OnlineLocalizer loc(map, rig, atOnce());
  std::mt19937 rng(9);
  for (int k = 0; k <= 60; ++k) {
    loc.addOdometry(10000 * kMs + k * 20 * kMs, odomAt(k), 10000 * kMs + k * 20 * kMs);
    if (k % 3 == 0 && k > 0)
      loc.addDetections(10000 * kMs + k * 20 * kMs - 10 * kMs, 0, detect(map, rig, 0, truthAt(k), &rng));
  }
  ASSERT_TRUE(loc.estimate(11200 * kMs).has_value());
  // A little back: the sample is rejected; the same stamp: a duplicate.
  EXPECT_EQ(loc.addOdometry(11100 * kMs, odomAt(60), 11200 * kMs), OdometryOutcome::kInPast);
  EXPECT_EQ(loc.addOdometry(11200 * kMs, odomAt(60), 11200 * kMs), OdometryOutcome::kDuplicate);
  // A bag loop: 10 s back. Reset: lost until tags are seen again.
  EXPECT_EQ(loc.addOdometry(1200 * kMs, odomAt(60), 1200 * kMs), OdometryOutcome::kReset);
  EXPECT_FALSE(loc.estimate(1200 * kMs).has_value());
  EXPECT_EQ(loc.status(1200 * kMs).resets, 1);
  for (int k = 61; k <= 120; ++k) {
    loc.addOdometry(1200 * kMs + (k - 60) * 20 * kMs, odomAt(k), 0);
    if (k % 3 == 0)
      loc.addDetections(1200 * kMs + (k - 60) * 20 * kMs - 10 * kMs, 0, detect(map, rig, 0, truthAt(k), &rng));
  }
  const auto e = loc.estimate(0);
  ASSERT_TRUE(e.has_value());
  EXPECT_LT(errorM(*e, truthAt(120)), 0.03);
  // The clock going back by more than time_jump_reset_s resets too; by less, not.
  EXPECT_FALSE(loc.observeClock(5000 * kMs));
  EXPECT_FALSE(loc.observeClock(4500 * kMs));
  EXPECT_TRUE(loc.observeClock(2000 * kMs));
  EXPECT_FALSE(loc.estimate(2000 * kMs).has_value());
  EXPECT_EQ(loc.status(2000 * kMs).resets, 2);
}

TEST(OnlineLocalizer, AnImageDetectedBeforeAResetIsNotFused) {
  const TagMap map = sceneMap();
  const Rig rig = testing::testRig();
  OnlineLocalizer loc(map, rig, atOnce());
  std::vector<std::uint8_t> pixels(640 * 480, 128);
  loc.addOdometry(20 * kMs, odomAt(1), 20 * kMs);
  // A blank image (no tags), after a reset happened meanwhile: here the reset
  // comes first, so the image's generation is the new one and it is fused.
  loc.reset("test");
  loc.addOdometry(40 * kMs, odomAt(2), 40 * kMs);
  const ImageReport r = loc.addImage(30 * kMs, 0, ImageView{640, 480, 1, 640, pixels.data()});
  EXPECT_FALSE(r.withheld) << r.outcomeText();
  EXPECT_EQ(r.outcome, ImageOutcome::kNoTags);
  EXPECT_EQ(r.outcomeText(), "no_tags");
  EXPECT_EQ(loc.status(40 * kMs).last_reset, "test");
}

TEST(OnlineLocalizer, TheOperatorsPoseWithoutACovarianceTakesTheInitialOne) {
  const TagMap map = sceneMap();
  const Rig rig = testing::testRig();
  LocalizerOptions o = atOnce();
  o.ekf.init_sigma_m = 0.4;
  o.ekf.init_sigma_rad = 0.2;
  o.first_fix_max_sigma_m = 0.0;  // published at once, to read its covariance (the gate: localizer_test)
  OnlineLocalizer loc(map, rig, o);
  loc.addOdometry(500 * kMs, odomAt(0), 500 * kMs);
  // rviz's zero covariance, stamped in the future: at the newest odometry, with init_sigma.
  loc.setPose(900 * kMs, Pose2{1.0, 2.0, 0.3}, Cov3::Zero());
  const auto e = loc.estimate(500 * kMs);
  ASSERT_TRUE(e.has_value());
  EXPECT_EQ(e->estimate.stamp_ns, 500 * kMs);
  EXPECT_NEAR(e->estimate.covariance(0, 0), 0.16, 1e-9);
  EXPECT_NEAR(e->estimate.covariance(1, 1), 0.16, 1e-9);
  EXPECT_NEAR(e->estimate.covariance(2, 2), 0.04, 1e-9);
  const Pose2 p = toPose2(e->estimate.T_map_base);
  EXPECT_NEAR(p.x, 1.0, 1e-9);
  EXPECT_NEAR(p.y, 2.0, 1e-9);
  EXPECT_NEAR(p.yaw, 0.3, 1e-9);
}

TEST(OnlineLocalizer, AFaultyFilterCovarianceIsReportedAndTheEstimateWithheld) {
  const TagMap map = sceneMap();
  const Rig rig = testing::testRig();
  LocalizerOptions o = atOnce();
  o.ekf.a_tt = 1e200;  // finite, but var = a^2 |d| overflows to infinity with the first motion
  o.ekf.floor_trans_m_per_sqrt_s = 0.0;
  o.first_fix_max_sigma_m = 0.0;  // the operator's 0.14 m pose published at once (the gate: localizer_test)
  OnlineLocalizer loc(map, rig, o);
  loc.addOdometry(20 * kMs, odomAt(0), 20 * kMs);
  loc.setPose(20 * kMs, truthAt(0), Eigen::Vector3d(0.01, 0.01, 0.01).asDiagonal());
  ASSERT_TRUE(loc.estimate(20 * kMs).has_value());
  loc.addOdometry(40 * kMs, odomAt(5), 40 * kMs);
  EXPECT_FALSE(loc.estimate(40 * kMs).has_value());
  const OnlineStatus s = loc.status(40 * kMs);
  EXPECT_NE(s.fault.find("not finite and positive definite"), std::string::npos) << s.fault;
  EXPECT_EQ(s.faults, 1);
}

TEST(OnlineLocalizer, SeedAndOdometryModesCarryTheNominalCovariance) {
  const TagMap map = sceneMap();
  const Rig rig = testing::testRig();
  for (FusionMode mode : {FusionMode::kSeed, FusionMode::kOdometry}) {
    LocalizerOptions o = atOnce();
    o.mode = mode;
    o.online.nominal_sigma_m = 0.2;
    o.online.nominal_sigma_rad = 0.1;
    OnlineLocalizer loc(map, rig, o);
    loc.addOdometry(20 * kMs, odomAt(0), 20 * kMs);
    loc.setPose(20 * kMs, truthAt(0), Cov3::Identity());
    loc.addOdometry(40 * kMs, odomAt(1), 40 * kMs);
    const auto e = loc.estimate(40 * kMs);
    ASSERT_TRUE(e.has_value()) << fusionModeName(mode);
    EXPECT_NEAR(e->estimate.covariance(0, 0), 0.04, 1e-12);
    EXPECT_NEAR(e->estimate.covariance(2, 2), 0.01, 1e-12);
    EXPECT_TRUE(loc.status(40 * kMs).fault.empty());
  }
}

TEST(OnlineLocalizer, ImagesTooSoonAreDroppedLateOnesUsed) {
  LocalizerOptions o = atOnce();
  o.online.max_image_rate_hz = 20.0;  // 50 ms apart at least
  OnlineLocalizer loc(sceneMap(), testing::testRig(), o);
  const auto admit = [&](int cam, TimeNs stamp) {
    const ImageTicket t = loc.admitImage(cam, stamp);
    EXPECT_EQ(t.id > 0, t.admission != ImageAdmission::kTooSoon);
    loc.withdraw(t);
    return t.admission;
  };
  EXPECT_EQ(admit(0, 1000 * kMs), ImageAdmission::kAdmit);
  EXPECT_EQ(admit(0, 1000 * kMs), ImageAdmission::kTooSoon);  // repeated stamp
  EXPECT_EQ(admit(0, 1030 * kMs), ImageAdmission::kTooSoon);  // 30 ms
  EXPECT_EQ(admit(1, 1030 * kMs), ImageAdmission::kAdmit);    // another camera
  EXPECT_EQ(admit(0, 1060 * kMs), ImageAdmission::kAdmit);
  EXPECT_EQ(admit(0, 1040 * kMs), ImageAdmission::kLate);     // out of order: used
  EXPECT_EQ(admit(0, 10 * kMs), ImageAdmission::kAdmit);      // 1.05 s back: a new timeline
  EXPECT_EQ(admit(0, 30 * kMs), ImageAdmission::kTooSoon);    // ...where the rate counts again
  const OnlineStatus s = loc.status(0);
  EXPECT_EQ(s.images_too_soon, 3);
  EXPECT_EQ(s.images_late, 1);
}

TEST(OnlineLocalizer, NothingIsFusedBeforeEveryCamerasIntrinsics) {
  const TagMap map = sceneMap();
  const Rig rig = testing::testRig();
  LocalizerOptions o = atOnce();
  o.online.wait_for_intrinsics = true;
  OnlineLocalizer loc(map, rig, o);
  std::mt19937 rng(1);
  EXPECT_TRUE(loc.status(0).waiting_for_intrinsics);
  EXPECT_EQ(loc.addOdometry(20 * kMs, odomAt(1), 20 * kMs), OdometryOutcome::kNoLocalizer);
  EXPECT_TRUE(loc.addDetections(10 * kMs, 0, detect(map, rig, 0, truthAt(1), &rng)).withheld);
  loc.setCameraModel(0, rig.cameras[0].model);
  EXPECT_TRUE(loc.status(0).waiting_for_intrinsics);
  loc.setCameraModel(1, rig.cameras[1].model);
  EXPECT_FALSE(loc.status(0).waiting_for_intrinsics);
  EXPECT_EQ(loc.addOdometry(40 * kMs, odomAt(2), 40 * kMs), OdometryOutcome::kAccepted);
  EXPECT_THROW(loc.setCameraModel(5, rig.cameras[0].model), InputError);
}

TEST(OnlineLocalizer, CamerasFusedFromTwoThreadsGiveTheSerializedResult) {
  const TagMap map = sceneMap();
  const Rig rig = testing::testRig();
  // The detections of both cameras, made once.
  std::mt19937 rng(11);
  std::vector<std::vector<TagDetection>> det[2];
  for (int k = 0; k <= 150; ++k)
    for (int cam = 0; cam < 2; ++cam) det[cam].push_back(detect(map, rig, cam, truthAt(k), &rng));
  const auto run = [&](bool threads) {
    OnlineLocalizer loc(map, rig, atOnce());
    for (int k = 0; k <= 150; ++k) {
      loc.addOdometry(k * 20 * kMs + 1, odomAt(k), k * 20 * kMs + 1);
      if (k % 2 || k == 0) continue;
      // Admitted in arrival order (camera 1 first), then fused from two
      // threads that may finish in any order.
      ImageTicket t[2];
      t[1] = loc.admitImage(1, k * 20 * kMs - 8 * kMs);
      t[0] = loc.admitImage(0, k * 20 * kMs - 5 * kMs);
      const auto feed = [&](int cam) { loc.addDetections(t[cam], det[cam][k]); };
      if (threads) {
        std::thread a(feed, 0), b(feed, 1);  // camera 0 started first: it waits for camera 1
        a.join();
        b.join();
      } else {
        feed(1);
        feed(0);
      }
    }
    return *loc.estimate(150 * 20 * kMs + 1);
  };
  const OnlineEstimate serial = run(false), parallel = run(true);
  EXPECT_LT(errorM(serial, truthAt(150)), 0.03);
  EXPECT_EQ(serial.estimate.T_map_base.matrix(), parallel.estimate.T_map_base.matrix());
  EXPECT_EQ(serial.estimate.covariance, parallel.estimate.covariance);
}

}  // namespace
}  // namespace visualloc
