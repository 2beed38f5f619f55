// The visualloc node: wires topics, tf and services to the core's Localizer.
// It owns no algorithm: conversions are in msg_conversion / image_conversion /
// time_conversion, per-camera work in CameraChannel, health in
// node_diagnostics, parameters in node_options.
//
// Threads: the ROS callback thread (odometry, initial pose, timers, services)
// and one worker per camera (detection, then fusion). The Localizer is
// single-threaded: every call into it holds localizer_mutex_.
//
// Time: every stamp given to the core is a message's header stamp (sim time
// or wall time, whatever ROS runs on). A jump back of ROS time or of the
// odometry stamps by more than ~time_jump_reset_s (a bag loop, a simulator
// restart) resets the localizer: it starts lost again and re-initializes from
// the tags.
//
// Stale odometry (none for ~odom_timeout_s): images are no longer fused (the
// motion since is unknown; nor, once it resumes, those taken in the gap), map -> odom is withheld, and ~pose / ~odometry
// carry the last estimate stamped now with a covariance growing at
// ~stale_odom_speed_mps; all resumes with the next odometry sample.
#pragma once

#include <condition_variable>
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

#include "camera_channel.h"
#include "node_diagnostics.h"
#include "node_options.h"
#include "sightings_log.h"
#include "tf_bridge.h"
#include "visualloc/localizer.h"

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
  // Worker threads: fuse one image's detections (CameraChannel::Fuse).
  std::optional<visualloc::ImageReport> fuse(long generation, visualloc::TimeNs stamp_ns, int camera_index,
                                             const std::vector<visualloc::TagDetection>& detections,
                                             std::string* why);

  // Outputs.
  void publishMapToOdom(const ros::TimerEvent&);
  void publishStatic();
  void publishOdometry(const visualloc::Estimate& e, const geometry_msgs::Twist* twist);
  void publishPose(const visualloc::Estimate& e);
  visualloc::Cov3 publishedCovariance(const visualloc::Estimate& e) const;
  // Stale odometry (none for more than ~odom_timeout_s of ROS time): its age
  // [s], else 0. Holds localizer_mutex_.
  double odometryStaleLocked(const ros::Time& now) const;
  // The published covariance grown by ~stale_odom_* over stale_s seconds.
  visualloc::Cov3 coastingCovariance(const visualloc::Estimate& e, double stale_s) const;
  // ~pose and ~odometry while odometry is stale: the last estimate, stamped now.
  void publishCoasting(const visualloc::Estimate& e, const ros::Time& now, const visualloc::Cov3& cov);

  // Time and resets.
  void watchClock(const ros::WallTimerEvent&);
  void reset(const std::string& why);                  // takes localizer_mutex_
  void buildLocalizerLocked();                         // holds localizer_mutex_

  NodeOptions options_;
  ros::NodeHandle nh_, pnh_;
  visualloc::TagMap map_;
  visualloc::Rig rig_;                 // the cameras used (a subset of the rig file, in ~cameras order)
  std::vector<bool> have_intrinsics_;  // use_camera_info: per camera

  std::mutex localizer_mutex_;
  std::condition_variable odometry_cv_;  // notified when newer odometry arrives
  std::unique_ptr<visualloc::Localizer> localizer_;
  long generation_ = 0;                // resets so far
  visualloc::TimeNs newest_odom_ns_ = 0;
  ros::Time last_odom_arrival_;        // ROS time the newest accepted odometry arrived
  visualloc::TimeNs odom_gap_from_ns_ = 0, odom_gap_to_ns_ = 0;  // the last stall of the odometry (stamps)
  std::optional<visualloc::Estimate> estimate_;
  std::optional<visualloc::Pose3> last_tf_odom_;  // odom_source tf: for the twist
  ros::Time last_tf_odom_stamp_;
  ros::Time last_now_;                 // clock watchdog

  std::mutex tf_mutex_;
  std::optional<visualloc::Pose3> T_map_odom_;  // what the tf timer republishes
  ros::Time last_map_odom_now_;  // tf timer thread only: one map -> odom per clock value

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
  std::vector<std::unique_ptr<CameraChannel>> cameras_;  // last: their workers stop first
};

}  // namespace visualloc_ros
