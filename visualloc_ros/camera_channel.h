// One camera of the rig in the node: its image (and optional CameraInfo)
// subscription, a worker thread that keeps only the newest image, the
// camera's own tag detector, and what is published per image (~detections,
// ~debug_image/<camera>, sightings). The node's fusion is reached through a
// callback, so that detection (the expensive part) runs outside the
// localizer's lock and the cameras are detected in parallel.
#pragma once

#include <atomic>
#include <functional>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <vector>

#include <image_transport/image_transport.h>
#include <opencv2/core.hpp>
#include <ros/ros.h>
#include <sensor_msgs/CameraInfo.h>
#include <sensor_msgs/Image.h>

#include "latest_worker.h"
#include "node_diagnostics.h"
#include "sightings_log.h"
#include "visualloc/camera/camera_model.h"
#include "visualloc/detection/guided_detector.h"
#include "visualloc/detection/tag_detector.h"
#include "visualloc/localizer.h"
#include "visualloc/map/tag_map.h"

namespace visualloc_ros {

struct CameraChannelConfig {
  std::string name;             // the rig camera's name: topics <name>/image_raw, <name>/camera_info
  int index = 0;                // into the localizer's rig
  std::string frame_id;         // <name>_optical_frame
  visualloc::CameraModel model; // from the rig (replaced by CameraInfo when use_camera_info)
  visualloc::Pose3 T_base_camera = visualloc::Pose3::Identity();
  visualloc::DetectorOptions detector;
  visualloc::GuidedDetectionOptions guided;
  double axis_fraction = 0.5;   // debug image axes
  int queue_size = 1;
  double max_image_rate_hz = 0.0;   // images stamped closer to the previous one are dropped (0: off)
  double time_jump_reset_s = 1.0;   // a stamp this far back starts a new timeline (the node resets)
  bool use_camera_info = false;
};

class CameraChannel {
 public:
  // Fuses the detections of one image (worker thread). `generation` is the
  // node's reset count when the image arrived: the node refuses images from
  // before a reset. Returns nullopt when the node cannot fuse (no localizer yet,
  // stale generation); the reason goes to *why.
  using Fuse = std::function<std::optional<visualloc::ImageReport>(
      long generation, visualloc::TimeNs stamp_ns, int camera_index,
      const std::vector<visualloc::TagDetection>& detections, std::string* why)>;
  using Generation = std::function<long()>;
  // The pose estimate at an image stamp for the guided search, with its
  // 1-sigma uncertainty; nullopt while lost.
  using GetPrior = std::function<std::optional<visualloc::GuidedPrior>(visualloc::TimeNs stamp_ns)>;
  // Called once per CameraInfo that changes the intrinsics (ROS callback thread).
  using OnIntrinsics = std::function<void(int camera_index, const visualloc::CameraIntrinsics&)>;

  // Subscribes through `it` (<name>/image_raw) and `nh` (<name>/camera_info),
  // advertises ~debug_image/<name> through `private_it`. `map`,
  // `detections_pub` and `sightings` must outlive the channel. Throws
  // visualloc::InputError when the detector or guided-search options are invalid.
  CameraChannel(const CameraChannelConfig& config, ros::NodeHandle& nh, image_transport::ImageTransport& it,
                image_transport::ImageTransport& private_it, const visualloc::TagMap& map, ros::Publisher* detections_pub, SightingsLog* sightings,
                Fuse fuse, Generation generation, GetPrior prior, OnIntrinsics on_intrinsics,
                double camera_timeout_s);
  ~CameraChannel();

  // Stops the worker (finishes the image in progress).
  void shutdown();
  void setModel(const visualloc::CameraModel& model);
  CameraHealth& health() { return health_; }
  const std::string& name() const { return config_.name; }

 private:
  struct Item {
    sensor_msgs::ImageConstPtr image;
    long generation = 0;
  };
  void onImage(const sensor_msgs::ImageConstPtr& msg);
  void onCameraInfo(const sensor_msgs::CameraInfoConstPtr& msg);
  void process(const Item& item);
  // Detects in the whole image or in the regions where the mapped tags are
  // expected (worker thread; the core's GuidedDetector and its schedule);
  // *full_frame tells which. Valid until the next call.
  const std::vector<visualloc::TagDetection>& detect(const visualloc::ImageView& view, visualloc::TimeNs stamp_ns,
                                              const visualloc::CameraModel& model, bool* full_frame);
  void publishDebug(const sensor_msgs::Image& msg, const cv::Mat& grey, const visualloc::ImageReport& report);

  CameraChannelConfig config_;
  const visualloc::TagMap& map_;
  ros::Publisher* detections_pub_;
  SightingsLog* sightings_;
  Fuse fuse_;
  Generation generation_;
  GetPrior prior_;
  OnIntrinsics on_intrinsics_;
  CameraHealth health_;
  visualloc::GuidedDetector detector_;  // used by the worker thread only
  std::mutex model_mutex_;
  visualloc::CameraModel model_;
  std::optional<visualloc::CameraIntrinsics> last_info_;
  ros::Time last_stamp_;                      // newest image stamp submitted (ROS callback thread only)
  uint32_t last_seq_ = 0;                     // header.seq of the previous image (ROS callback thread only)
  bool have_seq_ = false;
  image_transport::Publisher debug_pub_;
  image_transport::Subscriber image_sub_;
  ros::Subscriber info_sub_;
  std::unique_ptr<LatestWorker<Item>> worker_;  // last: stopped first
};

}  // namespace visualloc_ros
