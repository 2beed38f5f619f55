#include "tf_bridge.h"

#include <tf2/exceptions.h>

#include "msg_conversion.h"

namespace visualloc_ros {

std::optional<StampedTransform> TfBridge::lookup(const std::string& parent, const std::string& child,
                                                 const ros::Time& time, std::string* error) const {
  try {
    const geometry_msgs::TransformStamped t = buffer_->lookupTransform(parent, child, time);
    StampedTransform out;
    out.stamp = t.header.stamp;
    if (!fromRosTransform(t.transform, &out.T_parent_child)) {
      if (error) *error = "non-finite transform " + parent + " -> " + child;
      return std::nullopt;
    }
    return out;
  } catch (const tf2::TransformException& e) {
    if (error) *error = e.what();
    return std::nullopt;
  }
}

}  // namespace visualloc_ros
