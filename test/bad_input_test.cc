// Bad input: visualloc_node keeps running, reports each problem in its
// diagnostics and recovers. The simulated robot plays 30 s of warehouse_loop
// twice (~loop: /clock and every stamp jump back 30 s, as a looping bag); the
// right camera reaches the node through this test, which, in robot time t of
// the first lap:
//   4 s - 14 s   stops relaying it (the camera stops), and meanwhile sends
//   8.0 s        a zero-size image,
//   9.5 s        a truncated one (data shorter than step * height),
//   11.0 s       one with an unknown encoding,
//   12 - 13 s    the camera's real images converted to rgb8,
//   13 - 14 s    and to mono16 (both must be used like mono8);
//   6.0 s        publishes a NaN odometry message.
// Asserted: each problem appears in the node's diagnostics (the bad images
// counted there, each answered with its reason on ~detections); the rgb8 / mono16
// images are detected; the node's estimate is back within 5 cm of the truth
// after the camera resumes and again after the time jump (re-initialized).
#include <cmath>
#include <limits>
#include <mutex>
#include <string>
#include <vector>

#include <cv_bridge/cv_bridge.h>
#include <gtest/gtest.h>
#include <nav_msgs/Odometry.h>
#include <opencv2/imgproc.hpp>
#include <ros/ros.h>
#include <sensor_msgs/Image.h>
#include <sensor_msgs/image_encodings.h>
#include <visualloc/ImageDetections.h>

#include "ros_test_support.h"

namespace {

using visualloc_test::Planar;
constexpr int kWarn = 1;

class Saboteur {
 public:
  explicit Saboteur(ros::NodeHandle& nh)
      : relay_pub_(nh.advertise<sensor_msgs::Image>("relay/right/image_raw", 5)),
        odom_pub_(nh.advertise<nav_msgs::Odometry>("odom", 5)),
        image_sub_(nh.subscribe("right/image_raw", 5, &Saboteur::onImage, this)),
        truth_sub_(nh.subscribe("ground_truth", 100, &Saboteur::onTruth, this)) {}

  // Robot time in the current lap [s] and the lap (0, 1, ...).
  double robotTime() const {
    std::lock_guard<std::mutex> lock(mutex_);
    return t_;
  }
  int lap() const {
    std::lock_guard<std::mutex> lock(mutex_);
    return lap_;
  }
  std::vector<const ros::Subscriber*> subscribers() const { return {&image_sub_, &truth_sub_}; }
  std::vector<ros::Time> convertedStamps() const {
    std::lock_guard<std::mutex> lock(mutex_);
    return converted_;
  }
  bool allSent() const {
    std::lock_guard<std::mutex> lock(mutex_);
    return sent_zero_ && sent_truncated_ && sent_unknown_ && sent_nan_;
  }

 private:
  void onTruth(const geometry_msgs::PoseStamped& m) {
    std::lock_guard<std::mutex> lock(mutex_);
    if (first_.isZero()) first_ = m.header.stamp;
    if (m.header.stamp < last_) ++lap_;
    last_ = m.header.stamp;
    t_ = (m.header.stamp - first_).toSec();
    if (lap_ == 0 && t_ >= 6.0 && !sent_nan_) {
      nav_msgs::Odometry bad;
      bad.header.stamp = m.header.stamp;
      bad.header.frame_id = "odom";
      bad.child_frame_id = "base_link";
      bad.pose.pose.position.x = std::numeric_limits<double>::quiet_NaN();
      bad.pose.pose.orientation.w = 1.0;
      odom_pub_.publish(bad);
      sent_nan_ = true;
    }
  }

  void onImage(const sensor_msgs::ImageConstPtr& msg) {
    std::lock_guard<std::mutex> lock(mutex_);
    const double t = first_.isZero() ? 0.0 : (msg->header.stamp - first_).toSec();
    if (lap_ > 0 || t < 4.0 || t >= 14.0) {
      relay_pub_.publish(msg);
      return;
    }
    if (t >= 8.0 && !sent_zero_) {
      sensor_msgs::Image zero;
      zero.header = msg->header;
      zero.encoding = "mono8";
      relay_pub_.publish(zero);
      sent_zero_ = true;
    } else if (t >= 9.5 && !sent_truncated_) {
      sensor_msgs::Image cut = *msg;
      cut.data.resize(cut.data.size() / 3);
      relay_pub_.publish(cut);
      sent_truncated_ = true;
    } else if (t >= 11.0 && !sent_unknown_) {
      sensor_msgs::Image odd = *msg;
      odd.encoding = "foo";
      relay_pub_.publish(odd);
      sent_unknown_ = true;
    } else if (t >= 12.0) {
      cv_bridge::CvImageConstPtr grey = cv_bridge::toCvShare(msg, "mono8");
      cv_bridge::CvImage out;
      out.header = msg->header;
      if (t < 13.0) {
        cv::cvtColor(grey->image, out.image, cv::COLOR_GRAY2RGB);
        out.encoding = "rgb8";
      } else {
        grey->image.convertTo(out.image, CV_16UC1, 257.0);
        out.encoding = "mono16";
      }
      relay_pub_.publish(out.toImageMsg());
      converted_.push_back(msg->header.stamp);
    }
  }

  mutable std::mutex mutex_;
  ros::Time first_, last_;
  double t_ = 0.0;
  int lap_ = 0;
  bool sent_zero_ = false, sent_truncated_ = false, sent_unknown_ = false, sent_nan_ = false;
  std::vector<ros::Time> converted_;
  ros::Publisher relay_pub_, odom_pub_;
  ros::Subscriber image_sub_, truth_sub_;
};

struct Estimate {
  ros::Time stamp;
  int lap = 0;
  double robot_t = 0.0;  // of the lap, when it arrived
  double x = 0, y = 0;
};

TEST(BadInput, NodeSurvivesReportsAndRecovers) {
  ros::NodeHandle nh;
  visualloc_test::GroundTruth truth(nh);  // both laps have the same stamps and poses
  visualloc_test::DiagnosticsRecorder diagnostics(nh);
  visualloc_test::TfRecorder tf(nh, "map", "odom");
  Saboteur saboteur(nh);
  std::mutex mutex;
  std::vector<Estimate> estimates;
  std::vector<visualloc::ImageDetections> right_detections;
  ros::Subscriber est = nh.subscribe<nav_msgs::Odometry>("visualloc/odometry", 1000, [&](const nav_msgs::OdometryConstPtr& m) {
    std::lock_guard<std::mutex> lock(mutex);
    estimates.push_back({m->header.stamp, saboteur.lap(), saboteur.robotTime(), m->pose.pose.position.x,
                         m->pose.pose.position.y});
  });
  ros::Subscriber det = nh.subscribe<visualloc::ImageDetections>(
      "visualloc/detections", 100, [&](const visualloc::ImageDetectionsConstPtr& m) {
        std::lock_guard<std::mutex> lock(mutex);
        if (m->camera == "right") right_detections.push_back(*m);
      });

  // Playback starts once this test listens (the sim's ~wait_for_start); the
  // deadline is in robot time, the wall time only a safety net.
  std::vector<const ros::Subscriber*> subs = saboteur.subscribers();
  subs.insert(subs.end(), {&truth.subscriber(), &tf.subscriber(), &diagnostics.subscriber(), &est, &det});
  ASSERT_TRUE(visualloc_test::startPlayback(subs));
  const ros::WallTime deadline = ros::WallTime::now() + ros::WallDuration(400.0);
  while (ros::ok() && !(saboteur.lap() >= 1 && saboteur.robotTime() >= 22.0) && ros::WallTime::now() < deadline) {
    ros::WallDuration(0.5).sleep();
  }
  ASSERT_GE(saboteur.lap(), 1) << "the simulated robot did not loop";
  ASSERT_GE(saboteur.robotTime(), 22.0) << "the second lap did not get far enough";
  EXPECT_TRUE(saboteur.allSent());

  // Survived: still publishing map -> odom at the end.
  // In robot time (the sim's /clock): a loaded machine may delay it, not fail it.
  const auto arrivals = tf.arrivals();
  ASSERT_FALSE(arrivals.empty());
  EXPECT_LT((ros::Time::now() - arrivals.back()).toSec(), 1.0) << "map -> odom stopped: did the node die?";

  // Each problem in the diagnostics.
  const std::string cam = "visualloc: camera right", odom = "visualloc: odometry", loc = "visualloc: localizer";
  EXPECT_TRUE(diagnostics.saw(cam, kWarn, "camera stopped")) << "a stopped camera";
  // (each bad image's reason: on ~detections below. The camera's 1 Hz
  // status shows it only if it ticks within camera_timeout_s of the image,
  // else "camera stopped" wins: on a loaded machine the tick may come late.)
  EXPECT_TRUE(diagnostics.saw(odom, kWarn, "non-finite pose"));
  EXPECT_TRUE(diagnostics.saw(odom, kWarn, "time jumped back"));
  const auto cam_status = diagnostics.of(cam);
  ASSERT_FALSE(cam_status.empty());
  EXPECT_EQ(cam_status.back().level, 0) << "camera right did not recover: " << cam_status.back().message;
  EXPECT_EQ(cam_status.back().values.at("bad_images"), "3");
  const auto loc_status = diagnostics.of(loc);
  ASSERT_FALSE(loc_status.empty());
  EXPECT_EQ(loc_status.back().level, 0) << "not localized at the end: " << loc_status.back().message;
  EXPECT_EQ(loc_status.back().values.at("resets (time jumps)"), "1");
  for (const std::string& name : diagnostics.names()) std::printf("diagnostics seen: %s\n", name.c_str());

  std::lock_guard<std::mutex> lock(mutex);
  // rgb8 and mono16 images were detected like mono8.
  const std::vector<ros::Time> converted = saboteur.convertedStamps();
  ASSERT_GT(converted.size(), 10u);
  int converted_seen = 0, converted_with_tags = 0, bad_reported = 0;
  std::string bad_outcomes;
  for (const auto& d : right_detections) {
    if (d.outcome.rfind("bad_image", 0) == 0) {
      ++bad_reported;
      bad_outcomes += d.outcome + "; ";
    }
    if (std::find(converted.begin(), converted.end(), d.header.stamp) == converted.end()) continue;
    ++converted_seen;
    EXPECT_EQ(d.outcome.rfind("bad_image", 0), std::string::npos) << d.outcome;
    bool accepted = false;
    for (const auto& t : d.tags) accepted = accepted || t.accepted;
    converted_with_tags += accepted ? 1 : 0;
  }
  EXPECT_EQ(bad_reported, 3) << "each bad image gets a ~detections message saying why";
  for (const char* why : {"zero-size image", "truncated image", "unsupported encoding 'foo'"})
    EXPECT_NE(bad_outcomes.find(why), std::string::npos) << why << " not in " << bad_outcomes;
  EXPECT_GT(converted_seen, 5);
  EXPECT_GT(converted_with_tags, 0) << "no tag found in the rgb8 / mono16 images";

  // Recovered: accurate again after the camera came back (lap 0, t 17-29 s)
  // and after the time jump (lap 1, from 8 s on).
  auto worst = [&](int lap, double from_s, double to_s, int* n, double* at_s) {
    double w = 0.0;
    *n = 0;
    for (const Estimate& e : estimates) {
      if (e.lap != lap || e.robot_t < from_s || e.robot_t > to_s) continue;
      const std::optional<Planar> t = truth.at(e.stamp);
      if (!t) continue;
      const double err = std::hypot(e.x - t->x, e.y - t->y);
      if (err > w) {
        w = err;
        *at_s = e.robot_t;
      }
      ++*n;
    }
    return w;
  };
  int n0 = 0, n1 = 0;
  double at0 = 0.0, at1 = 0.0;
  const double w0 = worst(0, 17.0, 29.0, &n0, &at0), w1 = worst(1, 8.0, 22.0, &n1, &at1);
  std::printf("max error after the camera resumed: %.4f m at t = %.1f s (%d estimates); after the time jump: "
              "%.4f m at t = %.1f s (%d)\n", w0, at0, n0, w1, at1, n1);
  for (const Estimate& e : estimates) {  // the error over time, for the log
    const std::optional<Planar> t = truth.at(e.stamp);
    if (t && static_cast<int>(e.robot_t * 50) % 50 == 0) {
      std::printf("  lap %d t %5.1f s error %.4f m\n", e.lap, e.robot_t, std::hypot(e.x - t->x, e.y - t->y));
    }
  }
  EXPECT_GT(n0, 100);
  EXPECT_GT(n1, 100) << "not re-localized after the time jump";
  EXPECT_LE(w0, 0.05);
  EXPECT_LE(w1, 0.05);
}

}  // namespace

int main(int argc, char** argv) {
  testing::InitGoogleTest(&argc, argv);
  ros::init(argc, argv, "bad_input_test");
  ros::AsyncSpinner spinner(2);
  spinner.start();
  return RUN_ALL_TESTS();
}
