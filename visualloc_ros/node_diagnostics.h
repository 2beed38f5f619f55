// Health of the node's inputs, kept by the callbacks and workers and read by
// diagnostic_updater (one status per camera, one for odometry, one for the
// localizer). Times are ROS time (sim time when use_sim_time is set: a paused
// bag is then not "stale"). An event (bad image, rejected odometry, time jump)
// keeps its status at WARN for kEventHold_s after it happened, so that a
// monitor sampling once a second sees it. Thread-safe.
#pragma once

#include <deque>
#include <mutex>
#include <string>

#include <diagnostic_updater/DiagnosticStatusWrapper.h>
#include <ros/time.h>

#include "visualloc/localizer/localizer.h"
#include "visualloc/localizer/online_localizer.h"

namespace visualloc_ros {

constexpr double kEventHold_s = 3.0;

class CameraHealth {
 public:
  CameraHealth(std::string name, double timeout_s) : name_(std::move(name)), timeout_s_(timeout_s) {}

  // An image arrived (now: ROS time of arrival, stamp: its header stamp).
  void received(const ros::Time& now, const ros::Time& stamp);
  // The worker replaced an image it had not started on.
  void dropped();
  // Dropped on arrival: its stamp repeats the previous one or follows it
  // closer than ~max_image_rate_hz allows.
  void rateLimited();
  // Stamped before the previous image (used: the filter takes late images).
  void outOfOrder();
  // Images the ROS subscriber queue dropped before the callback (header.seq gaps).
  void lostInTransport(long n);
  // Detected but not fused (why: no odometry up to its stamp, a reset...).
  void notFused(const std::string& why);
  void badImage(const ros::Time& now, const std::string& reason);
  // The worker finished an image: processing wall time, its CPU time, whether
  // the whole frame was searched, and what came of it.
  void processed(double processing_s, double cpu_s, bool full_frame, const visualloc::ImageReport& report);
  // A detector / core error on a well-formed image.
  void failed(const ros::Time& now, const std::string& reason);
  void waitingForCameraInfo(bool waiting);

  void report(const ros::Time& now, diagnostic_updater::DiagnosticStatusWrapper& stat) const;
  const std::string& name() const { return name_; }

 private:
  const std::string name_;
  const double timeout_s_;
  mutable std::mutex mutex_;
  mutable std::deque<ros::Time> arrivals_;  // the last few seconds, for the rate (pruned when read)
  ros::Time last_arrival_;
  double latency_sum_s_ = 0.0, processing_sum_s_ = 0.0, cpu_sum_s_ = 0.0, max_latency_s_ = 0.0;
  double detect_sum_ms_ = 0.0, fuse_sum_ms_ = 0.0;
  long full_frames_ = 0;
  long latency_n_ = 0, processing_n_ = 0;
  long received_ = 0, dropped_ = 0, bad_ = 0, failed_ = 0, processed_ = 0;
  long rate_limited_ = 0, out_of_order_ = 0, not_fused_ = 0, lost_ = 0;
  std::string last_not_fused_;
  long tags_seen_ = 0, tags_rejected_ = 0, images_with_tags_ = 0;
  std::string last_event_;
  ros::Time last_event_time_;
  std::string last_outcome_;
  bool waiting_for_info_ = false;
};

class OdometryHealth {
 public:
  explicit OdometryHealth(double timeout_s) : timeout_s_(timeout_s) {}

  void accepted(const ros::Time& now, const ros::Time& stamp);
  void rejected(const ros::Time& now, const std::string& reason);
  void timeJump(const ros::Time& now, const std::string& what);

  void report(const ros::Time& now, diagnostic_updater::DiagnosticStatusWrapper& stat) const;
  long resets() const;

 private:
  const double timeout_s_;
  mutable std::mutex mutex_;
  mutable std::deque<ros::Time> arrivals_;
  ros::Time last_arrival_, last_stamp_;
  long accepted_ = 0, rejected_ = 0, jumps_ = 0;
  std::string last_event_;
  ros::Time last_event_time_;
};

// The localizer's own health from the core's status and estimate (a fault:
// ERROR; stale odometry: ERROR, the estimate's covariance is the grown one).
void reportLocalizer(const visualloc::OnlineStatus& status,
                     const std::optional<visualloc::OnlineEstimate>& estimate, const std::string& fusion,
                     double max_position_sigma_m, long sightings_logged, long sightings_dropped,
                     const std::string& sightings_path, diagnostic_updater::DiagnosticStatusWrapper& stat);

}  // namespace visualloc_ros
