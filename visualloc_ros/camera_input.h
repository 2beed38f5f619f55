// One camera of the rig in the node, wiring only: its image (and optional
// CameraInfo) subscription, a worker thread that keeps only the newest
// image, and what is published per image (~detections,
// ~debug_image/<camera>, sightings). Which images are detected, how, and
// whether they are fused is the core's (localizer/online_localizer.h): the
// callback asks it to admit the image, the worker gives it the pixels.
#pragma once

#include <functional>
#include <memory>
#include <optional>
#include <string>

#include <image_transport/image_transport.h>
#include <opencv2/core.hpp>
#include <ros/ros.h>
#include <sensor_msgs/CameraInfo.h>
#include <sensor_msgs/Image.h>

#include "latest_worker.h"
#include "node_diagnostics.h"
#include "sightings_log.h"
#include "visualloc/localizer/online_localizer.h"

namespace visualloc_ros {

struct CameraInputConfig {
  std::string name;      // the rig camera's name: topics <name>/image_raw, <name>/camera_info
  int index = 0;         // into the core's rig
  std::string frame_id;  // <name>_optical_frame
  double axis_fraction = 0.5;  // debug image axes
  int queue_size = 1;
  bool use_camera_info = false;
  double camera_timeout_s = 1.0;
  double odom_wait_s = 0.1;    // how long the fusion may wait for odometry up to the image's stamp [s, wall]
};

class CameraInput {
 public:
  // Called after an image was fused (worker thread), for ~pose.
  using OnReport = std::function<void(const visualloc::ImageReport&)>;
  // Called when a CameraInfo changed the intrinsics (ROS callback thread).
  using OnIntrinsics = std::function<void(int camera_index, const visualloc::CameraIntrinsics&)>;

  // `core`, `detections_pub` and `sightings` must outlive the input.
  CameraInput(const CameraInputConfig& config, ros::NodeHandle& nh, image_transport::ImageTransport& it,
              image_transport::ImageTransport& private_it, visualloc::OnlineLocalizer* core,
              ros::Publisher* detections_pub, SightingsLog* sightings, OnReport on_report,
              OnIntrinsics on_intrinsics);
  ~CameraInput();

  // Stops the worker (finishes the image in progress).
  void shutdown();
  CameraHealth& health() { return health_; }

 private:
  struct Item {
    sensor_msgs::ImageConstPtr image;
    visualloc::ImageTicket ticket;
  };
  void onImage(const sensor_msgs::ImageConstPtr& msg);
  void onCameraInfo(const sensor_msgs::CameraInfoConstPtr& msg);
  void process(const Item& item);
  void publish(const sensor_msgs::Image& msg, const cv::Mat* grey, const visualloc::ImageReport& report);

  CameraInputConfig config_;
  visualloc::OnlineLocalizer* core_;
  ros::Publisher* detections_pub_;
  SightingsLog* sightings_;
  OnReport on_report_;
  OnIntrinsics on_intrinsics_;
  CameraHealth health_;
  std::optional<visualloc::CameraIntrinsics> last_info_;  // ROS callback thread only
  uint32_t last_seq_ = 0;                                 // header.seq of the previous image (callback thread)
  bool have_seq_ = false;
  image_transport::Publisher debug_pub_;
  image_transport::Subscriber image_sub_;
  ros::Subscriber info_sub_;
  std::unique_ptr<LatestWorker<Item>> worker_;  // last: stopped first
};

}  // namespace visualloc_ros
