// What the node does while its odometry is stale (none for ~odom_timeout_s):
// how stale, the covariance it then publishes (grown as if the robot kept
// moving at up to ~stale_odom_speed_mps / ~stale_odom_yaw_rate_rad_s), and
// the ~pose / ~odometry messages stamped now that carry it. publishMapToOdom
// (node.cc) withholds map -> odom meanwhile.
#include "node.h"

#include "msg_conversion.h"

namespace visualloc_ros {

double Node::odometryStaleLocked(const ros::Time& now) const {
  if (last_odom_arrival_.isZero() || now < last_odom_arrival_) return 0.0;
  const double age = (now - last_odom_arrival_).toSec();
  return age > options_.odom_timeout_s ? age : 0.0;
}

visualloc::Cov3 Node::coastingCovariance(const visualloc::Estimate& e, double stale_s) const {
  visualloc::Cov3 c = publishedCovariance(e);
  const double dm = options_.stale_odom_speed_mps * stale_s, dr = options_.stale_odom_yaw_rate_rad_s * stale_s;
  c(0, 0) += dm * dm;
  c(1, 1) += dm * dm;
  c(2, 2) += dr * dr;
  return c;
}

void Node::publishCoasting(const visualloc::Estimate& e, const ros::Time& now, const visualloc::Cov3& cov) {
  const boost::array<double, 36> ros_cov = toRosCovariance(cov);
  if (odometry_pub_.getNumSubscribers() > 0) {
    nav_msgs::Odometry msg;
    msg.header.stamp = now;
    msg.header.frame_id = options_.map_frame;
    msg.child_frame_id = options_.base_frame;
    msg.pose.pose = toRosPose(e.T_map_base);
    msg.pose.covariance = ros_cov;
    // The velocity is unknown: zero, with the variance of the assumed top speeds.
    const double v2 = options_.stale_odom_speed_mps * options_.stale_odom_speed_mps;
    msg.twist.covariance[0] = msg.twist.covariance[7] = v2;
    msg.twist.covariance[35] = options_.stale_odom_yaw_rate_rad_s * options_.stale_odom_yaw_rate_rad_s;
    odometry_pub_.publish(msg);
  }
  geometry_msgs::PoseWithCovarianceStamped pose;
  pose.header.stamp = now;
  pose.header.frame_id = options_.map_frame;
  pose.pose.pose = toRosPose(e.T_map_base);
  pose.pose.covariance = ros_cov;
  pose_pub_.publish(pose);
}

}  // namespace visualloc_ros
