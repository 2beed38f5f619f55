// Node faults (issue 9): visualloc_node localizes the false_positives
// scenario (spurious decodes of unmapped ids; tag 3 hangs 1 m from where the
// map puts it) while both cameras and the odometry reach it through this
// test, which, in robot time t (from the first ground truth sample; the
// first mapped tags come into view at 4 s, the moved tag 3 from 7 to 9 s):
//   10 - 16 s  floods the left camera at 10x its rate: every image is sent
//              again 9 times over the frame interval, stamped 1..9 ms later
//              (a driver re-sending its frames);
//   17 - 23 s  sends the right camera's images in swapped pairs (the older
//              one 10 ms after the newer one) and every 10th odometry message
//              after the next one: both out of order by one sample;
//   25 - 30 s  relays no odometry (the odometry stops), then resumes.
// Asserted, against the simulator's ground truth and the node's outputs:
//  - the moved tag is flagged in the diagnostics (and no other tag), its
//    sightings are rejected and the pose stays within 5 cm;
//  - every estimate is within 3 sigma (+ 5 cm) of the truth: no silent jump;
//  - the flood: every copy is dropped as too soon or counted as lost in
//    transport (the node's queue of 1 image drops the oldest when its
//    callback lags: how many depends on the machine's load, that they are
//    all accounted for does not), none is processed, no original is
//    dropped, the node's resident memory does not grow, the pose stays
//    within 5 cm;
//  - out of order: late images counted (and used), late odometry rejected
//    and counted, no reset, the pose stays within 5 cm;
//  - odometry stopped: diagnostics ERROR naming odometry, map -> odom
//    withheld, ~odometry goes on stamped now with a growing covariance;
//    afterwards map -> odom resumes and the pose is within 5 cm again.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <mutex>
#include <optional>
#include <regex>
#include <thread>
#include <vector>

#include <boost/make_shared.hpp>
#include <gtest/gtest.h>
#include <nav_msgs/Odometry.h>
#include <ros/callback_queue.h>
#include <ros/ros.h>
#include <sensor_msgs/Image.h>
#include <visualloc/ImageDetections.h>

#include "ros_test_support.h"

namespace {

using visualloc_test::Planar;
constexpr int kWarn = 1, kError = 2;

// Robot-time windows of the faults [s].
constexpr double kTagFrom = 6.0;  // tag 3 is in view from 7 to 9 s
constexpr double kFloodFrom = 10.0, kFloodTo = 16.0;
constexpr double kDisorderFrom = 17.0, kDisorderTo = 23.0;
constexpr double kStallFrom = 25.0, kStallTo = 30.0;

class Saboteur {
 public:
  // The left camera runs on its own queue and thread: its flood sleeps
  // between copies without delaying the other relays. Its subscriber queue
  // (30 images, 2 s) absorbs a relay slowed by a loaded machine: every frame
  // of the flood window is flooded, whatever the load.
  Saboteur(ros::NodeHandle& nh, ros::NodeHandle& left_nh)
      : left_pub_(nh.advertise<sensor_msgs::Image>("relay/left/image_raw", 20)),
        right_pub_(nh.advertise<sensor_msgs::Image>("relay/right/image_raw", 5)),
        odom_pub_(nh.advertise<nav_msgs::Odometry>("relay/odom", 50)),
        left_sub_(left_nh.subscribe("left/image_raw", 30, &Saboteur::onLeft, this)),
        right_sub_(nh.subscribe("right/image_raw", 5, &Saboteur::onRight, this)),
        odom_sub_(nh.subscribe("odom", 100, &Saboteur::onOdom, this)),
        truth_sub_(nh.subscribe("ground_truth", 100, &Saboteur::onTruth, this)) {}

  // Robot time of the newest ground truth [s] (0 before the first).
  double robotTime() const {
    std::lock_guard<std::mutex> lock(mutex_);
    return last_.isZero() ? 0.0 : (last_ - first_).toSec();
  }
  double robotTimeOf(const ros::Time& stamp) const {
    std::lock_guard<std::mutex> lock(mutex_);
    return first_.isZero() ? -1.0 : (stamp - first_).toSec();
  }
  struct Counts {
    long flood_copies = 0, flood_frames = 0, swapped_images = 0, late_odometry = 0, left_sent = 0;
    ros::Time stall_begin, stall_end;  // ROS time the relaying of odometry stopped / resumed
  };
  Counts counts() const {
    std::lock_guard<std::mutex> lock(mutex_);
    return counts_;
  }
  // Left images published before ROS time `t` (the node cannot have counted
  // more by then).
  long leftSentBefore(const ros::Time& t) const {
    std::lock_guard<std::mutex> lock(mutex_);
    return std::lower_bound(left_sent_at_.begin(), left_sent_at_.end(), t) - left_sent_at_.begin();
  }

 private:
  void onTruth(const geometry_msgs::PoseStamped& m) {
    std::lock_guard<std::mutex> lock(mutex_);
    if (first_.isZero()) first_ = m.header.stamp;
    last_ = m.header.stamp;
  }
  double tOf(const ros::Time& stamp) const { return first_.isZero() ? -1.0 : (stamp - first_).toSec(); }

  void onLeft(const sensor_msgs::ImageConstPtr& msg) {
    double t;
    {
      std::lock_guard<std::mutex> lock(mutex_);
      t = tOf(msg->header.stamp);
    }
    sendLeft(msg);
    if (t < kFloodFrom || t >= kFloodTo) return;
    for (int k = 1; k <= 9; ++k) {  // counted with left_sent below
      std::this_thread::sleep_for(std::chrono::milliseconds(6));  // 10 x 15 Hz, spread over the frame
      auto copy = boost::make_shared<sensor_msgs::Image>(*msg);
      copy->header.stamp += ros::Duration(0.001 * k);
      sendLeft(copy);
    }
    std::lock_guard<std::mutex> lock(mutex_);
    counts_.flood_copies += 9;
    ++counts_.flood_frames;
  }
  // Publishes a left image, noting when (left_sent, left_sent_at_).
  void sendLeft(const sensor_msgs::ImageConstPtr& msg) {
    std::lock_guard<std::mutex> lock(mutex_);  // also keeps left_sent_at_ in publishing order
    left_pub_.publish(msg);
    ++counts_.left_sent;
    left_sent_at_.push_back(ros::Time::now());
  }

  void onRight(const sensor_msgs::ImageConstPtr& msg) {
    sensor_msgs::ImageConstPtr older;
    {
      std::lock_guard<std::mutex> lock(mutex_);
      const double t = tOf(msg->header.stamp);
      if (t >= kDisorderFrom && t < kDisorderTo && !held_image_) {
        held_image_ = msg;  // sent after the next one
        return;
      }
      older = held_image_;
      held_image_.reset();
      if (older) ++counts_.swapped_images;
    }
    right_pub_.publish(msg);
    if (older) {
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
      right_pub_.publish(older);
    }
  }

  void onOdom(const nav_msgs::OdometryConstPtr& msg) {
    std::lock_guard<std::mutex> lock(mutex_);
    const double t = tOf(msg->header.stamp);
    if (t >= kStallFrom && t < kStallTo) {
      if (counts_.stall_begin.isZero()) counts_.stall_begin = ros::Time::now();
      return;
    }
    if (!counts_.stall_begin.isZero() && counts_.stall_end.isZero()) counts_.stall_end = ros::Time::now();
    if (t >= kDisorderFrom && t < kDisorderTo && ++odom_count_ % 10 == 0 && !held_odom_) {
      held_odom_ = msg;
      return;
    }
    odom_pub_.publish(msg);
    if (held_odom_) {
      odom_pub_.publish(held_odom_);
      held_odom_.reset();
      ++counts_.late_odometry;
    }
  }

  mutable std::mutex mutex_;
  ros::Time first_, last_;
  long odom_count_ = 0;
  std::vector<ros::Time> left_sent_at_;  // ROS time of each left image published
 public:
  std::vector<const ros::Subscriber*> subscribers() const { return {&left_sub_, &right_sub_, &odom_sub_, &truth_sub_}; }
 private:
  sensor_msgs::ImageConstPtr held_image_;
  nav_msgs::OdometryConstPtr held_odom_;
  Counts counts_;
  ros::Publisher left_pub_, right_pub_, odom_pub_;
  ros::Subscriber left_sub_, right_sub_, odom_sub_, truth_sub_;
};

struct Estimate {
  ros::Time stamp, arrival;  // header stamp, ROS time of arrival
  double x = 0, y = 0, sigma_m = 0;
};

long valueOf(const visualloc_test::DiagnosticsRecorder::Entry& e, const std::string& key) {
  const auto it = e.values.find(key);
  return it == e.values.end() ? -1 : std::stol(it->second);
}

TEST(NodeFaults, FloodDisorderStalledOdometryAndAMovedTag) {
  ros::NodeHandle nh, pnh("~");
  double play_s = 38.0;
  pnh.param("play_s", play_s, play_s);
  ros::NodeHandle left_nh;
  ros::CallbackQueue left_queue;
  left_nh.setCallbackQueue(&left_queue);
  ros::AsyncSpinner left_spinner(1, &left_queue);

  visualloc_test::GroundTruth truth(nh);
  visualloc_test::DiagnosticsRecorder diagnostics(nh);
  visualloc_test::TfRecorder tf(nh, "map", "odom");
  Saboteur saboteur(nh, left_nh);
  left_spinner.start();
  std::mutex mutex;
  std::vector<Estimate> estimates;
  long tag3_seen = 0, tag3_accepted = 0;
  ros::Subscriber est = nh.subscribe<nav_msgs::Odometry>("visualloc/odometry", 1000, [&](const nav_msgs::OdometryConstPtr& m) {
    std::lock_guard<std::mutex> lock(mutex);
    const auto& c = m->pose.covariance;
    estimates.push_back({m->header.stamp, ros::Time::now(), m->pose.pose.position.x, m->pose.pose.position.y,
                         std::sqrt(c[0] + c[7])});
  });
  ros::Subscriber det = nh.subscribe<visualloc::ImageDetections>(
      "visualloc/detections", 100, [&](const visualloc::ImageDetectionsConstPtr& m) {
        std::lock_guard<std::mutex> lock(mutex);
        for (const auto& t : m->tags) {
          if (t.id != 3) continue;
          ++tag3_seen;
          tag3_accepted += t.accepted ? 1 : 0;
        }
      });

  // The node's memory during the flood, sampled each wall second.
  int pid = -1;
  std::vector<long> flood_rss_kb;
  // Playback starts once this test listens (the sim's ~wait_for_start); the
  // deadline is in robot time, the wall time only a safety net.
  std::vector<const ros::Subscriber*> subs = saboteur.subscribers();
  subs.insert(subs.end(), {&truth.subscriber(), &tf.subscriber(), &diagnostics.subscriber(), &est, &det});
  ASSERT_TRUE(visualloc_test::startPlayback(subs));
  const ros::WallTime deadline = ros::WallTime::now() + ros::WallDuration(400.0);
  while (ros::ok() && saboteur.robotTime() < play_s - 1.0 && ros::WallTime::now() < deadline) {
    ros::WallDuration(1.0).sleep();
    if (pid < 0) pid = visualloc_test::nodePid("/visualloc");
    const double t = saboteur.robotTime();
    if (pid > 0 && t >= kFloodFrom && t < kFloodTo + 1.0) flood_rss_kb.push_back(visualloc_test::residentKb(pid));
  }
  ASSERT_GE(saboteur.robotTime(), play_s - 1.0) << "the simulated robot did not play far enough";
  // The node survived: map -> odom still published (the sim plays on for 1 s).
  // In robot time (the sim's /clock): a loaded machine may delay it, not fail it.
  const auto arrivals = tf.arrivals();
  ASSERT_FALSE(arrivals.empty());
  EXPECT_LT((ros::Time::now() - arrivals.back()).toSec(), 1.0) << "map -> odom stopped: did the node die?";
  ros::WallDuration(1.5).sleep();  // the last diagnostics
  const Saboteur::Counts counts = saboteur.counts();
  const std::string left = "visualloc: camera left", right = "visualloc: camera right";
  const std::string odom = "visualloc: odometry", loc = "visualloc: localizer";
  for (const std::string& name : diagnostics.names()) std::printf("diagnostics seen: %s\n", name.c_str());
  const auto left_status = diagnostics.of(left), right_status = diagnostics.of(right);
  const auto odom_status = diagnostics.of(odom), loc_status = diagnostics.of(loc);
  ASSERT_FALSE(left_status.empty() || right_status.empty() || odom_status.empty() || loc_status.empty());

  std::lock_guard<std::mutex> lock(mutex);
  auto errorOf = [&](const Estimate& e) -> std::optional<double> {
    const std::optional<Planar> p = truth.at(e.stamp);
    if (!p) return std::nullopt;
    return std::hypot(e.x - p->x, e.y - p->y);
  };
  // Honest: every estimate within 3 sigma (+ 5 cm) of the truth, also the
  // uncertain ones published while the odometry was stopped.
  int n_all = 0, n_inconsistent = 0;
  for (const Estimate& e : estimates) {
    const std::optional<double> err = errorOf(e);
    if (!err) continue;
    ++n_all;
    if (*err > 3.0 * e.sigma_m + 0.05) {
      if (++n_inconsistent <= 5) {
        ADD_FAILURE() << "estimate at t = " << saboteur.robotTimeOf(e.stamp) << " s is " << *err
                      << " m from the truth, its sigma is " << e.sigma_m << " m";
      }
    }
  }
  std::printf("%d estimates compared with the truth, %d beyond 3 sigma + 5 cm\n", n_all, n_inconsistent);
  EXPECT_GT(n_all, 1000);
  // The worst error of the estimates stamped in [from_s, to_s) of robot time
  // that claim to be precise (sigma under ~max_position_sigma_m, 0.5 m).
  auto worst = [&](double from_s, double to_s, int* n) {
    double w = 0.0;
    *n = 0;
    for (const Estimate& e : estimates) {
      const double t = saboteur.robotTimeOf(e.stamp);
      const std::optional<double> err = errorOf(e);
      if (t < from_s || t >= to_s || !err || e.sigma_m > 0.5) continue;
      w = std::max(w, *err);
      ++*n;
    }
    return w;
  };

  // --- the moved tag: flagged (only it), not followed.
  EXPECT_TRUE(diagnostics.saw(loc, kWarn, "tags disagreeing with the map: tag36h11:3("))
      << "the moved tag 3 was not flagged; last: " << loc_status.back().message;
  const std::regex only_tag3(R"(^(tag36h11:3\(\d+\) ?)*$)");
  for (const auto& e : loc_status) {
    const auto it = e.values.find("suspicious_tags");
    if (it != e.values.end()) EXPECT_TRUE(std::regex_match(it->second, only_tag3)) << it->second;
  }
  std::printf("tag 3 (moved): seen %ld times, accepted %ld\n", tag3_seen, tag3_accepted);
  EXPECT_GE(tag3_seen, 3) << "the moved tag was (almost) never detected";
  EXPECT_LT(tag3_accepted, 0.2 * tag3_seen) << "the moved tag is being used";
  int n_tag = 0;
  const double w_tag = worst(kTagFrom, kFloodFrom, &n_tag);
  std::printf("while the moved tag is in view (t %.0f-%.0f s): max error %.4f m (%d estimates)\n", kTagFrom,
              kFloodFrom, w_tag, n_tag);
  EXPECT_GT(n_tag, 150);
  EXPECT_LE(w_tag, 0.05);

  // --- the flood: dropped and counted, memory flat, pose good.
  const long rate_dropped = valueOf(left_status.back(), "images_dropped_rate (repeated stamp or over max_image_rate_hz)");
  // (the left camera's only rate drops are the flood's)
  const long left_received = valueOf(left_status.back(), "images_received");
  const long left_processed = valueOf(left_status.back(), "images_processed");
  const long right_processed = valueOf(right_status.back(), "images_processed");
  std::printf("flood: %ld frames sent 9 more times (%ld copies); left camera: received %ld, dropped by rate %ld, "
              "dropped busy %ld, processed %ld (right: %ld)\n", counts.flood_frames, counts.flood_copies,
              left_received, rate_dropped, valueOf(left_status.back(), "images_dropped (worker busy)"), left_processed,
              right_processed);
  EXPECT_GT(counts.flood_frames, 60) << "15 Hz over 6 s: 90 frames";
  const std::string kLost = "images_lost (subscriber queue full, header.seq gaps)";
  const std::string kRate = "images_dropped_rate (repeated stamp or over max_image_rate_hz)";
  const long left_lost = valueOf(left_status.back(), kLost);
  std::printf("flood: %ld left images sent, the node received %ld and counted %ld lost before its callback\n",
              counts.left_sent, left_received, left_lost);
  // The flood, between the left camera's last status before it and the
  // first one 3 s of robot time after it (its last copies long sent): each
  // copy either reached the callback and was dropped as too soon (1-9 ms
  // after an admitted image of its frame), or was lost in transport and
  // counted as such. How the copies split between the two depends on the
  // machine's load; their sum does not.
  const visualloc_test::DiagnosticsRecorder::Entry *before_flood = nullptr, *after_flood = nullptr;
  for (const auto& e : left_status) {
    const double t = saboteur.robotTimeOf(e.time);
    if (t < kFloodFrom) before_flood = &e;
    if (t >= kFloodTo + 3.0 && !after_flood) after_flood = &e;
  }
  ASSERT_TRUE(before_flood && after_flood) << "no left camera status before or after the flood";
  const long flood_rate = valueOf(*after_flood, kRate) - valueOf(*before_flood, kRate);
  const long flood_lost = valueOf(*after_flood, kLost) - valueOf(*before_flood, kLost);
  std::printf("flood: %ld copies sent; the node dropped %ld as too soon and counted %ld lost in transport\n",
              counts.flood_copies, flood_rate, flood_lost);
  EXPECT_GE(flood_rate + flood_lost, counts.flood_copies) << "copies of the flood neither dropped nor counted lost";
  EXPECT_LE(flood_rate, counts.flood_copies) << "originals (66 ms apart) dropped as too soon";
  // Every image sent is accounted for (received or counted lost) by the
  // last status: not more than was sent before it reached this test, not
  // less than was sent 2 s of ROS time before (those in flight, and a loss
  // is only seen at the next image's header.seq).
  const ros::Time last_left_status = left_status.back().time;
  const long sent_by_status = saboteur.leftSentBefore(last_left_status);
  const long sent_2s_before = saboteur.leftSentBefore(last_left_status - ros::Duration(2.0));
  std::printf("left images accounted for by the last status: %ld; sent before it %ld, 2 s before it %ld\n",
              left_received + left_lost, sent_by_status, sent_2s_before);
  EXPECT_LE(left_received + left_lost, sent_by_status);
  EXPECT_GE(left_received + left_lost, sent_2s_before) << "images lost and not counted";
  EXPECT_LT(left_processed, 1.2 * right_processed + 20) << "the flood's copies were processed";
  ASSERT_GE(flood_rss_kb.size(), 4u) << "the node's memory was not sampled (pid " << pid << ")";
  const long rss_growth_kb = *std::max_element(flood_rss_kb.begin(), flood_rss_kb.end()) - flood_rss_kb.front();
  std::printf("node RSS during the flood: %ld kB at its start, %ld kB at its end, grew by at most %ld kB (%zu samples)\n",
              flood_rss_kb.front(), flood_rss_kb.back(), rss_growth_kb, flood_rss_kb.size());
  // Queued, the flood would add ~45 MB per second (150 images of 300 kB).
  EXPECT_LT(rss_growth_kb, 20 * 1024) << "the node's memory grew during the flood";
  int n_flood = 0;
  const double w_flood = worst(kFloodFrom, kFloodTo, &n_flood);
  std::printf("during the flood: max error %.4f m (%d estimates)\n", w_flood, n_flood);
  EXPECT_GT(n_flood, 200);
  EXPECT_LE(w_flood, 0.05);

  // --- out of order: counted, late odometry rejected, no reset, pose good.
  const long out_of_order = valueOf(right_status.back(), "images_out_of_order (used)");
  const long odom_rejected = valueOf(odom_status.back(), "rejected (non-finite, out of order)");
  std::printf("out of order: %ld right images sent after a newer one (node counted %ld), %ld odometry messages "
              "(node rejected %ld)\n", counts.swapped_images, out_of_order, counts.late_odometry, odom_rejected);
  EXPECT_GT(counts.swapped_images, 30);
  EXPECT_GE(out_of_order, 0.9 * counts.swapped_images);
  EXPECT_GT(counts.late_odometry, 20);
  EXPECT_EQ(odom_rejected, counts.late_odometry);
  EXPECT_EQ(loc_status.back().values.at("resets (time jumps)"), "0") << "out-of-order stamps reset the localizer";
  int n_disorder = 0;
  const double w_disorder = worst(kDisorderFrom, kDisorderTo, &n_disorder);
  std::printf("during the disorder: max error %.4f m (%d estimates)\n", w_disorder, n_disorder);
  EXPECT_GT(n_disorder, 200);
  EXPECT_LE(w_disorder, 0.05);

  // --- odometry stopped: said, map -> odom withheld, covariance growing.
  ASSERT_FALSE(counts.stall_begin.isZero() || counts.stall_end.isZero());
  const ros::Time withheld_from = counts.stall_begin + ros::Duration(1.0);  // odom_timeout_s 0.5 s + margin
  EXPECT_TRUE(diagnostics.saw(odom, kError, "stale odometry"));
  EXPECT_TRUE(diagnostics.saw(loc, kError, "odometry stale"));
  int tf_during = 0;
  ros::Time tf_resumed;
  for (const ros::Time& a : tf.arrivals()) {
    if (a > withheld_from && a < counts.stall_end) ++tf_during;
    if (a > counts.stall_end && tf_resumed.isZero()) tf_resumed = a;
  }
  EXPECT_EQ(tf_during, 0) << "map -> odom published as if all were well without odometry";
  ASSERT_FALSE(tf_resumed.isZero()) << "map -> odom did not resume";
  EXPECT_LT((tf_resumed - counts.stall_end).toSec(), 1.0);
  std::vector<const Estimate*> coasting;
  for (const Estimate& e : estimates) {
    if (e.arrival > withheld_from && e.arrival < counts.stall_end) coasting.push_back(&e);
  }
  ASSERT_GT(coasting.size(), 20u) << "no ~odometry while the odometry was stopped";
  for (std::size_t i = 1; i < coasting.size(); ++i) {
    EXPECT_GE(coasting[i]->sigma_m, coasting[i - 1]->sigma_m - 1e-9) << "the covariance must grow";
    EXPECT_LT(std::abs((coasting[i]->stamp - coasting[i]->arrival).toSec()), 0.5) << "stamped now";
  }
  const double stall_s = (counts.stall_end - withheld_from).toSec();
  std::printf("odometry stopped %.1f s (ROS time): %zu coasting estimates, position sigma %.2f m -> %.2f m\n",
              (counts.stall_end - counts.stall_begin).toSec(), coasting.size(), coasting.front()->sigma_m,
              coasting.back()->sigma_m);
  EXPECT_GT(coasting.back()->sigma_m, 0.8 * 1.5 * stall_s) << "grows at stale_odom_speed_mps (1.5 m/s)";
  EXPECT_GE(valueOf(left_status.back(), "images_not_fused") + valueOf(right_status.back(), "images_not_fused"), 50)
      << "images during the stall should not be fused";
  int n_after = 0;
  const double w_after = worst(kStallTo + 3.0, play_s, &n_after);
  int n_resume = 0;
  const double w_resume = worst(kStallTo, kStallTo + 3.0, &n_resume);
  std::printf("after the odometry resumed: max error %.4f m in the first 3 s (%d estimates with sigma < 0.5 m), "
              "%.4f m after (%d)\n", w_resume, n_resume, w_after, n_after);
  EXPECT_GT(n_after, 150);
  EXPECT_LE(w_after, 0.05);

  // --- the end: healthy but for the moved tag.
  EXPECT_EQ(odom_status.back().level, 0) << odom_status.back().message;
  EXPECT_EQ(left_status.back().level, 0) << left_status.back().message;
  EXPECT_EQ(right_status.back().level, 0) << right_status.back().message;
  EXPECT_LE(loc_status.back().level, kWarn) << loc_status.back().message;
  EXPECT_EQ(loc_status.back().message.find("stale"), std::string::npos) << loc_status.back().message;
}

}  // namespace

int main(int argc, char** argv) {
  testing::InitGoogleTest(&argc, argv);
  ros::init(argc, argv, "node_faults_test");
  ros::AsyncSpinner spinner(3);
  spinner.start();
  return RUN_ALL_TESTS();
}
