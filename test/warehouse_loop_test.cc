// End to end: visualloc_sim_node plays a minute of the warehouse_loop
// scenario (rendered images, noisy odometry) and visualloc_node localizes from
// it. Asserted, against the simulator's ground truth:
//  - the tf tree is map -> odom -> base_link, each frame with one parent;
//  - tf's values: map -> base_link (through odom, looked up at every
//    estimate's stamp) within max_tf_error_m of the truth and within 1 cm
//    RMS over the run, base_link ->
//    each camera the rig file's extrinsics;
//  - map -> odom arrives at >= 10 Hz (ROS time) and is stamped in the future;
//  - once localized (from the first tags seen), every estimate on ~odometry is
//    within 5 cm of the ground truth;
//  - ~pose carries a positive covariance in ROS order, ~detections report
//    accepted tags from both cameras, diagnostics end OK;
//  - with initialpose_at_s, initialpose (the truth at 1 s, before any tag)
//    localizes the robot: estimates from then on, within 5 cm;
//  - ~log_sightings writes every tag seen meanwhile, in stamp order, in a
//    file the core's sightings reader accepts, and beside it the odometry
//    of that span (odometry.csv format);
//  - ~debug_image/left is published (only) once subscribed.
// Also run (alternative_inputs.test) with odometry from tf and intrinsics
// from CameraInfo.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>
#include <mutex>
#include <utility>
#include <vector>

#include <gtest/gtest.h>
#include <geometry_msgs/PoseWithCovarianceStamped.h>
#include <nav_msgs/Odometry.h>
#include <ros/ros.h>
#include <sensor_msgs/Image.h>
#include <std_srvs/SetBool.h>
#include <tf2_ros/buffer.h>
#include <tf2_ros/transform_listener.h>
#include <visualloc/ImageDetections.h>

#include <Eigen/Geometry>

#include "visualloc/camera/rig.h"
#include "visualloc/io/csv_files.h"
#include "visualloc/io/yaml_files.h"

#include "ros_test_support.h"

namespace {

using visualloc_test::Planar;

struct Recorded {
  std::mutex mutex;
  std::vector<nav_msgs::Odometry> estimates;
  std::vector<geometry_msgs::PoseWithCovarianceStamped> poses;
  std::map<std::string, int> accepted_tags_by_camera;
  std::map<std::string, int> images_by_camera;
  std::vector<std::pair<ros::Time, long>> tags_by_image;  // each ~detections: image stamp, tags reported
  bool logging = false;
  long tags_while_logging = 0;
};

TEST(WarehouseLoop, LocalizesWithinFiveCentimetresOfTruth) {
  ros::NodeHandle nh, pnh("~");
  double play_s = 60.0, wall_timeout_s = 240.0, max_error_m = 0.05;
  pnh.param("play_s", play_s, play_s);
  pnh.param("wall_timeout_s", wall_timeout_s, wall_timeout_s);
  pnh.param("max_error_m", max_error_m, max_error_m);

  std::string rig_file;
  pnh.param("rig_file", rig_file, rig_file);
  // initialpose (rviz's "2D Pose Estimate") at this robot time [s], the truth
  // there; < 0: none. Before the first tag is in view (4.5 s in seed 1) the
  // localizer can only know its pose from it.
  double initialpose_at_s = -1.0;
  pnh.param("initialpose_at_s", initialpose_at_s, initialpose_at_s);
  ros::Publisher initialpose_pub = nh.advertise<geometry_msgs::PoseWithCovarianceStamped>("initialpose", 1, true);
  ros::Time initialpose_stamp;
  double max_tf_error_m = 0.05;  // tf map -> base_link vs the truth (as the estimates)
  pnh.param("max_tf_error_m", max_tf_error_m, max_tf_error_m);

  visualloc_test::GroundTruth truth(nh);
  visualloc_test::TfRecorder tf(nh, "map", "odom");
  tf2_ros::Buffer tf_buffer(ros::Duration(600.0));  // the whole run, looked up afterwards
  tf2_ros::TransformListener tf_listener(tf_buffer);
  visualloc_test::DiagnosticsRecorder diagnostics(nh);
  Recorded rec;
  ros::Subscriber odo = nh.subscribe<nav_msgs::Odometry>("visualloc/odometry", 1000, [&](const nav_msgs::OdometryConstPtr& m) {
    std::lock_guard<std::mutex> lock(rec.mutex);
    rec.estimates.push_back(*m);
  });
  ros::Subscriber pose = nh.subscribe<geometry_msgs::PoseWithCovarianceStamped>(
      "visualloc/pose", 1000, [&](const geometry_msgs::PoseWithCovarianceStampedConstPtr& m) {
        std::lock_guard<std::mutex> lock(rec.mutex);
        rec.poses.push_back(*m);
      });
  ros::Subscriber det = nh.subscribe<visualloc::ImageDetections>(
      "visualloc/detections", 100, [&](const visualloc::ImageDetectionsConstPtr& m) {
        std::lock_guard<std::mutex> lock(rec.mutex);
        ++rec.images_by_camera[m->camera];
        if (rec.logging) rec.tags_while_logging += static_cast<long>(m->tags.size());
        rec.tags_by_image.emplace_back(m->header.stamp, static_cast<long>(m->tags.size()));
        for (const auto& t : m->tags) rec.accepted_tags_by_camera[m->camera] += t.accepted ? 1 : 0;
      });

  // Playback starts once every recorder here is connected (the sim node's
  // ~wait_for_start): nothing is missed on a loaded machine. From then on the
  // deadlines are in robot time; wall_timeout_s is only a safety net.
  ASSERT_TRUE(visualloc_test::startPlayback(
      {&truth.subscriber(), &tf.subscriber(), &diagnostics.subscriber(), &odo, &pose, &det}));
  const ros::WallTime deadline = ros::WallTime::now() + ros::WallDuration(wall_timeout_s);
  // Sightings logging from the first estimate on, for half the run.
  ASSERT_TRUE(ros::service::waitForService("visualloc/log_sightings", ros::Duration(wall_timeout_s)));
  if (initialpose_at_s >= 0.0) {
    ASSERT_TRUE(visualloc_test::waitFor([&] { return truth.span_s() >= initialpose_at_s; }, wall_timeout_s, 0.02));
    const ros::Time stamp = truth.lastStamp();
    const std::optional<Planar> p = truth.at(stamp);
    ASSERT_TRUE(p.has_value());
    geometry_msgs::PoseWithCovarianceStamped m;
    m.header.stamp = stamp;
    m.header.frame_id = "map";
    m.pose.pose.position.x = p->x;
    m.pose.pose.position.y = p->y;
    m.pose.pose.orientation.z = std::sin(0.5 * p->yaw);
    m.pose.pose.orientation.w = std::cos(0.5 * p->yaw);
    m.pose.covariance[0] = m.pose.covariance[7] = 0.02 * 0.02;
    m.pose.covariance[35] = 0.01 * 0.01;
    initialpose_pub.publish(m);
    initialpose_stamp = stamp;
    std::printf("initialpose sent at %.2f s of robot time: x %.3f y %.3f yaw %.3f\n",
                (stamp - truth.firstStamp()).toSec(), p->x, p->y, p->yaw);
  }
  while (ros::ok() && truth.span_s() < 5.0 && ros::WallTime::now() < deadline) ros::WallDuration(0.2).sleep();
  std_srvs::SetBool log;
  log.request.data = true;
  ASSERT_TRUE(ros::service::call("visualloc/log_sightings", log));
  ASSERT_TRUE(log.response.success) << log.response.message;
  const std::string sightings_path = log.response.message;
  {
    std::lock_guard<std::mutex> lock(rec.mutex);
    rec.logging = true;
  }
  bool logging = true;
  int debug_images = 0;
  std::string debug_encoding;
  ros::Subscriber debug;
  while (ros::ok() && truth.span_s() < play_s - 1.0 && ros::WallTime::now() < deadline) {
    ros::WallDuration(0.5).sleep();
    if (logging && truth.span_s() > 0.5 * play_s) {
      {
        std::lock_guard<std::mutex> lock(rec.mutex);
        rec.logging = false;
      }
      ros::WallDuration(0.3).sleep();  // images in flight
      log.request.data = false;
      ASSERT_TRUE(ros::service::call("visualloc/log_sightings", log));
      logging = false;
      debug = nh.subscribe<sensor_msgs::Image>("visualloc/debug_image/left", 2, [&](const sensor_msgs::ImageConstPtr& m) {
        std::lock_guard<std::mutex> lock(rec.mutex);
        ++debug_images;
        debug_encoding = m->encoding + " " + std::to_string(m->width) + "x" + std::to_string(m->height);
      });
    }
  }
  ASSERT_GE(truth.span_s(), play_s - 1.0) << "the simulated robot did not play " << play_s
                                          << " s of robot time within " << wall_timeout_s << " s of wall time";
  // The last estimates: until one is stamped within 1.5 s of the end of the
  // truth (the sim plays on to play_s), or 20 s of wall time.
  visualloc_test::waitFor(
      [&] {
        std::lock_guard<std::mutex> lock(rec.mutex);
        return !rec.estimates.empty() && truth.span_s() >= play_s - 0.1 &&
               rec.estimates.back().header.stamp.toSec() >= truth.lastStamp().toSec() - 1.5;
      },
      20.0);

  // The tf tree.
  EXPECT_EQ(tf.parentsOf("odom"), std::set<std::string>{"map"});
  EXPECT_EQ(tf.parentsOf("base_link"), std::set<std::string>{"odom"});
  EXPECT_EQ(tf.parentsOf("left_optical_frame"), std::set<std::string>{"base_link"});
  EXPECT_EQ(tf.parentsOf("right_optical_frame"), std::set<std::string>{"base_link"});

  // The tf values, as a user's node reads them (tf2 lookupTransform).
  // base_link -> each camera: the rig file's extrinsics.
  if (!rig_file.empty()) {
    const visualloc::Rig rig = visualloc::loadRig(rig_file);
    for (const visualloc::RigCamera& c : rig.cameras) {
      geometry_msgs::TransformStamped t;
      ASSERT_NO_THROW(t = tf_buffer.lookupTransform("base_link", c.name + "_optical_frame", ros::Time(0)))
          << c.name;
      const auto& tr = t.transform.translation;
      const auto& q = t.transform.rotation;
      const Eigen::Quaterniond q_tf(q.w, q.x, q.y, q.z);
      const Eigen::Quaterniond q_rig(c.T_base_camera.rotation());
      const double dp = (Eigen::Vector3d(tr.x, tr.y, tr.z) - c.T_base_camera.translation()).norm();
      const double dr = q_tf.angularDistance(q_rig);
      std::printf("tf base_link -> %s_optical_frame vs %s: %.2g m, %.2g rad\n", c.name.c_str(), rig_file.c_str(), dp,
                  dr);
      EXPECT_LT(dp, 1e-4) << c.name;
      EXPECT_LT(dr, 1e-4) << c.name;
    }
  }
  // map -> base_link through map -> odom -> base_link at every estimate's
  // stamp, against the ground truth (and against the estimate itself).
  {
    std::vector<ros::Time> stamps;
    {
      std::lock_guard<std::mutex> lock(rec.mutex);
      for (const nav_msgs::Odometry& e : rec.estimates) stamps.push_back(e.header.stamp);
    }
    int looked_up = 0, failed = 0;
    double worst = 0.0, sum2 = 0.0, worst_yaw = 0.0;
    std::string first_failure;
    for (const ros::Time& stamp : stamps) {
      const std::optional<Planar> t = truth.at(stamp);
      if (!t) continue;
      geometry_msgs::TransformStamped m;
      try {
        m = tf_buffer.lookupTransform("map", "base_link", stamp);
      } catch (const tf2::TransformException& ex) {
        if (first_failure.empty()) first_failure = ex.what();
        ++failed;
        continue;
      }
      ++looked_up;
      const auto& q = m.transform.rotation;
      const double err = std::hypot(m.transform.translation.x - t->x, m.transform.translation.y - t->y);
      sum2 += err * err;
      worst = std::max(worst, err);
      worst_yaw = std::max(
          worst_yaw, std::abs(visualloc_test::wrap(visualloc_test::yawOfQuaternion(q.x, q.y, q.z, q.w) - t->yaw)));
    }
    std::printf("tf map -> base_link at %d estimate stamps (%d not available): RMSE %.4f m, max %.4f m, max yaw %.4f rad\n",
                looked_up, failed, looked_up ? std::sqrt(sum2 / looked_up) : 0.0, worst, worst_yaw);
    ASSERT_GT(looked_up, 100) << "tf map -> base_link (almost) never available: " << first_failure;
    EXPECT_LE(failed, 0.02 * (looked_up + failed)) << "tf map -> base_link missing at estimate stamps: " << first_failure;
    EXPECT_LE(worst, max_tf_error_m) << "tf map -> base_link this far from the truth";
    EXPECT_LE(std::sqrt(sum2 / looked_up), 0.01) << "tf map -> base_link: RMSE over the run above 1 cm";
    ::testing::Test::RecordProperty("tf_position_max_m", std::to_string(worst));
  }

  // map -> odom rate, over the localized part of the run.
  const std::vector<ros::Time> arrivals = tf.arrivals();
  ASSERT_GT(arrivals.size(), 10u) << "map -> odom was (almost) never published";
  const double span_s = (arrivals.back() - arrivals.front()).toSec();
  const double rate_hz = (arrivals.size() - 1) / span_s;
  double max_gap_s = 0.0;
  for (std::size_t i = 1; i < arrivals.size(); ++i) max_gap_s = std::max(max_gap_s, (arrivals[i] - arrivals[i - 1]).toSec());
  std::printf("map -> odom: %zu messages over %.1f s of ROS time: %.1f Hz, largest gap %.3f s, stamped %.3f s ahead\n",
              arrivals.size(), span_s, rate_hz, max_gap_s, tf.lastFutureOffset_s());
  EXPECT_GE(rate_hz, 10.0);
  EXPECT_LT(max_gap_s, 1.0) << "map -> odom must be republished continuously";
  EXPECT_GT(tf.lastFutureOffset_s(), 0.0) << "map -> odom should be stamped slightly in the future";
  EXPECT_GT(span_s, 0.8 * (play_s - 10.0)) << "localized for only part of the run";

  // Accuracy of every estimate since the localizer initialized.
  std::lock_guard<std::mutex> lock(rec.mutex);
  ASSERT_FALSE(rec.estimates.empty()) << "no estimate on ~odometry";
  double sum2 = 0.0, worst = 0.0, worst_yaw = 0.0;
  ros::Time worst_at;
  int n = 0;
  for (const nav_msgs::Odometry& e : rec.estimates) {
    EXPECT_EQ(e.header.frame_id, "map");
    EXPECT_EQ(e.child_frame_id, "base_link");
    const std::optional<Planar> t = truth.at(e.header.stamp);
    if (!t) continue;
    const double err = std::hypot(e.pose.pose.position.x - t->x, e.pose.pose.position.y - t->y);
    const auto& q = e.pose.pose.orientation;
    const double yaw_err = std::abs(visualloc_test::wrap(visualloc_test::yawOfQuaternion(q.x, q.y, q.z, q.w) - t->yaw));
    sum2 += err * err;
    ++n;
    if (err > worst) {
      worst = err;
      worst_at = e.header.stamp;
    }
    worst_yaw = std::max(worst_yaw, yaw_err);
  }
  ASSERT_GT(n, 100) << "too few estimates could be compared with the truth";
  if (!initialpose_stamp.isZero()) {
    // Localized from initialpose alone until the first tag (4.5 s): estimates
    // (within max_error_m of the truth, checked above) from its stamp on.
    const ros::Time before_tags = truth.firstStamp() + ros::Duration(4.0);
    int from_initialpose = 0;
    for (const nav_msgs::Odometry& e : rec.estimates) {
      from_initialpose += e.header.stamp >= initialpose_stamp && e.header.stamp < before_tags ? 1 : 0;
    }
    std::printf("estimates between initialpose and 4 s (before any tag): %d\n", from_initialpose);
    EXPECT_GT(from_initialpose, 10) << "initialpose did not localize the robot";
  }
  const double first_s = (rec.estimates.front().header.stamp - truth.firstStamp()).toSec();
  std::printf("estimates: %d compared, first at %.2f s, position RMSE %.4f m, max %.4f m (at %.2f s), max yaw error %.4f rad\n",
              n, first_s, std::sqrt(sum2 / n), worst, worst_at.toSec(), worst_yaw);
  ::testing::Test::RecordProperty("position_rmse_m", std::to_string(std::sqrt(sum2 / n)));
  ::testing::Test::RecordProperty("position_max_m", std::to_string(worst));
  EXPECT_LE(worst, max_error_m) << "an estimate was " << worst << " m from the truth at t = " << worst_at.toSec();

  // ~pose: covariance in ROS order (x, y, z, rot_x, rot_y, rot_z), positive.
  ASSERT_FALSE(rec.poses.empty()) << "no ~pose message";
  for (const auto& p : rec.poses) {
    const auto& c = p.pose.covariance;
    EXPECT_GT(c[0], 0.0);
    EXPECT_GT(c[7], 0.0);
    EXPECT_GT(c[35], 0.0) << "yaw variance";
    EXPECT_LT(c[14], 1e-3) << "z is not estimated: small, positive";
    EXPECT_GT(c[14], 0.0);
    EXPECT_LT(c[0], 0.05 * 0.05) << "position sigma above 5 cm while localized";
  }

  // Detections from both cameras, tags accepted.
  for (const char* cam : {"left", "right"}) {
    EXPECT_GT(rec.images_by_camera[cam], 0.5 * 15 * play_s) << cam << ": too few images processed";
    EXPECT_GT(rec.accepted_tags_by_camera[cam], 0) << cam << ": no tag accepted";
  }
  std::printf("images processed: left %d, right %d; accepted tags: left %d, right %d\n", rec.images_by_camera["left"],
              rec.images_by_camera["right"], rec.accepted_tags_by_camera["left"], rec.accepted_tags_by_camera["right"]);

  // The sightings log: sorted, readable by the core, one row per tag
  // reported on ~detections for the images stamped within its span (by
  // stamp, not by when this test switched logging: on a loaded machine
  // images are in flight for long; at the span's ends the other camera's
  // images may straddle the switch).
  std::vector<visualloc::Sighting> rows;
  ASSERT_NO_THROW(rows = visualloc::readSightingsCsv(sightings_path)) << sightings_path;
  ASSERT_GT(rows.size(), 100u);
  const auto [first_row, last_row] = std::minmax_element(
      rows.begin(), rows.end(), [](const auto& a, const auto& b) { return a.stamp_ns < b.stamp_ns; });
  long tags_in_span = 0;
  for (const auto& [stamp, n_tags] : rec.tags_by_image) {
    const visualloc::TimeNs t = static_cast<visualloc::TimeNs>(stamp.toNSec());
    if (t >= first_row->stamp_ns && t <= last_row->stamp_ns) tags_in_span += n_tags;
  }
  std::printf("sightings: %zu rows in %s; %ld tags reported for the images of its span (%ld while logging)\n",
              rows.size(), sightings_path.c_str(), tags_in_span, rec.tags_while_logging);
  EXPECT_NEAR(static_cast<double>(rows.size()), static_cast<double>(tags_in_span), 0.02 * tags_in_span + 10);
  for (const auto& r : rows) EXPECT_TRUE(r.camera == "left" || r.camera == "right") << r.camera;
  // Beside it the odometry of the same span (sightings -> odometry in the
  // name), readable by the core: the folder feeds `visualloc survey`.
  std::string odometry_path = sightings_path;
  odometry_path.replace(odometry_path.rfind("sightings"), 9, "odometry");
  std::vector<visualloc::StampedPose> odometry;
  ASSERT_NO_THROW(odometry = visualloc::readPosesCsv(odometry_path)) << odometry_path;
  ASSERT_GT(odometry.size(), 100u) << odometry_path;
  for (std::size_t i = 1; i < odometry.size(); ++i)
    ASSERT_GT(odometry[i].stamp_ns, odometry[i - 1].stamp_ns) << odometry_path << " row " << i + 1;
  if (!rows.empty()) {
    EXPECT_LE(odometry.front().stamp_ns, rows.front().stamp_ns + 100000000) << "the odometry log starts late";
    EXPECT_GE(odometry.back().stamp_ns, rows.back().stamp_ns - 100000000) << "the odometry log stops early";
  }

  // The debug image, once subscribed.
  EXPECT_GT(debug_images, 5) << "~debug_image/left not published while subscribed";
  EXPECT_EQ(debug_encoding, "bgr8 640x480");

  // Diagnostics end healthy.
  const auto loc = diagnostics.of("visualloc: localizer");
  ASSERT_FALSE(loc.empty()) << "no localizer diagnostics";
  EXPECT_EQ(loc.back().level, 0) << loc.back().message;
  const auto odom = diagnostics.of("visualloc: odometry");
  ASSERT_FALSE(odom.empty());
  EXPECT_EQ(odom.back().level, 0) << odom.back().message;
}

}  // namespace

int main(int argc, char** argv) {
  testing::InitGoogleTest(&argc, argv);
  ros::init(argc, argv, "warehouse_loop_test");
  ros::AsyncSpinner spinner(2);
  spinner.start();
  return RUN_ALL_TESTS();
}
