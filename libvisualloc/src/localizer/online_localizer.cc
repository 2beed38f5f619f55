#include "visualloc/localizer/online_localizer.h"

#include <cmath>
#include <cstdio>

#include "localizer/camera_detector.h"
#include "visualloc/detection/tag_detector.h"
#include "visualloc/core/error.h"
#include "visualloc/localizer/localizer_options.h"

namespace visualloc {

const char* odometryOutcomeName(OdometryOutcome o) {
  switch (o) {
    case OdometryOutcome::kAccepted: return "accepted";
    case OdometryOutcome::kDuplicate: return "duplicate";
    case OdometryOutcome::kInPast: return "stamp in the past";
    case OdometryOutcome::kNonFinite: return "non-finite pose";
    case OdometryOutcome::kZeroStamp: return "zero stamp";
    case OdometryOutcome::kReset: return "reset (stamps jumped back)";
    case OdometryOutcome::kNoLocalizer: return "waiting for intrinsics";
  }
  return "accepted";
}

namespace {

std::string fmt(double v) {
  char buf[32];
  std::snprintf(buf, sizeof(buf), "%.3f", v);
  return buf;
}

// Finite, symmetric enough and positive definite (Cholesky succeeds).
bool soundCovariance(const Cov3& c) {
  if (!c.allFinite()) return false;
  Eigen::LLT<Cov3> llt(c);
  return llt.info() == Eigen::Success && c(0, 0) > 0.0 && c(1, 1) > 0.0 && c(2, 2) > 0.0;
}

Cov3 diagonal(double sigma_m, double sigma_rad) {
  Cov3 c = Cov3::Zero();
  c.diagonal() << sigma_m * sigma_m, sigma_m * sigma_m, sigma_rad * sigma_rad;
  return c;
}

}  // namespace

struct OnlineLocalizer::Camera {
  std::mutex mutex;  // the detector: one image of this camera at a time
  std::unique_ptr<CameraDetector> detector;
  long detector_generation = -1;  // rebuilt after a reset (its schedule starts again)
  std::vector<TagDetection> detections;
  // admitImage (under OnlineLocalizer::mutex_)
  TimeNs last_stamp_ns = 0;
  bool have_stamp = false;
};

OnlineLocalizer::OnlineLocalizer(TagMap map, Rig rig, const LocalizerOptions& options)
    : map_(std::move(map)), options_(options), detector_options_(options), rig_(std::move(rig)) {
  detector_options_.guided.max_range_m = options_.measurement.max_range_m;
  validateLocalizerOptions(options_);
  if (rig_.cameras.empty()) throw InputError("the rig has no cameras");
  // The detector's options (families, decimate, ...) now, not at the first image.
  { TagDetector check(options_.detector); }
  validateGuidedOptions(detector_options_.guided);
  have_model_.assign(rig_.cameras.size(), !options_.online.wait_for_intrinsics);
  for (std::size_t i = 0; i < rig_.cameras.size(); ++i) cameras_.push_back(std::make_unique<Camera>());
  std::lock_guard<std::mutex> lock(mutex_);
  buildLocked();
}

OnlineLocalizer::~OnlineLocalizer() {
  std::lock_guard<std::mutex> lock(mutex_);
  ++generation_;  // wakes and drops any fuse still waiting
  odometry_cv_.notify_all();
}

void OnlineLocalizer::buildLocked() {
  for (bool have : have_model_)
    if (!have) {
      localizer_.reset();
      status_.waiting_for_intrinsics = true;
      return;
    }
  status_.waiting_for_intrinsics = false;
  localizer_ = std::make_unique<Localizer>(map_, rig_, options_);
}

Rig OnlineLocalizer::rig() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return rig_;
}

void OnlineLocalizer::resetLocked(const std::string& why) {
  ++generation_;
  ++status_.resets;
  status_.last_reset = why;
  status_.fault.clear();
  status_.odometry_gap_from_ns = status_.odometry_gap_to_ns = 0;
  have_odom_ = false;
  newest_odom_ns_ = 0;
  last_odom_clock_ns_ = 0;
  for (auto& c : cameras_) c->have_stamp = false;
  buildLocked();
  odometry_cv_.notify_all();
}

void OnlineLocalizer::reset(const std::string& why) {
  std::lock_guard<std::mutex> lock(mutex_);
  resetLocked(why);
}

bool OnlineLocalizer::observeClock(TimeNs clock_ns) {
  std::lock_guard<std::mutex> lock(mutex_);
  bool reset = false;
  if (have_clock_ && clock_ns < last_clock_ns_) {
    const double back_s = nsToSeconds(last_clock_ns_ - clock_ns);
    if (back_s > options_.online.time_jump_reset_s) {
      resetLocked("the clock jumped back by " + fmt(back_s) + " s");
      reset = true;
    }
  }
  last_clock_ns_ = clock_ns;
  have_clock_ = true;
  return reset;
}

OdometryOutcome OnlineLocalizer::addOdometry(TimeNs stamp_ns, const Pose3& T_odom_base, TimeNs clock_ns) {
  std::lock_guard<std::mutex> lock(mutex_);
  if (stamp_ns == 0) return OdometryOutcome::kZeroStamp;
  if (!T_odom_base.matrix().allFinite()) return OdometryOutcome::kNonFinite;
  OdometryOutcome outcome = OdometryOutcome::kAccepted;
  if (have_odom_ && stamp_ns <= newest_odom_ns_) {
    const double back_s = nsToSeconds(newest_odom_ns_ - stamp_ns);
    if (back_s <= options_.online.time_jump_reset_s)
      return stamp_ns == newest_odom_ns_ ? OdometryOutcome::kDuplicate : OdometryOutcome::kInPast;
    resetLocked("odometry stamps jumped back by " + fmt(back_s) + " s");
    outcome = OdometryOutcome::kReset;
  }
  if (have_odom_ && stamp_ns - newest_odom_ns_ > secondsToNs(options_.online.odom_timeout_s)) {
    status_.odometry_gap_from_ns = newest_odom_ns_;  // the odometry stalled: remember where
    status_.odometry_gap_to_ns = stamp_ns;
  }
  have_odom_ = true;
  newest_odom_ns_ = stamp_ns;
  last_odom_clock_ns_ = clock_ns;
  if (!localizer_) {
    odometry_cv_.notify_all();
    return OdometryOutcome::kNoLocalizer;
  }
  localizer_->addOdometry(stamp_ns, T_odom_base);
  odometry_cv_.notify_all();
  return outcome;
}

ImageTicket OnlineLocalizer::admitImage(int camera_index, TimeNs stamp_ns) {
  std::lock_guard<std::mutex> lock(mutex_);
  ImageTicket t;
  t.stamp_ns = stamp_ns;
  t.camera_index = camera_index;
  if (camera_index >= 0 && camera_index < static_cast<int>(cameras_.size())) {
    Camera& c = *cameras_[camera_index];
    const double rate = options_.online.max_image_rate_hz;
    if (c.have_stamp && stamp_ns < c.last_stamp_ns &&
        nsToSeconds(c.last_stamp_ns - stamp_ns) <= options_.online.time_jump_reset_s) {
      ++status_.images_late;  // out of order: used, the filter applies it at its stamp
      t.admission = ImageAdmission::kLate;
    } else if (c.have_stamp && stamp_ns >= c.last_stamp_ns &&
               (stamp_ns == c.last_stamp_ns ||
                (rate > 0.0 && nsToSeconds(stamp_ns - c.last_stamp_ns) < 1.0 / rate))) {
      ++status_.images_too_soon;
      t.admission = ImageAdmission::kTooSoon;
      return t;
    } else {
      c.last_stamp_ns = stamp_ns;  // also after a jump back (a new timeline)
      c.have_stamp = true;
    }
  }
  t.id = next_ticket_++;
  pending_.insert(t.id);
  return t;
}

void OnlineLocalizer::finishLocked(long ticket_id) {
  if (pending_.erase(ticket_id)) odometry_cv_.notify_all();
}

void OnlineLocalizer::withdraw(const ImageTicket& ticket) {
  std::lock_guard<std::mutex> lock(mutex_);
  finishLocked(ticket.id);
}

namespace {
ImageReport tooSoon(const ImageTicket& t) {
  ImageReport r;
  r.stamp_ns = t.stamp_ns;
  r.camera_index = t.camera_index;
  r.withheld = true;
  r.outcome = ImageOutcome::kDropped;
  r.outcome_detail = "too soon after the previous image";
  return r;
}
}  // namespace

ImageReport OnlineLocalizer::addImage(TimeNs stamp_ns, int camera_index, const ImageView& image,
                                      std::chrono::duration<double> max_wait) {
  const ImageTicket t = admitImage(camera_index, stamp_ns);
  return t.id == 0 ? tooSoon(t) : addImage(t, image, max_wait);
}

ImageReport OnlineLocalizer::addDetections(TimeNs stamp_ns, int camera_index,
                                           const std::vector<TagDetection>& detections,
                                           std::chrono::duration<double> max_wait) {
  const ImageTicket t = admitImage(camera_index, stamp_ns);
  return t.id == 0 ? tooSoon(t) : addDetections(t, detections, max_wait);
}

ImageReport OnlineLocalizer::addImage(const ImageTicket& ticket, const ImageView& image,
                                      std::chrono::duration<double> max_wait) {
  const TimeNs stamp_ns = ticket.stamp_ns;
  const int camera_index = ticket.camera_index;
  ImageReport report;
  report.stamp_ns = stamp_ns;
  report.camera_index = camera_index;
  long generation = 0;
  std::optional<GuidedPrior> prior;
  RigCamera camera;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    if (camera_index < 0 || camera_index >= static_cast<int>(cameras_.size())) {
      finishLocked(ticket.id);
      report.outcome = ImageOutcome::kUnknownCamera;
      report.outcome_detail = std::to_string(camera_index);
      return report;
    }
    generation = generation_;
    if (!have_model_[camera_index]) {
      finishLocked(ticket.id);
      ++status_.images_withheld;
      report.withheld = true;
      report.outcome = ImageOutcome::kWaitingForIntrinsics;
      return report;
    }
    camera = rig_.cameras[camera_index];
    if (localizer_ && usesGuidedSearch(options_)) prior = localizer_->predict(stamp_ns);
  }
  Camera& c = *cameras_[camera_index];
  std::vector<TagDetection> detections;
  bool ok = false;
  {
    std::lock_guard<std::mutex> lock(c.mutex);
    if (!c.detector || c.detector_generation != generation) {
      c.detector = std::make_unique<CameraDetector>(map_, detector_options_);
      c.detector_generation = generation;
    }
    ok = c.detector->detect(stamp_ns, camera, image, prior, &c.detections, &report);
    detections = c.detections;
  }
  if (!ok) {
    std::lock_guard<std::mutex> lock(mutex_);
    finishLocked(ticket.id);
    ++images_rejected_;
    return report;
  }
  return fuse(generation, ticket, detections, max_wait, report);
}

ImageReport OnlineLocalizer::addDetections(const ImageTicket& ticket, const std::vector<TagDetection>& detections,
                                           std::chrono::duration<double> max_wait) {
  long generation = 0;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    generation = generation_;
  }
  ImageReport detected;
  detected.search = "given";
  return fuse(generation, ticket, detections, max_wait, detected);
}

ImageReport OnlineLocalizer::fuse(long generation, const ImageTicket& ticket,
                                  const std::vector<TagDetection>& detections,
                                  std::chrono::duration<double> max_wait, ImageReport detected) {
  const TimeNs stamp_ns = ticket.stamp_ns;
  const int camera_index = ticket.camera_index;
  std::unique_lock<std::mutex> lock(mutex_);
  // Odometry may lag the image a little: wait for it (bounded), so that the
  // measurement is applied once the motion up to its stamp is known. First,
  // so that the cameras wait for it side by side, not one after the other.
  if (max_wait.count() > 0.0)
    odometry_cv_.wait_for(lock, max_wait,
                          [&] { return (have_odom_ && newest_odom_ns_ >= stamp_ns) || generation != generation_; });
  // Admission order: the earlier admitted images first (bounded: a caller
  // that lost a ticket must not stop the others).
  const auto earlier_done = [&] { return pending_.empty() || *pending_.begin() >= ticket.id; };
  if (!earlier_done() && !odometry_cv_.wait_for(lock, std::chrono::seconds(1), earlier_done)) ++status_.order_timeouts;
  finishLocked(ticket.id);
  if (camera_index < 0 || camera_index >= static_cast<int>(cameras_.size())) {
    detected.outcome = ImageOutcome::kUnknownCamera;
    detected.outcome_detail = std::to_string(camera_index);
    return detected;
  }
  const auto withhold = [&](ImageOutcome why, const std::string& detail) {
    ImageReport r = detected;
    r.stamp_ns = stamp_ns;
    r.camera_index = camera_index;
    r.withheld = true;
    r.outcome = why;
    r.outcome_detail = detail;
    r.tags.clear();
    for (const TagDetection& d : detections) {  // still show what was seen
      TagReport t;
      t.family = d.family;
      t.id = d.id;
      t.corners_px = d.corners_px;
      t.reason = TagReason::kWithheld;
      t.reason_detail = r.outcomeText();
      r.tags.push_back(t);
    }
    ++status_.images_withheld;
    return r;
  };
  if (generation != generation_) return withhold(ImageOutcome::kDropped, "arrived before a reset");
  if (!localizer_) return withhold(ImageOutcome::kWaitingForIntrinsics, "");
  const double ahead_s = options_.online.max_image_ahead_s;
  // Still far past the newest odometry (it stalled): the motion since is
  // unknown, and the filter would take the robot as standing still there,
  // then add the motion once more when odometry resumes.
  if (!have_odom_) return withhold(ImageOutcome::kNotFused, "no odometry yet");
  if (stamp_ns - newest_odom_ns_ > secondsToNs(ahead_s))
    return withhold(ImageOutcome::kNotFused, fmt(nsToSeconds(stamp_ns - newest_odom_ns_)) + " s after the newest odometry");
  // Taken during a stall of the odometry, processed once it resumed: the
  // filter would interpolate the odometry linearly over the gap.
  const TimeNs gap_from = status_.odometry_gap_from_ns, gap_to = status_.odometry_gap_to_ns;
  if (gap_to != 0 && stamp_ns > gap_from + secondsToNs(ahead_s) && stamp_ns < gap_to)
    return withhold(ImageOutcome::kNotFused, "in a " + fmt(nsToSeconds(gap_to - gap_from)) + " s gap of the odometry");
  ImageReport r = localizer_->addDetections(stamp_ns, camera_index, detections);
  copyDetectionInfo(detected, &r);
  return r;
}

void OnlineLocalizer::setPose(TimeNs stamp_ns, const Pose2& T_map_base, const Cov3& covariance) {
  std::lock_guard<std::mutex> lock(mutex_);
  if (!localizer_) return;
  // rviz sends a fixed covariance; a zero one would freeze the filter.
  const Cov3 cov = soundCovariance(covariance) ? covariance
                                               : diagonal(options_.ekf.init_sigma_m, options_.ekf.init_sigma_rad);
  if (stamp_ns == 0 || (have_odom_ && stamp_ns > newest_odom_ns_)) stamp_ns = newest_odom_ns_;
  localizer_->setPose(stamp_ns, T_map_base, cov);
}

void OnlineLocalizer::setCameraModel(int camera_index, const CameraModel& model) {
  std::lock_guard<std::mutex> lock(mutex_);
  if (camera_index < 0 || camera_index >= static_cast<int>(rig_.cameras.size()))
    throw InputError("camera index " + std::to_string(camera_index) + " is not in the rig");
  rig_.cameras[camera_index].model = model;
  have_model_[camera_index] = true;
  // The Localizer holds its own copy of the rig: rebuild it, keeping the pose.
  const std::optional<Estimate> keep = localizer_ ? localizer_->estimate() : std::nullopt;
  const bool had = localizer_ != nullptr;
  buildLocked();
  if (localizer_ && had && keep) {
    // The pose is re-given at the newest odometry, which the new localizer
    // has not seen yet: its next sample starts the odometry there.
    localizer_->setPose(keep->stamp_ns, toPose2(keep->T_map_base),
                        soundCovariance(keep->covariance)
                            ? keep->covariance
                            : diagonal(options_.online.nominal_sigma_m, options_.online.nominal_sigma_rad));
  }
}

double OnlineLocalizer::staleLocked(TimeNs clock_ns) const {
  if (!have_odom_ || clock_ns < last_odom_clock_ns_) return 0.0;
  const double age = nsToSeconds(clock_ns - last_odom_clock_ns_);
  return age > options_.online.odom_timeout_s ? age : 0.0;
}

std::vector<OnlineEstimate> OnlineLocalizer::flushOutput(TimeNs clock_ns) {
  std::lock_guard<std::mutex> lock(mutex_);
  std::vector<OnlineEstimate> out;
  if (!localizer_) return out;
  for (const Estimate& e : localizer_->flushOutput()) {
    if (!soundCovariance(e.covariance)) continue;  // a fault: withheld (estimateLocked reports it)
    OnlineEstimate o;
    o.estimate = e;
    out.push_back(o);
  }
  // Staleness as estimate(clock_ns) says (the newest only).
  if (!out.empty())
    if (const auto newest = estimateLocked(clock_ns)) out.back() = *newest;
  return out;
}

std::optional<OnlineEstimate> OnlineLocalizer::estimateLocked(TimeNs clock_ns) const {
  if (!localizer_) return std::nullopt;
  // The odometry stopped for output_delay_s of clock: no newer sample will
  // come to release the held ones (LocalizerOptions::output_delay_s), so
  // they all go out now. (The Localizer is held through a pointer: this
  // const read of the estimate does release them.)
  const double delay_s = options_.online.output_delay_s;
  if (delay_s > 0.0 && have_odom_ && clock_ns >= last_odom_clock_ns_ + secondsToNs(delay_s)) localizer_->flushOutput();
  const std::optional<Estimate> e = localizer_->estimate();
  if (!e) return std::nullopt;
  OnlineEstimate out;
  out.estimate = *e;
  if (options_.mode != FusionMode::kEkf) {
    out.estimate.covariance = diagonal(options_.online.nominal_sigma_m, options_.online.nominal_sigma_rad);
  } else if (!soundCovariance(e->covariance)) {
    // A filter fault: withheld and reported, never replaced.
    const std::string why = "the filter's covariance is not finite and positive definite (diagonal " +
                            fmt(e->covariance(0, 0)) + ", " + fmt(e->covariance(1, 1)) + ", " +
                            fmt(e->covariance(2, 2)) + ")";
    if (status_.fault.empty()) ++status_.faults;  // counted once per faulty stretch
    status_.fault = why;
    return std::nullopt;
  }
  status_.fault.clear();
  out.stale_s = staleLocked(clock_ns);
  out.stale = out.stale_s > 0.0;
  if (out.stale) {
    const double dm = options_.online.stale_odom_speed_mps * out.stale_s;
    const double dr = options_.online.stale_odom_yaw_rate_rad_s * out.stale_s;
    out.estimate.covariance(0, 0) += dm * dm;
    out.estimate.covariance(1, 1) += dm * dm;
    out.estimate.covariance(2, 2) += dr * dr;
    out.stale_velocity_covariance = diagonal(options_.online.stale_odom_speed_mps, options_.online.stale_odom_yaw_rate_rad_s);
  }
  return out;
}

std::optional<OnlineEstimate> OnlineLocalizer::estimate(TimeNs clock_ns) const {
  std::lock_guard<std::mutex> lock(mutex_);
  return estimateLocked(clock_ns);
}

OnlineStatus OnlineLocalizer::status(TimeNs clock_ns) const {
  std::lock_guard<std::mutex> lock(mutex_);
  estimateLocked(clock_ns);  // refreshes the fault
  OnlineStatus s = status_;
  if (localizer_) s.localizer = localizer_->status();
  s.localizer.images_rejected += images_rejected_;
  s.odometry_stale_s = staleLocked(clock_ns);
  return s;
}

}  // namespace visualloc
