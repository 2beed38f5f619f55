// The node's parameters: read once at start-up, strictly. An unknown or
// misspelled key, a value of the wrong type or out of range is an error that
// names the key (the node then exits non-zero). config/visualloc.yaml
// documents every key and its default; the defaults here are the same.
#pragma once

#include <string>
#include <vector>

#include <ros/node_handle.h>

#include "visualloc/localizer/localizer.h"

namespace visualloc_ros {

struct NodeOptions {
  // Files.
  std::string map_file;            // map.yaml (required)
  std::string rig_file;            // rig.yaml (required)
  std::vector<std::string> cameras;  // rig camera names to use; empty: all of them
  bool use_camera_info = false;    // intrinsics from <camera>/camera_info instead of the rig
  double wait_for_files_s = 0.0;   // wait this long for map_file and rig_file to appear (0: fail at once)

  // Frames (REP-105).
  std::string map_frame = "map";
  std::string odom_frame = "odom";
  std::string base_frame;          // empty: the rig's base_frame
  bool publish_tf = true;          // map -> odom
  bool publish_camera_tf = true;   // static base -> <camera>_optical_frame from the rig

  // Odometry.
  std::string odom_source = "topic";  // "topic" (nav_msgs/Odometry on `odom`) or "tf" (odom -> base)
  double odom_tf_poll_hz = 50.0;   // odom_source tf: how often tf is polled
  double odom_wait_s = 0.1;        // an image newer than the newest odometry waits this long for it [s, wall]
  int odom_queue_size = 50;

  // Output rates.
  double tf_rate_hz = 30.0;        // map -> odom is republished at this rate...
  double transform_tolerance_s = 0.1;  // ...stamped this far in the future (as amcl)

  // Cameras.
  double camera_timeout_s = 1.0;   // a camera silent for longer is reported (WARN)
  int image_queue_size = 1;        // ROS subscriber queue per camera (the worker keeps 1 more)

  // Health.
  double max_position_sigma_m = 0.5;  // 1-sigma position uncertainty above this: WARN

  // Sightings log (service ~log_sightings).
  std::string sightings_file = "sightings.csv";  // relative: to the node's cwd (ROS_HOME)
  bool log_sightings = false;      // start logging at start-up
  double sightings_flush_s = 1.0;

  // Debug image.
  double debug_axis_fraction = 0.5;  // drawn tag axes, as a fraction of the tag size

  // Everything the core decides (visualloc/localizer/localizer.h, LocalizerOptions):
  // fusion, detector/*, guided_detection/* (enabled: localizer.detection
  // guided, else full), measurement/*, ekf/*, seed/*, and the online loop's
  // odom_timeout_s, max_image_ahead_s, time_jump_reset_s, stale_odom_*,
  // max_image_rate_hz, nominal_sigma_*, use_camera_info (online.*). Checked
  // by the core's validateLocalizerOptions, the one check.
  visualloc::LocalizerOptions localizer;
};

// Reads the private parameters of `pnh`. Throws std::runtime_error whose
// message lists every problem, one per line, each naming the full key.
NodeOptions loadNodeOptions(const ros::NodeHandle& pnh);

}  // namespace visualloc_ros
