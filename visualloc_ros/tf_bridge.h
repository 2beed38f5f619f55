// tf2 lookups that return "no value" instead of throwing: the node polls tf
// (odometry from tf, an initial pose given in another frame) and a missing or
// extrapolated transform is an ordinary event there, not an error.
#pragma once

#include <optional>
#include <string>

#include <ros/time.h>
#include <tf2_ros/buffer.h>

#include "visualloc/core/transform.h"

namespace visualloc_ros {

struct StampedTransform {
  ros::Time stamp;
  visualloc::Pose3 T_parent_child = visualloc::Pose3::Identity();
};

class TfBridge {
 public:
  explicit TfBridge(const tf2_ros::Buffer* buffer) : buffer_(buffer) {}

  // T_parent_child at `time` (ros::Time(0): the newest available), or nullopt;
  // *error (if given) receives tf's reason.
  std::optional<StampedTransform> lookup(const std::string& parent, const std::string& child,
                                         const ros::Time& time, std::string* error = nullptr) const;

 private:
  const tf2_ros::Buffer* buffer_;
};

}  // namespace visualloc_ros
