#include "node_diagnostics.h"

#include <algorithm>
#include <cmath>
#include <sstream>

#include <diagnostic_msgs/DiagnosticStatus.h>

namespace visualloc_ros {
namespace {

using diagnostic_msgs::DiagnosticStatus;
constexpr double kRateWindow_s = 3.0;

// Keeps the arrivals of the last kRateWindow_s (and none in the future: after
// a time jump back they are discarded) and returns their rate [Hz].
double rateOf(std::deque<ros::Time>* arrivals, const ros::Time& now) {
  while (!arrivals->empty() &&
         ((now - arrivals->front()).toSec() > kRateWindow_s || arrivals->front() > now)) {
    arrivals->pop_front();
  }
  if (arrivals->size() < 2) return 0.0;
  const double span = (arrivals->back() - arrivals->front()).toSec();
  return span > 0.0 ? static_cast<double>(arrivals->size() - 1) / span : 0.0;
}

bool recent(const ros::Time& event, const ros::Time& now) {
  if (event.isZero()) return false;
  const double age = (now - event).toSec();
  return age >= -kEventHold_s && age <= kEventHold_s;  // a jump back counts as recent too
}

std::string fmt(double v, int precision = 3) {
  std::ostringstream s;
  s.setf(std::ios::fixed);
  s.precision(precision);
  s << v;
  return s.str();
}

}  // namespace

void CameraHealth::received(const ros::Time& now, const ros::Time& stamp) {
  std::lock_guard<std::mutex> lock(mutex_);
  ++received_;
  arrivals_.push_back(now);
  if (arrivals_.size() > 1000) arrivals_.pop_front();
  last_arrival_ = now;
  const double latency = (now - stamp).toSec();
  if (std::abs(latency) < 60.0) {  // a stamp from another clock would poison the mean
    latency_sum_s_ += latency;
    ++latency_n_;
    max_latency_s_ = std::max(max_latency_s_, latency);
  }
}

void CameraHealth::dropped() {
  std::lock_guard<std::mutex> lock(mutex_);
  ++dropped_;
}

void CameraHealth::rateLimited() {
  std::lock_guard<std::mutex> lock(mutex_);
  ++rate_limited_;
}

void CameraHealth::lostInTransport(long n) {
  std::lock_guard<std::mutex> lock(mutex_);
  lost_ += n;
}

void CameraHealth::outOfOrder() {
  std::lock_guard<std::mutex> lock(mutex_);
  ++out_of_order_;
}

void CameraHealth::notFused(const std::string& why) {
  std::lock_guard<std::mutex> lock(mutex_);
  ++not_fused_;
  last_not_fused_ = why;
}

void CameraHealth::badImage(const ros::Time& now, const std::string& reason) {
  std::lock_guard<std::mutex> lock(mutex_);
  ++bad_;
  last_event_ = "bad image: " + reason;
  last_event_time_ = now;
}

void CameraHealth::failed(const ros::Time& now, const std::string& reason) {
  std::lock_guard<std::mutex> lock(mutex_);
  ++failed_;
  last_event_ = "processing failed: " + reason;
  last_event_time_ = now;
}

void CameraHealth::processed(double processing_s, double cpu_s, bool full_frame,
                             const visualloc::ImageReport& report) {
  std::lock_guard<std::mutex> lock(mutex_);
  ++processed_;
  processing_sum_s_ += processing_s;
  cpu_sum_s_ += cpu_s;
  detect_sum_ms_ += report.detect_ms;
  fuse_sum_ms_ += report.fuse_ms;
  full_frames_ += full_frame ? 1 : 0;
  ++processing_n_;
  tags_seen_ += static_cast<long>(report.tags.size());
  if (!report.tags.empty()) ++images_with_tags_;
  for (const visualloc::TagReport& t : report.tags) {
    if (!t.accepted) ++tags_rejected_;
  }
  last_outcome_ = report.outcomeText();
}

void CameraHealth::waitingForCameraInfo(bool waiting) {
  std::lock_guard<std::mutex> lock(mutex_);
  waiting_for_info_ = waiting;
}

void CameraHealth::report(const ros::Time& now, diagnostic_updater::DiagnosticStatusWrapper& stat) const {
  std::lock_guard<std::mutex> lock(mutex_);
  const double rate = rateOf(&arrivals_, now);
  const double age = last_arrival_.isZero() ? -1.0 : (now - last_arrival_).toSec();
  if (received_ == 0) {
    stat.summary(DiagnosticStatus::WARN, "no images received yet");
  } else if (age > timeout_s_) {
    stat.summary(DiagnosticStatus::WARN, "camera stopped: no image for " + fmt(age, 1) + " s");
  } else if (waiting_for_info_) {
    stat.summary(DiagnosticStatus::WARN, "waiting for camera_info (use_camera_info is set)");
  } else if (recent(last_event_time_, now)) {
    stat.summary(DiagnosticStatus::WARN, last_event_);
  } else {
    stat.summary(DiagnosticStatus::OK, "receiving at " + fmt(rate, 1) + " Hz");
  }
  stat.add("rate_hz", fmt(rate, 2));
  stat.add("last_image_age_s", fmt(std::max(age, 0.0), 3));
  stat.add("mean_latency_s (arrival - stamp)", fmt(latency_n_ ? latency_sum_s_ / latency_n_ : 0.0, 4));
  stat.add("max_latency_s", fmt(max_latency_s_, 4));
  stat.add("mean_processing_ms", fmt(processing_n_ ? 1e3 * processing_sum_s_ / processing_n_ : 0.0, 2));
  stat.add("mean_cpu_ms_per_image", fmt(processing_n_ ? 1e3 * cpu_sum_s_ / processing_n_ : 0.0, 2));
  stat.add("mean_detect_ms", fmt(processing_n_ ? detect_sum_ms_ / processing_n_ : 0.0, 2));
  stat.add("mean_fuse_ms", fmt(processing_n_ ? fuse_sum_ms_ / processing_n_ : 0.0, 2));
  stat.add("full_frame_searches", full_frames_);
  stat.add("images_received", received_);
  stat.add("images_processed", processed_);
  stat.add("images_lost (subscriber queue full, header.seq gaps)", lost_);
  stat.add("images_dropped (worker busy)", dropped_);
  stat.add("images_dropped_rate (repeated stamp or over max_image_rate_hz)", rate_limited_);
  stat.add("images_out_of_order (used)", out_of_order_);
  stat.add("images_not_fused", not_fused_);
  stat.add("last_not_fused", last_not_fused_);
  stat.add("bad_images", bad_);
  stat.add("processing_failures", failed_);
  stat.add("images_with_tags", images_with_tags_);
  stat.add("tags_seen", tags_seen_);
  stat.add("tags_rejected", tags_rejected_);
  stat.add("last_outcome", last_outcome_);
  stat.add("last_event", last_event_);
}

void OdometryHealth::accepted(const ros::Time& now, const ros::Time& stamp) {
  std::lock_guard<std::mutex> lock(mutex_);
  ++accepted_;
  arrivals_.push_back(now);
  if (arrivals_.size() > 2000) arrivals_.pop_front();
  last_arrival_ = now;
  last_stamp_ = stamp;
}

void OdometryHealth::rejected(const ros::Time& now, const std::string& reason) {
  std::lock_guard<std::mutex> lock(mutex_);
  ++rejected_;
  last_event_ = "rejected odometry: " + reason;
  last_event_time_ = now;
}

void OdometryHealth::timeJump(const ros::Time& now, const std::string& what) {
  std::lock_guard<std::mutex> lock(mutex_);
  ++jumps_;
  last_event_ = "time jumped back (" + what + "): localizer reset";
  last_event_time_ = now;
  arrivals_.clear();
  last_arrival_ = ros::Time();
}

long OdometryHealth::resets() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return jumps_;
}

void OdometryHealth::report(const ros::Time& now, diagnostic_updater::DiagnosticStatusWrapper& stat) const {
  std::lock_guard<std::mutex> lock(mutex_);
  const double rate = rateOf(&arrivals_, now);
  const double age = last_arrival_.isZero() ? -1.0 : (now - last_arrival_).toSec();
  if (recent(last_event_time_, now)) {
    stat.summary(DiagnosticStatus::WARN, last_event_);
  } else if (accepted_ == 0 || last_arrival_.isZero()) {
    stat.summary(DiagnosticStatus::ERROR, "no odometry received");
  } else if (age > timeout_s_) {
    stat.summary(DiagnosticStatus::ERROR, "stale odometry: none for " + fmt(age, 2) + " s");
  } else {
    stat.summary(DiagnosticStatus::OK, "receiving at " + fmt(rate, 1) + " Hz");
  }
  stat.add("rate_hz", fmt(rate, 2));
  stat.add("age_s", fmt(std::max(age, 0.0), 3));
  stat.add("last_stamp", fmt(last_stamp_.toSec(), 3));
  stat.add("accepted", accepted_);
  stat.add("rejected (non-finite, out of order)", rejected_);
  stat.add("time_jumps_back (resets)", jumps_);
  stat.add("last_event", last_event_);
}

void reportLocalizer(const visualloc::OnlineStatus& online, const std::optional<visualloc::OnlineEstimate>& oe,
                     const std::string& fusion, double max_position_sigma_m, long sightings_logged,
                     long sightings_dropped, const std::string& sightings_path,
                     diagnostic_updater::DiagnosticStatusWrapper& stat) {
  const visualloc::LocalizerStatus& s = online.localizer;
  const visualloc::Estimate* e = oe ? &oe->estimate : nullptr;
  const double odom_stale_s = online.odometry_stale_s;
  double sigma_m = 0.0, sigma_yaw = 0.0;
  if (e) {
    sigma_m = std::sqrt(std::max(0.0, e->covariance(0, 0) + e->covariance(1, 1)));
    sigma_yaw = std::sqrt(std::max(0.0, e->covariance(2, 2)));
  }
  std::string suspicious;
  for (const auto& [tag, count] : s.suspicious_tags) {
    suspicious += (suspicious.empty() ? "" : " ") + tag + "(" + std::to_string(count) + ")";
  }
  if (!online.fault.empty()) {
    stat.summary(DiagnosticStatus::ERROR, "filter fault, estimate withheld: " + online.fault);
  } else if (online.waiting_for_intrinsics) {
    stat.summary(DiagnosticStatus::WARN, "not localized: waiting for camera_info");
  } else if (!s.initialized || !e) {
    stat.summary(DiagnosticStatus::WARN, "not localized: waiting for a view of mapped tags");
  } else if (odom_stale_s > 0.0) {
    stat.summary(DiagnosticStatus::ERROR, "odometry stale for " + fmt(odom_stale_s, 1) +
                                              " s: map -> odom withheld, pose coasting (position sigma " +
                                              fmt(sigma_m, 2) + " m)");
  } else if (sigma_m > max_position_sigma_m) {
    stat.summary(DiagnosticStatus::WARN, "localized, uncertain: position sigma " + fmt(sigma_m, 2) + " m");
  } else if (!suspicious.empty()) {
    stat.summary(DiagnosticStatus::WARN, "localized; tags disagreeing with the map: " + suspicious);
  } else {
    stat.summary(DiagnosticStatus::OK, "localized");
  }
  stat.add("fusion", fusion);
  stat.add("initialized", s.initialized ? "true" : "false");
  stat.add("position_sigma_m", fmt(sigma_m, 4));
  stat.add("odometry_stale_s", fmt(odom_stale_s, 2));
  stat.add("yaw_sigma_rad", fmt(sigma_yaw, 4));
  if (e) {
    stat.add("x_m", fmt(e->T_map_base.translation().x(), 3));
    stat.add("y_m", fmt(e->T_map_base.translation().y(), 3));
    stat.add("tags_used_last", e->tags_used);
  }
  stat.add("images", s.images);
  stat.add("images_with_tags", s.images_with_tags);
  stat.add("measurements_applied", s.measurements_applied);
  stat.add("measurements_rejected", s.measurements_rejected);
  stat.add("tags_seen", s.tags_seen);
  stat.add("tags_rejected", s.tags_rejected);
  stat.add("relocalizations", s.relocalizations);
  stat.add("measurements_too_old", s.dropped_too_old);
  stat.add("odometry_rejected_by_core", s.odometry_rejected);
  stat.add("suspicious_tags", suspicious);
  stat.add("resets (time jumps)", online.resets);
  stat.add("last_reset", online.last_reset);
  stat.add("images_not_fused", online.images_withheld);
  stat.add("faults", online.faults);
  stat.add("fault", online.fault);
  stat.add("sightings_logged", sightings_logged);
  stat.add("sightings_dropped (late)", sightings_dropped);
  stat.add("sightings_file", sightings_path);
}

}  // namespace visualloc_ros
