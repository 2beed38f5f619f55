#include "camera_channel.h"

#include <chrono>
#include <ctime>

#include <cv_bridge/cv_bridge.h>

#include "debug_image.h"
#include "image_conversion.h"
#include "msg_conversion.h"
#include "time_conversion.h"
#include "visualloc/core/error.h"

namespace visualloc_ros {

CameraChannel::CameraChannel(const CameraChannelConfig& config, ros::NodeHandle& nh,
                             image_transport::ImageTransport& it, image_transport::ImageTransport& private_it,
                             const visualloc::TagMap& map, ros::Publisher* detections_pub,
                             SightingsLog* sightings, Fuse fuse, Generation generation, GetPrior prior,
                             OnIntrinsics on_intrinsics, double camera_timeout_s)
    : config_(config),
      map_(map),
      detections_pub_(detections_pub),
      sightings_(sightings),
      fuse_(std::move(fuse)),
      generation_(std::move(generation)),
      prior_(std::move(prior)),
      on_intrinsics_(std::move(on_intrinsics)),
      health_(config.name, camera_timeout_s),
      detector_(map, config.detector, config.guided),
      model_(config.model) {
  debug_pub_ = private_it.advertise("debug_image/" + config_.name, 1);
  worker_ = std::make_unique<LatestWorker<Item>>([this](const Item& item) { process(item); });
  image_sub_ = it.subscribe(config_.name + "/image_raw", static_cast<uint32_t>(config_.queue_size),
                            &CameraChannel::onImage, this);
  if (config_.use_camera_info) {
    health_.waitingForCameraInfo(true);
    info_sub_ = nh.subscribe(config_.name + "/camera_info", 1, &CameraChannel::onCameraInfo, this);
  }
}

CameraChannel::~CameraChannel() { shutdown(); }

void CameraChannel::shutdown() {
  image_sub_.shutdown();
  info_sub_.shutdown();
  if (worker_) worker_->stop();
}

void CameraChannel::setModel(const visualloc::CameraModel& model) {
  std::lock_guard<std::mutex> lock(model_mutex_);
  model_ = model;
}

void CameraChannel::onImage(const sensor_msgs::ImageConstPtr& msg) {
  const ros::Time stamp = msg->header.stamp;
  health_.received(ros::Time::now(), stamp);
  // roscpp numbers each message of a publisher (header.seq) and drops the
  // oldest when the subscriber queue is full: a gap counts those lost before
  // this callback saw them (a restarted or second publisher is not a gap).
  const uint32_t seq = msg->header.seq;
  if (have_seq_ && seq > last_seq_ + 1 && seq - last_seq_ < 1000) health_.lostInTransport(seq - last_seq_ - 1);
  last_seq_ = seq;
  have_seq_ = true;
  if (!last_stamp_.isZero() && stamp < last_stamp_ &&
      (last_stamp_ - stamp).toSec() <= config_.time_jump_reset_s) {
    // Late (out of order): used, the filter applies it at its stamp.
    health_.outOfOrder();
  } else {
    // A repeated stamp, or closer to the previous image than the rate limit
    // allows (a flooding driver): dropped before any work is spent on it.
    const bool too_soon = !last_stamp_.isZero() && stamp >= last_stamp_ &&
                          (stamp == last_stamp_ || (config_.max_image_rate_hz > 0.0 &&
                                                    (stamp - last_stamp_).toSec() < 1.0 / config_.max_image_rate_hz));
    if (too_soon) {
      health_.rateLimited();
      return;
    }
    last_stamp_ = stamp;  // also after a jump back (a new timeline)
  }
  if (worker_->submit(Item{msg, generation_()})) health_.dropped();
}

void CameraChannel::onCameraInfo(const sensor_msgs::CameraInfoConstPtr& msg) {
  visualloc::CameraIntrinsics k;
  std::string error;
  if (!fromRosCameraInfo(*msg, &k, &error)) {
    ROS_WARN_THROTTLE(5.0, "visualloc: %s/camera_info ignored: %s", config_.name.c_str(), error.c_str());
    health_.badImage(ros::Time::now(), "camera_info: " + error);
    return;
  }
  if (last_info_ && last_info_->width_px == k.width_px && last_info_->height_px == k.height_px &&
      last_info_->fx == k.fx && last_info_->fy == k.fy && last_info_->cx == k.cx &&
      last_info_->cy == k.cy && last_info_->model == k.model && last_info_->coefficients == k.coefficients) {
    return;  // unchanged (the usual case: every frame repeats it)
  }
  try {
    setModel(visualloc::CameraModel(k));
  } catch (const visualloc::InputError& e) {
    ROS_WARN_THROTTLE(5.0, "visualloc: %s/camera_info ignored: %s", config_.name.c_str(), e.what());
    return;
  }
  last_info_ = k;
  health_.waitingForCameraInfo(false);
  on_intrinsics_(config_.index, k);
}

namespace {
double threadCpuSeconds() {
  timespec ts;
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}
}  // namespace

const std::vector<visualloc::TagDetection>& CameraChannel::detect(const visualloc::ImageView& view,
                                                                  visualloc::TimeNs stamp_ns,
                                                                  const visualloc::CameraModel& model,
                                                                  bool* full_frame) {
  const std::optional<visualloc::GuidedPrior> prior =
      config_.guided.enabled ? prior_(stamp_ns) : std::optional<visualloc::GuidedPrior>();
  visualloc::GuidedFrameInfo info;
  const std::vector<visualloc::TagDetection>& out =
      detector_.detect(view, stamp_ns, model, config_.T_base_camera, prior, &info);
  *full_frame = info.full_frame;
  return out;
}

void CameraChannel::process(const Item& item) {
  const sensor_msgs::Image& msg = *item.image;
  const auto t0 = std::chrono::steady_clock::now();
  const double cpu0 = threadCpuSeconds();
  bool full_frame = true;
  const visualloc::TimeNs stamp_ns = toTimeNs(msg.header.stamp);
  visualloc::ImageReport report;
  report.stamp_ns = stamp_ns;
  report.camera_index = config_.index;

  visualloc::CameraModel model;
  {
    std::lock_guard<std::mutex> lock(model_mutex_);
    model = model_;
  }
  cv::Mat grey;
  std::string error;
  bool ok = toGreyImage(msg, &grey, &error);
  if (ok && (grey.cols != model.width() || grey.rows != model.height())) {
    error = "image is " + std::to_string(grey.cols) + "x" + std::to_string(grey.rows) + ", the camera model " +
            std::to_string(model.width()) + "x" + std::to_string(model.height());
    ok = false;
  }
  if (!ok) {
    ROS_WARN_THROTTLE(2.0, "visualloc: %s: bad image (encoding '%s'): %s", config_.name.c_str(),
                      msg.encoding.c_str(), error.c_str());
    health_.badImage(ros::Time::now(), error);
    report.outcome = "bad_image: " + error;
  } else {
    try {
      const visualloc::ImageView view{grey.cols, grey.rows, 1, static_cast<int>(grey.step), grey.data};
      const auto td = std::chrono::steady_clock::now();
      const std::vector<visualloc::TagDetection>& detections = detect(view, stamp_ns, model, &full_frame);
      report.detect_ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - td).count();
      std::string why;
      std::optional<visualloc::ImageReport> fused =
          fuse_(item.generation, stamp_ns, config_.index, detections, &why);
      if (fused) {
        const double detect_ms = report.detect_ms;
        report = *fused;
        report.detect_ms = detect_ms;
      } else {
        health_.notFused(why);
        report.outcome = why;
        for (const visualloc::TagDetection& d : detections) {  // still show what was seen
          visualloc::TagReport t;
          t.family = d.family;
          t.id = d.id;
          t.corners_px = d.corners_px;
          t.reason = why;
          report.tags.push_back(t);
        }
      }
    } catch (const std::exception& e) {  // InputError from the core, cv::Exception
      ROS_WARN_THROTTLE(2.0, "visualloc: %s: image not processed: %s", config_.name.c_str(), e.what());
      health_.failed(ros::Time::now(), e.what());
      report.outcome = std::string("failed: ") + e.what();
    }
  }

  visualloc::ImageDetections out = toRosDetections(report);
  out.header.stamp = msg.header.stamp;
  out.header.frame_id = config_.frame_id;
  out.camera = config_.name;
  detections_pub_->publish(out);

  if (sightings_->active() && !report.tags.empty()) {
    std::vector<visualloc::Sighting> rows;
    rows.reserve(report.tags.size());
    for (const visualloc::TagReport& t : report.tags) {
      visualloc::Sighting s;
      s.stamp_ns = stamp_ns;
      s.camera = config_.name;
      s.family = t.family;
      s.tag_id = t.id;
      s.corners_px = t.corners_px;
      rows.push_back(s);
    }
    sightings_->add(rows);
  }
  if (ok && debug_pub_.getNumSubscribers() > 0) publishDebug(msg, grey, report);
  health_.processed(std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count(),
                    threadCpuSeconds() - cpu0, full_frame, report);
}

void CameraChannel::publishDebug(const sensor_msgs::Image& msg, const cv::Mat& grey,
                                 const visualloc::ImageReport& report) {
  cv_bridge::CvImage out;
  out.header = msg.header;
  out.header.frame_id = config_.frame_id;
  out.encoding = "bgr8";
  out.image = toBgrForDrawing(grey);
  visualloc::CameraModel model;
  {
    std::lock_guard<std::mutex> lock(model_mutex_);
    model = model_;
  }
  drawDetections(report, model, map_, config_.axis_fraction, &out.image);
  debug_pub_.publish(out.toImageMsg());
}

}  // namespace visualloc_ros
