// visualloc_node: runs the localizer node until shutdown. Exits 1, with the
// reason on the console, when the parameters or the map / rig files are bad.
#include <cstdio>
#include <exception>
#include <memory>

#include <ros/ros.h>

#include "node.h"

int main(int argc, char** argv) {
  std::setvbuf(stdout, nullptr, _IOLBF, 0);  // log lines appear at once under roslaunch
  ros::init(argc, argv, "visualloc");
  ros::NodeHandle nh, pnh("~");
  std::unique_ptr<visualloc_ros::Node> node;
  try {
    node = std::make_unique<visualloc_ros::Node>(nh, pnh);
  } catch (const std::exception& e) {
    ROS_FATAL("visualloc: cannot start: %s", e.what());
    ros::shutdown();
    return 1;
  }
  ros::spin();
  node.reset();
  return 0;
}
