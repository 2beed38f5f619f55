// visualloc_sim_node: a simulated robot. It plays a dataset folder
// (doc/formats.md) into ROS, or first simulates a scenario into a temporary folder
// with the `visualloc simulate` tool, so that the localizer runs with no
// robot and no bag:
//   <camera>/image_raw + <camera>/camera_info   each camera at its own stamps
//   odom (nav_msgs/Odometry) + tf odom -> base_link
//   ground_truth (geometry_msgs/PoseStamped, map) + tf map -> base_link_truth
//   /clock when use_sim_time is set (then ~rate may differ from 1)
// Stamps are dataset stamps shifted by a constant: with sim time so that the
// first is at >= 1 s, in wall time so that the first is "now". With ~loop the
// dataset restarts at its end: with sim time /clock jumps back (a bag loop),
// or with ~loop_continue time goes on and the odometry continues.
// Playback can wait for its audience (rostests, so that a loaded machine
// cannot make a test miss the start): with ~wait_for_start until the ~start
// service (std_srvs/Trigger) is called, and with ~wait_for_subscribers until
// each listed topic of this node ("odom", "ground_truth", "<camera>/image_raw")
// has a subscriber connected; meanwhile /clock stays at the first stamp.
// Simulating (~scenario): the run is simulated in this process (odometry,
// ground truth, the frames' stamps: a fraction of a second), map.yaml and
// rig.yaml are written into ~output_dir at once (each atomically, so a
// localizer waiting for them, ~wait_for_files_s, never reads a half-written
// one), and the images are rendered by a `visualloc simulate --images`
// child process meanwhile, frame after frame in stamp order, into
// <output_dir>.partial.<pid> (sim/simulator.h), then moved into ~output_dir
// with the rest of the dataset. A frame is played once its PNG is there: the
// demo starts within seconds instead of after the whole run is rendered
// (~60 s), and the images are `visualloc simulate`'s own (same scenario
// file, seed and duration; the same simulation run gives the same
// timeline). When the renderer falls behind, playback (and /clock) pauses
// until the frame is there. ~render_first: the old way (render everything,
// then play).
#pragma once

#include <atomic>
#include <memory>
#include <string>
#include <vector>

#include <sys/types.h>

#include <image_transport/image_transport.h>
#include <opencv2/core.hpp>
#include <nav_msgs/Odometry.h>
#include <ros/ros.h>
#include <tf2_ros/transform_broadcaster.h>

#include "sim_player.h"
#include "visualloc/io/dataset.h"

namespace visualloc_ros {

struct SimOptions {
  std::string dataset_dir;          // play this folder; empty: simulate ~scenario
  std::string scenario = "warehouse_loop";
  int seed = 0;
  std::string visualloc_cli;        // path of the `visualloc` tool; empty: found next to this node, then PATH
  std::string output_dir;           // simulate into this folder (must not exist); empty: a new one in /tmp
  bool keep_dataset = false;        // keep the simulated folder after exit
  bool render_first = false;        // render every image before playing (else play while rendering)
  std::vector<std::string> cameras; // cameras to publish; empty: all
  double rate = 1.0;                // playback speed factor (!= 1 needs use_sim_time)
  double duration_s = 0.0;          // play only the first duration_s of robot time (0: all)
  bool loop = false;
  // With loop: each lap continues in time instead of jumping back (stamps and
  // /clock go on, the odometry goes on from where the last lap ended), for a
  // route that ends where and as it starts (soak runs, test/soak.sh).
  bool loop_continue = false;
  double start_delay_s = 1.0;       // wall time before the first message (subscribers connect)
  bool wait_for_start = false;      // play only once ~start (std_srvs/Trigger) was called
  std::vector<std::string> wait_for_subscribers;  // play only once each of these topics has a subscriber
  double clock_rate_hz = 100.0;     // /clock publication rate between events
  bool exit_when_done = false;
  std::string map_frame = "map";
  std::string odom_frame = "odom";
  std::string base_frame;           // empty: the rig's base_frame
  std::string truth_frame = "base_link_truth";
  bool publish_odom_tf = true;
  std::string image_encoding = "mono8";  // mono8 | bgr8 | rgb8 | mono16
  double odom_sigma_m = 0.01;       // the covariance put into the odometry messages
  double odom_sigma_rad = 0.01;
};

class SimNode {
 public:
  // Reads the parameters, loads or simulates the dataset. Throws
  // std::runtime_error / visualloc::InputError with a clear message.
  SimNode(ros::NodeHandle nh, ros::NodeHandle pnh);
  ~SimNode();
  // Plays until done (or forever with ~loop) or shutdown.
  void run();

 private:
  std::string simulate();  // returns the dataset folder (render_first)
  // Simulates in-process into data_ and prepares the renderer (header comment).
  void simulateWhilePlaying();
  void startRenderer();  // run() starts it
  std::string prepareOutputDir();  // the folder to simulate into (made, or a new one in /tmp)
  // The image of frame `index`: read once it is rendered (waits, holding
  // /clock at clock_ns, while the renderer makes it); empty when it never
  // comes (the renderer failed: then ros::shutdown).
  cv::Mat readFrame(std::size_t index, visualloc::TimeNs clock_ns, bool* waited);
  // Reaps the renderer once it has exited; false if it failed.
  bool pollRenderer();
  void stopRenderer();
  void playOnce(visualloc::TimeNs offset_ns, double wall0_s);
  void publishEvent(const PlaybackEvent& e, visualloc::TimeNs offset_ns, const sensor_msgs::ImagePtr& image);
  // The frame's image message; waits for the renderer (header comment),
  // holding /clock at hold_clock_ns; null when it cannot be read.
  sensor_msgs::ImagePtr loadImage(const PlaybackEvent& e, visualloc::TimeNs offset_ns,
                                  visualloc::TimeNs hold_clock_ns, bool* waited);
  void publishClock(visualloc::TimeNs stamp_ns);
  bool waitUntil(double wall_s, visualloc::TimeNs from_ns, visualloc::TimeNs to_ns, visualloc::TimeNs offset_ns);
  // Subscribers missing on the ~wait_for_subscribers topics ("" when all are there).
  std::string missingSubscribers() const;
  // Blocks until ~start was called and ~wait_for_subscribers are connected
  // (publishing /clock at `clock_ns` meanwhile); false on shutdown.
  bool waitForAudience(visualloc::TimeNs clock_ns);

  SimOptions o_;
  ros::NodeHandle nh_, pnh_;
  bool sim_time_ = false;
  std::string temp_dir_;
  // The renderer child (simulateWhilePlaying): its pid (-1: none or reaped),
  // its temporary folder, its log, and whether it failed.
  std::vector<std::string> render_argv_;  // until started
  pid_t render_pid_ = -1;
  std::string render_partial_, render_log_;
  bool render_failed_ = false;
  visualloc::Dataset data_;
  std::vector<PlaybackEvent> timeline_;
  std::vector<int> camera_slot_;    // rig camera index -> publisher slot (-1: not published)
  PlaybackClock clock_;
  visualloc::Pose3 odom_lap_ = visualloc::Pose3::Identity();  // loop_continue: T_odom(lap start) of this lap
  double last_clock_wall_s_ = -1.0;

  image_transport::ImageTransport it_;
  std::vector<image_transport::CameraPublisher> camera_pubs_;
  std::vector<sensor_msgs::CameraInfo> camera_infos_;
  std::vector<std::string> camera_frames_;
  ros::Publisher odom_pub_, truth_pub_, clock_pub_;
  ros::ServiceServer start_srv_;
  std::atomic<bool> started_{false};
  tf2_ros::TransformBroadcaster tf_;
};

}  // namespace visualloc_ros
