// visualloc_sim_node: plays a dataset (or a simulated scenario) into ROS.
// Exits 1 with the reason when the parameters or the dataset are bad.
#include <cstdio>
#include <exception>
#include <memory>

#include <ros/ros.h>

#include "sim_node.h"

int main(int argc, char** argv) {
  std::setvbuf(stdout, nullptr, _IOLBF, 0);  // log lines appear at once under roslaunch
  ros::init(argc, argv, "visualloc_sim");
  ros::NodeHandle nh, pnh("~");
  std::unique_ptr<visualloc_ros::SimNode> node;
  try {
    node = std::make_unique<visualloc_ros::SimNode>(nh, pnh);
  } catch (const std::exception& e) {
    ROS_FATAL("visualloc_sim: cannot start: %s", e.what());
    ros::shutdown();
    return 1;
  }
  ros::AsyncSpinner spinner(1);  // nothing subscribes; keeps the connection callbacks served
  spinner.start();
  node->run();
  node.reset();
  return 0;
}
