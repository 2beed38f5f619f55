// Same data, same estimates: the node (visualloc_node, fed by the sim node)
// and `visualloc localize` run the same online loop (the core's
// OnlineLocalizer) with the same options (config/visualloc.yaml, which both
// load). On the same dataset folder, with the arrival model the node saw
// (images published at their stamps, odometry likewise; no operator's pose),
// they must detect the same tags (ids) at the same corners (within 0.01 px:
// the guided search's regions follow the prior, which depends on what was
// fused when the image arrived; measured: 2e-5 px), and the node's ~odometry
// must follow the CLI's estimates within 0.3 mm RMS, 1.5 mm worst
// (measured: 0.13 mm, 0.62 mm, the same with and without a CPU-bound loop
// on each core; README "On the robot"). That holds because the
// published estimate of an odometry sample is the filter's state at its
// stamp once output_delay_s (0.1 s in config/visualloc.yaml) has passed, with
// every image stamped up to it that arrived by then, whatever the images'
// latency and order (LocalizerOptions::output_delay_s; with the CLI alone on
// a 20 s warehouse_loop, --image-latency-ms 0, 20, 60 and a 40 ms camera
// skew agree within 0.06 mm RMS, 0.42 mm worst). The worst-case bound
// leaves room for the guided search's regions, should they differ between
// the two (a corner within 0.01 px moves a measurement by well under a
// millimetre at these ranges). Waits are on robot time (the ground
// truth's span); the wall timeout is a safety net.
// On a loaded machine the node drops images (its worker busy, its queue of
// one full) and fuses some after their estimates went out (later than
// output_delay_s): both are what it must do, and both depend on the
// machine, not on the code. So the CLI is given the images the node
// processed (a copy of the folder whose frames.csv lists only those), and
// the estimates published before an image they should hold was fused (the
// image's ~detections, sent once it is fused, arrived more than 50 ms after
// its stamp: the estimates stamped from its stamp to that arrival) are left
// out of the comparison, and counted.
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <mutex>
#include <set>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <nav_msgs/Odometry.h>
#include <ros/ros.h>

#include "ros_test_support.h"
#include "visualloc/ImageDetections.h"
#include "visualloc/core/transform.h"
#include "visualloc/io/csv_files.h"

namespace {

struct Recorded {
  std::mutex mutex;
  std::map<int64_t, visualloc::Pose2> estimates;  // by stamp [ns]
  // (stamp, camera) -> tag id -> corners
  std::map<std::pair<int64_t, std::string>, std::map<int, std::vector<double>>> detections;
  std::vector<std::pair<int64_t, int64_t>> fused_late;  // image stamp, ROS time its ~detections arrived [ns]
  long images = 0;
};

TEST(NodeVsCli, SameDetectionsAndPosesAsTheCli) {
  ros::NodeHandle nh, pnh("~");
  double play_s = 25.0, wall_timeout_s = 600.0;
  std::string dir, config;
  pnh.param("play_s", play_s, play_s);
  pnh.param("wall_timeout_s", wall_timeout_s, wall_timeout_s);
  pnh.param("dataset_dir", dir, dir);
  pnh.param("config", config, config);
  ASSERT_FALSE(dir.empty() || config.empty());

  visualloc_test::GroundTruth truth(nh);
  Recorded rec;
  ros::Subscriber odo = nh.subscribe<nav_msgs::Odometry>("visualloc/odometry", 5000, [&](const nav_msgs::OdometryConstPtr& m) {
    const auto& q = m->pose.pose.orientation;
    std::lock_guard<std::mutex> lock(rec.mutex);
    rec.estimates[static_cast<int64_t>(m->header.stamp.toNSec())] =
        visualloc::Pose2{m->pose.pose.position.x, m->pose.pose.position.y,
                         visualloc_test::yawOfQuaternion(q.x, q.y, q.z, q.w)};
  });
  ros::Subscriber det = nh.subscribe<visualloc::ImageDetections>(
      "visualloc/detections", 1000, [&](const visualloc::ImageDetectionsConstPtr& m) {
        const int64_t arrival_ns = static_cast<int64_t>(ros::Time::now().toNSec());
        const int64_t stamp_ns = static_cast<int64_t>(m->header.stamp.toNSec());
        std::lock_guard<std::mutex> lock(rec.mutex);
        ++rec.images;
        if (arrival_ns - stamp_ns > 50000000) rec.fused_late.emplace_back(stamp_ns, arrival_ns);
        auto& tags = rec.detections[{static_cast<int64_t>(m->header.stamp.toNSec()), m->camera}];
        for (const auto& t : m->tags) tags[t.id] = std::vector<double>(t.corners_px.begin(), t.corners_px.end());
      });
  ASSERT_TRUE(visualloc_test::startPlayback({&truth.subscriber(), &odo, &det}));
  // Robot time: the whole drive played, and the node's estimates up to its end.
  ASSERT_TRUE(visualloc_test::waitFor([&] { return truth.span_s() >= play_s - 0.05; }, wall_timeout_s))
      << "the simulated robot did not play " << play_s << " s of robot time";
  visualloc_test::waitFor(
      [&] {
        std::lock_guard<std::mutex> lock(rec.mutex);
        return !rec.estimates.empty() &&
               rec.estimates.rbegin()->first >= static_cast<int64_t>(truth.lastStamp().toNSec()) - 100000000;
      },
      60.0);

  // The folder as the node lived it: every file linked, but frames.csv
  // holding only the images the node processed (it reported each).
  const std::string node_dir = dir + "_as_the_node_saw_it";
  std::filesystem::remove_all(node_dir);
  std::filesystem::create_directories(node_dir);
  for (const auto& entry : std::filesystem::directory_iterator(dir)) {
    if (entry.path().filename() != "frames.csv")
      std::filesystem::create_symlink(entry.path(), node_dir / entry.path().filename());
  }
  long frames_all = 0, frames_kept = 0;
  {
    std::lock_guard<std::mutex> lock(rec.mutex);
    std::ifstream in(dir + "/frames.csv");
    std::ofstream kept(node_dir + "/frames.csv");
    std::string line;
    ASSERT_TRUE(std::getline(in, line)) << dir << "/frames.csv";
    kept << line << "\n";  // the header
    while (std::getline(in, line)) {
      const std::size_t c1 = line.find(','), c2 = line.find(',', c1 + 1);
      ASSERT_NE(c2, std::string::npos) << dir << "/frames.csv: " << line;
      ++frames_all;
      const std::pair<int64_t, std::string> key{std::stoll(line.substr(0, c1)), line.substr(c1 + 1, c2 - c1 - 1)};
      if (rec.detections.count(key) == 0) continue;
      kept << line << "\n";
      ++frames_kept;
    }
  }
  std::printf("images: %ld in the folder, %ld processed by the node (the others not played, or "
              "dropped or lost: counted in its diagnostics)\n", frames_all, frames_kept);
  ASSERT_GT(frames_kept, frames_all / 2) << "the node processed under half of the images";

  // The CLI on that folder, with the arrival model the node saw.
  const std::string out = dir + "_cli_estimates.csv", sightings = dir + "_cli_sightings.csv";
  const std::string cmd = std::string(VISUALLOC_CLI) + " localize " + node_dir + " --config " + config +
                          " --image-latency-ms 0 --camera-skew-ms 0 --no-initial-pose --out " + out +
                          " --sightings-out " + sightings + " --force > " + dir + "_cli.log 2>&1";
  ASSERT_EQ(std::system(cmd.c_str()), 0) << cmd;
  const std::vector<visualloc::StampedPose> cli = visualloc::readPosesCsv(out);
  const std::vector<visualloc::Sighting> cli_sightings = visualloc::readSightingsCsv(sightings);
  std::remove(out.c_str());
  std::remove(sightings.c_str());
  std::filesystem::remove_all(node_dir);
  ASSERT_GT(cli.size(), 500u);

  std::lock_guard<std::mutex> lock(rec.mutex);
  // Detections: every image the node reported with tags, against the CLI's.
  std::map<std::pair<int64_t, std::string>, std::map<int, std::vector<double>>> by_image;
  for (const auto& s : cli_sightings) {
    std::vector<double> c;
    for (const auto& p : s.corners_px) c.insert(c.end(), {p.x(), p.y()});
    by_image[{s.stamp_ns, s.camera}][s.tag_id] = c;
  }
  long images_with_tags = 0, same_ids = 0, tags = 0;
  double worst_px = 0.0;
  for (const auto& [key, node_tags] : rec.detections) {
    const auto it = by_image.find(key);
    const std::map<int, std::vector<double>> none;
    const auto& cli_tags = it == by_image.end() ? none : it->second;
    if (node_tags.empty() && cli_tags.empty()) continue;
    ++images_with_tags;
    std::set<int> a, b;
    for (const auto& t : node_tags) a.insert(t.first);
    for (const auto& t : cli_tags) b.insert(t.first);
    if (a != b) continue;
    ++same_ids;
    for (const auto& [id, corners] : node_tags) {
      ++tags;
      for (std::size_t k = 0; k < 8; ++k) worst_px = std::max(worst_px, std::abs(corners[k] - cli_tags.at(id)[k]));
    }
  }
  std::printf("detections: %ld images reported by the node, %ld with tags, %ld with the CLI's tag ids (%ld tags, "
              "corners within %.2g px)\n",
              rec.images, images_with_tags, same_ids, tags, worst_px);
  EXPECT_GT(images_with_tags, 100);
  EXPECT_GE(same_ids, 0.98 * images_with_tags) << "the node and the CLI detect different tags";
  EXPECT_LT(worst_px, 0.01);

  // Poses: each node estimate against the CLI's at its stamp.
  std::map<int64_t, visualloc::Pose2> by_stamp;
  for (const auto& e : cli) by_stamp[e.stamp_ns] = visualloc::toPose2(e.pose);
  double sum2 = 0.0, worst_m = 0.0;
  long matched = 0, unmatched = 0, published_before_fused = 0;
  for (const auto& [stamp, p] : rec.estimates) {
    bool before_fused = false;
    for (const auto& [image_ns, arrival_ns] : rec.fused_late) before_fused |= stamp >= image_ns && stamp <= arrival_ns;
    if (before_fused) {
      ++published_before_fused;
      continue;
    }
    const auto it = by_stamp.find(stamp);
    if (it == by_stamp.end()) {
      ++unmatched;
      continue;
    }
    const double d = std::hypot(p.x - it->second.x, p.y - it->second.y);
    sum2 += d * d;
    worst_m = std::max(worst_m, d);
    ++matched;
  }
  const double rms_m = matched > 0 ? std::sqrt(sum2 / matched) : 1e9;
  std::printf("poses: %ld node estimates at the CLI's stamps (%ld without one; %ld left out, published before an "
              "image of %zu fused over 50 ms after its stamp): RMS %.3g mm, worst %.3g mm\n",
              matched, unmatched, published_before_fused, rec.fused_late.size(), 1e3 * rms_m, 1e3 * worst_m);
  EXPECT_GT(matched, 500);
  EXPECT_LE(unmatched, 0.02 * (matched + unmatched)) << "the node estimated where the CLI did not";
  EXPECT_LT(rms_m, 0.0003);
  EXPECT_LT(worst_m, 0.0015);
}

}  // namespace

int main(int argc, char** argv) {
  testing::InitGoogleTest(&argc, argv);
  ros::init(argc, argv, "node_vs_cli_test");
  ros::AsyncSpinner spinner(2);
  spinner.start();
  return RUN_ALL_TESTS();
}
