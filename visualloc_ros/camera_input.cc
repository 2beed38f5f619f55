#include "camera_input.h"

#include <chrono>
#include <ctime>

#include <cv_bridge/cv_bridge.h>

#include "debug_image.h"
#include "image_conversion.h"
#include "msg_conversion.h"
#include "time_conversion.h"
#include "visualloc/core/error.h"

namespace visualloc_ros {
namespace {
double threadCpuSeconds() {
  timespec ts;
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}
}  // namespace

CameraInput::CameraInput(const CameraInputConfig& config, ros::NodeHandle& nh, image_transport::ImageTransport& it,
                         image_transport::ImageTransport& private_it, visualloc::OnlineLocalizer* core,
                         ros::Publisher* detections_pub, SightingsLog* sightings, OnReport on_report,
                         OnIntrinsics on_intrinsics)
    : config_(config),
      core_(core),
      detections_pub_(detections_pub),
      sightings_(sightings),
      on_report_(std::move(on_report)),
      on_intrinsics_(std::move(on_intrinsics)),
      health_(config.name, config.camera_timeout_s) {
  debug_pub_ = private_it.advertise("debug_image/" + config_.name, 1);
  worker_ = std::make_unique<LatestWorker<Item>>([this](const Item& item) { process(item); },
                                                 [this](const Item& dropped) { core_->withdraw(dropped.ticket); });
  image_sub_ = it.subscribe(config_.name + "/image_raw", static_cast<uint32_t>(config_.queue_size),
                            &CameraInput::onImage, this);
  if (config_.use_camera_info) {
    health_.waitingForCameraInfo(true);
    info_sub_ = nh.subscribe(config_.name + "/camera_info", 1, &CameraInput::onCameraInfo, this);
  }
}

CameraInput::~CameraInput() { shutdown(); }

void CameraInput::shutdown() {
  image_sub_.shutdown();
  info_sub_.shutdown();
  if (worker_) worker_->stop();
}

void CameraInput::onImage(const sensor_msgs::ImageConstPtr& msg) {
  health_.received(ros::Time::now(), msg->header.stamp);
  // roscpp numbers each message of a publisher (header.seq) and drops the
  // oldest when the subscriber queue is full: a gap counts those lost before
  // this callback saw them (a restarted or second publisher is not a gap).
  const uint32_t seq = msg->header.seq;
  if (have_seq_ && seq > last_seq_ + 1 && seq - last_seq_ < 1000) health_.lostInTransport(seq - last_seq_ - 1);
  last_seq_ = seq;
  have_seq_ = true;
  const visualloc::ImageTicket ticket = core_->admitImage(config_.index, toTimeNs(msg->header.stamp));
  if (ticket.admission == visualloc::ImageAdmission::kTooSoon) {
    health_.rateLimited();
    return;
  }
  if (ticket.admission == visualloc::ImageAdmission::kLate) health_.outOfOrder();
  if (worker_->submit(Item{msg, ticket})) health_.dropped();
}

void CameraInput::onCameraInfo(const sensor_msgs::CameraInfoConstPtr& msg) {
  visualloc::CameraIntrinsics k;
  std::string error;
  if (!fromRosCameraInfo(*msg, &k, &error)) {
    ROS_WARN_THROTTLE(5.0, "visualloc: %s/camera_info ignored: %s", config_.name.c_str(), error.c_str());
    health_.badImage(ros::Time::now(), "camera_info: " + error);
    return;
  }
  if (last_info_ && last_info_->width_px == k.width_px && last_info_->height_px == k.height_px &&
      last_info_->fx == k.fx && last_info_->fy == k.fy && last_info_->cx == k.cx && last_info_->cy == k.cy &&
      last_info_->model == k.model && last_info_->coefficients == k.coefficients) {
    return;  // unchanged (the usual case: every frame repeats it)
  }
  try {
    core_->setCameraModel(config_.index, visualloc::CameraModel(k));
  } catch (const visualloc::InputError& e) {
    ROS_WARN_THROTTLE(5.0, "visualloc: %s/camera_info ignored: %s", config_.name.c_str(), e.what());
    return;
  }
  last_info_ = k;
  health_.waitingForCameraInfo(false);
  on_intrinsics_(config_.index, k);
}

void CameraInput::process(const Item& item) {
  const sensor_msgs::Image& msg = *item.image;
  const auto t0 = std::chrono::steady_clock::now();
  const double cpu0 = threadCpuSeconds();
  visualloc::ImageReport report;
  report.stamp_ns = item.ticket.stamp_ns;
  report.camera_index = config_.index;
  cv::Mat grey;
  std::string error;
  const bool converted = toGreyImage(msg, &grey, &error);
  if (!converted) {
    core_->withdraw(item.ticket);
    report.bad_image = true;
    report.outcome = visualloc::ImageOutcome::kBadImage;
    report.outcome_detail = error;
  } else {
    try {
      const visualloc::ImageView view{grey.cols, grey.rows, 1, static_cast<int>(grey.step), grey.data};
      report = core_->addImage(item.ticket, view, std::chrono::duration<double>(config_.odom_wait_s));
    } catch (const std::exception& e) {  // cv::Exception, bad_alloc: reported, the node goes on
      ROS_WARN_THROTTLE(2.0, "visualloc: %s: image not processed: %s", config_.name.c_str(), e.what());
      health_.failed(ros::Time::now(), e.what());
      report.outcome = visualloc::ImageOutcome::kFailed;
      report.outcome_detail = e.what();
    }
  }
  if (report.bad_image) {
    // ~detections' outcome names it for a monitor: "bad_image: <why>" (ImageReport::outcomeText).
    ROS_WARN_THROTTLE(2.0, "visualloc: %s: bad image (encoding '%s'): %s", config_.name.c_str(),
                      msg.encoding.c_str(), report.outcome_detail.c_str());
    health_.badImage(ros::Time::now(), report.outcome_detail);
  } else if (report.withheld) {
    health_.notFused(report.outcomeText());
  }
  publish(msg, converted && !report.bad_image ? &grey : nullptr, report);
  if (report.applied) on_report_(report);
  health_.processed(std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count(),
                    threadCpuSeconds() - cpu0, report.full_frame, report);
}

void CameraInput::publish(const sensor_msgs::Image& msg, const cv::Mat* grey, const visualloc::ImageReport& report) {
  visualloc::ImageDetections out = toRosDetections(report);
  out.header.stamp = msg.header.stamp;
  out.header.frame_id = config_.frame_id;
  out.camera = config_.name;
  detections_pub_->publish(out);

  if (sightings_->active() && !report.tags.empty()) {
    std::vector<visualloc::Sighting> rows;
    rows.reserve(report.tags.size());
    for (const visualloc::TagReport& t : report.tags)
      rows.push_back(visualloc::Sighting{report.stamp_ns, config_.name, t.family, t.id, t.corners_px});
    sightings_->add(rows);
  }
  if (!grey || debug_pub_.getNumSubscribers() == 0) return;
  cv_bridge::CvImage debug;
  debug.header = msg.header;
  debug.header.frame_id = config_.frame_id;
  debug.encoding = "bgr8";
  debug.image = toBgrForDrawing(*grey);
  drawDetections(report, core_->rig().cameras[config_.index].model, core_->map(), config_.axis_fraction,
                 &debug.image);
  debug_pub_.publish(debug.toImageMsg());
}

}  // namespace visualloc_ros
