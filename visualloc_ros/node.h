// The visualloc node: wires topics, tf, services and diagnostics to the
// core's online loop (visualloc/localizer/online_localizer.h), which owns
// every rule between messages and estimates (detection and its schedule,
// odometry gaps and staleness, time jumps and resets, faults). Conversions
// are in msg_conversion / image_conversion / time_conversion, each camera's
// subscription and worker in CameraInput, health in node_diagnostics,
// parameters in node_options.
//
// Threads: the ROS callback thread (odometry, initial pose, timers, services)
// and one worker per camera (CameraInput); the core is thread-safe.
//
// Time: every stamp given to the core is a message's header stamp, and the
// core's clock is ROS time (sim time or wall time, whatever ROS runs on).
// When the core resets (time jump back), the node clears its tf buffer and
// starts a new sightings file.
//
// Stale odometry (the core's OnlineEstimate::stale): map -> odom is
// withheld, and ~pose / ~odometry carry the core's coasting estimate stamped now.
#pragma once

#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <vector>

#include <diagnostic_updater/diagnostic_updater.h>
#include <geometry_msgs/PoseWithCovarianceStamped.h>
#include <image_transport/image_transport.h>
#include <nav_msgs/Odometry.h>
#include <ros/ros.h>
#include <std_srvs/SetBool.h>
#include <tf2_ros/buffer.h>
#include <tf2_ros/static_transform_broadcaster.h>
#include <tf2_ros/transform_broadcaster.h>
#include <tf2_ros/transform_listener.h>

#include "camera_input.h"
#include "node_diagnostics.h"
#include "node_options.h"
#include "sightings_log.h"
#include "tf_bridge.h"
#include "visualloc/localizer/online_localizer.h"

namespace visualloc_ros {

class Node {
 public:
  // Loads the parameters and files; throws std::runtime_error (bad
  // parameters) or visualloc::InputError (bad map / rig) with a message that
  // names the problem. The caller exits non-zero.
  Node(ros::NodeHandle nh, ros::NodeHandle pnh);
  ~Node();

 private:
  // Inputs.
  void onOdometry(const nav_msgs::OdometryConstPtr& msg);
  void pollOdometryTf(const ros::TimerEvent&);
  void addOdometry(const ros::Time& stamp, const visualloc::Pose3& T_odom_base,
                   const geometry_msgs::Twist* twist);
  void onInitialPose(const geometry_msgs::PoseWithCovarianceStampedConstPtr& msg);
  bool onLogSightings(std_srvs::SetBool::Request& req, std_srvs::SetBool::Response& res);
  void onIntrinsics(int camera_index, const visualloc::CameraIntrinsics& k);

  // Outputs.
  void publishMapToOdom(const ros::TimerEvent&);
  void publishStatic();
  void publishRig();
  void publishOdometry(const visualloc::OnlineEstimate& e, const ros::Time& stamp,
                       const geometry_msgs::Twist* twist);
  void publishPose(const visualloc::OnlineEstimate& e, const ros::Time& stamp);
  std::optional<visualloc::OnlineEstimate> estimateNow(const ros::Time& now);

  // Time and resets.
  void watchClock(const ros::WallTimerEvent&);
  void afterReset(const std::string& why);  // what the node keeps: tf buffer, sightings file

  NodeOptions options_;
  ros::NodeHandle nh_, pnh_;
  std::unique_ptr<visualloc::OnlineLocalizer> core_;
  std::vector<bool> have_intrinsics_;  // use_camera_info: for the log

  std::mutex tf_mutex_;  // the odom_source tf state and the tf timer's
  std::optional<visualloc::Pose3> last_tf_odom_;  // odom_source tf: for the twist
  ros::Time last_tf_odom_stamp_;
  ros::Time last_map_odom_now_;  // one map -> odom per clock value
  std::string last_fault_;       // logged once per fault

  SightingsLog sightings_;
  OdometryHealth odom_health_;
  diagnostic_updater::Updater updater_;

  tf2_ros::TransformBroadcaster tf_broadcaster_;
  tf2_ros::StaticTransformBroadcaster static_broadcaster_;
  std::unique_ptr<tf2_ros::Buffer> tf_buffer_;
  std::unique_ptr<tf2_ros::TransformListener> tf_listener_;
  std::unique_ptr<TfBridge> tf_bridge_;

  ros::Publisher odometry_pub_, pose_pub_, detections_pub_, tag_map_pub_, rig_pub_;
  ros::Subscriber odom_sub_, initial_pose_sub_;
  ros::ServiceServer log_service_;
  ros::Timer tf_timer_, odom_poll_timer_, diagnostics_timer_, flush_timer_;
  ros::WallTimer clock_timer_;
  image_transport::ImageTransport it_, private_it_;
  std::vector<std::unique_ptr<CameraInput>> cameras_;  // last: their workers stop first
};

}  // namespace visualloc_ros
