// The online loop: what happens between the messages a robot receives and
// the estimates it publishes. The node (visualloc_ros) and `visualloc
// localize` (dataset_replay.h) both run this class; the node only converts
// messages and calls it.
//
//   odometry (stamp, arrival) --+
//   images per camera ---detect (outside the lock, one detector per camera)--+--> fuse (serialized) --> estimate
//
// Rules (each has a test in online_localizer_test.cc):
//   - Time: `clock_ns` is the caller's clock (ROS time, sim time, or a
//     replay's arrival time), stamps are the messages'. Odometry stamps or the
//     clock going back by more than time_jump_reset_s reset everything (lost
//     again, re-initialized from the tags; images detected before the reset
//     are not fused). An older odometry stamp within that is rejected, an
//     equal one is a duplicate (tf republished) and skipped.
//   - Latency: an image may lag the odometry (the filter applies it at its
//     stamp) or lead it; fuse waits up to `max_wait` for odometry to reach the
//     stamp, then fuses the image only if it is at most max_image_ahead_s
//     ahead of the newest odometry (else the filter would take the robot as
//     standing still there).
//   - Odometry gaps: an image taken while the odometry stalled (more than
//     odom_timeout_s between two samples) and fused once it resumed is not
//     fused either (the filter would interpolate the motion linearly over the
//     gap, wrong in a turn).
//   - Output delay (output_delay_s > 0, ekf; LocalizerOptions::online): the
//     estimate of the odometry sample stamped t is published once odometry
//     stamped t + output_delay_s has been added, or once no odometry arrived
//     for output_delay_s of clock (a stall: everything held goes out); it is
//     the filter's state at t with the images stamped <= t that were fused by
//     then, so images arriving up to output_delay_s after their stamp give
//     the same estimates whatever their latency and order. A later image is
//     fused all the same (for the estimates after it) and counted
//     (status().localizer.images_after_output). What is held: the odometry
//     samples of the last output_delay_s (their poses); the inputs are fused
//     at once, reports are not delayed. Output latency: output_delay_s plus
//     one odometry period; the estimate's stamp is the sample's.
//   - Staleness: no odometry has arrived for more than odom_timeout_s of
//     clock: the estimate is the last one, flagged stale, its covariance grown
//     as if the robot moved at stale_odom_speed_mps / stale_odom_yaw_rate_rad_s
//     since; map -> odom is to be withheld (Estimate is still given).
//   - Faults: an ekf covariance that is not finite and positive definite is a
//     fault: the estimate is withheld and status().fault says why; never
//     replaced. Seed and odometry modes estimate no covariance: their
//     estimate carries the nominal one of OnlineOptions.
//   - Images per camera: a stamp equal to the previous one, or closer than
//     1 / max_image_rate_hz, is dropped before detection (a flooding driver);
//     an older one (out of order) is used. Admitted images are fused in
//     admission (arrival) order: a camera whose detection finished first
//     waits for the earlier images of the others (at most 1 s, then it goes
//     ahead and status().order_timeouts counts it).
//   - The operator's pose: a covariance that is not finite and positive is
//     taken as the ekf's initial uncertainty (rviz sends a fixed one); its
//     stamp is clamped to the newest odometry.
//   - Intrinsics from messages (wait_for_intrinsics): nothing is fused until
//     every camera's model was given; a changed model rebuilds the localizer,
//     keeping the pose.
//
// Thread safety: every method may be called from any thread. addImage of
// different cameras run their detection in parallel; the fusion steps are
// serialized (one mutex). Calls for one camera must not overlap.
#pragma once

#include <chrono>
#include <condition_variable>
#include <memory>
#include <mutex>
#include <optional>
#include <set>
#include <string>
#include <vector>

#include "visualloc/localizer/localizer.h"

namespace visualloc {

class CameraDetector;

enum class OdometryOutcome {
  kAccepted,
  kDuplicate,   // same stamp as the newest: skipped silently
  kInPast,      // older than the newest by less than time_jump_reset_s: rejected
  kNonFinite,   // rejected
  kZeroStamp,   // rejected
  kReset,       // older by more than time_jump_reset_s: everything was reset, then the sample accepted
  kNoLocalizer, // waiting for intrinsics: not used
};
const char* odometryOutcomeName(OdometryOutcome o);

// Whether an image is worth detecting (admitImage).
enum class ImageAdmission { kAdmit, kLate, kTooSoon };

// An admitted image's place in the arrival order: images are fused in the
// order they were admitted, whichever camera's detection finishes first, so
// that parallel detection gives the serialized result.
struct ImageTicket {
  ImageAdmission admission = ImageAdmission::kAdmit;
  long id = 0;          // > 0 when admitted (kAdmit, kLate); 0: dropped (kTooSoon)
  TimeNs stamp_ns = 0;
  int camera_index = 0;
};

// An estimate as the online loop publishes it.
struct OnlineEstimate {
  Estimate estimate;
  bool stale = false;      // no odometry for odom_timeout_s: last estimate, covariance grown
  double stale_s = 0.0;    // clock time since the last odometry arrived [s] when stale, else 0
  // While stale the velocity is unknown: taken as zero with the variance of
  // the assumed top speeds, (vx, vy, yaw rate) in the base frame [m^2/s^2,
  // rad^2/s^2]; zero when not stale (the odometry's own twist applies).
  Cov3 stale_velocity_covariance = Cov3::Zero();
};

struct OnlineStatus {
  LocalizerStatus localizer;
  long resets = 0;                // time jumps and explicit resets
  std::string last_reset;         // why the last one
  long images_withheld = 0;       // detected but not fused (gap, ahead, before a reset, no intrinsics)
  long images_too_soon = 0;       // dropped by admitImage (rate, repeated stamp)
  long images_late = 0;           // out of order, used
  long order_timeouts = 0;        // an earlier admitted image never came: fused without it
  long faults = 0;                // estimates withheld for a faulty covariance
  std::string fault;              // the last fault, empty if the newest estimate is sound
  bool waiting_for_intrinsics = false;
  double odometry_stale_s = 0.0;  // as OnlineEstimate::stale_s
  TimeNs odometry_gap_from_ns = 0, odometry_gap_to_ns = 0;  // the last stall of the odometry (stamps)
};

class OnlineLocalizer {
 public:
  // Throws InputError when the options or the rig are unusable (as Localizer).
  OnlineLocalizer(TagMap map, Rig rig, const LocalizerOptions& options);
  ~OnlineLocalizer();
  OnlineLocalizer(const OnlineLocalizer&) = delete;
  OnlineLocalizer& operator=(const OnlineLocalizer&) = delete;

  // Odometry T_odom_base stamped stamp_ns, arriving at clock_ns.
  OdometryOutcome addOdometry(TimeNs stamp_ns, const Pose3& T_odom_base, TimeNs clock_ns);
  // Per camera, in arrival order, before any work is spent on an image
  // stamped stamp_ns. An admitted ticket must be given to addImage /
  // addDetections or to withdraw (a dropped image), else later images wait for it (1 s).
  ImageTicket admitImage(int camera_index, TimeNs stamp_ns);
  void withdraw(const ImageTicket& ticket);
  // Detects (this camera's detector, outside the fusion lock), then fuses
  // (serialized, in admission order), waiting up to max_wait for odometry up
  // to the stamp. The report's `withheld` is set (outcome says why) when the
  // rules above kept it from the filter; its tags are still reported.
  ImageReport addImage(const ImageTicket& ticket, const ImageView& image,
                       std::chrono::duration<double> max_wait = std::chrono::duration<double>(0));
  // The same from detections already made (sightings logs).
  ImageReport addDetections(const ImageTicket& ticket, const std::vector<TagDetection>& detections,
                            std::chrono::duration<double> max_wait = std::chrono::duration<double>(0));
  // admitImage, then the above (a dropped image's report is withheld).
  ImageReport addImage(TimeNs stamp_ns, int camera_index, const ImageView& image,
                       std::chrono::duration<double> max_wait = std::chrono::duration<double>(0));
  ImageReport addDetections(TimeNs stamp_ns, int camera_index, const std::vector<TagDetection>& detections,
                            std::chrono::duration<double> max_wait = std::chrono::duration<double>(0));
  // The operator's pose in the map (see the rules above).
  void setPose(TimeNs stamp_ns, const Pose2& T_map_base, const Cov3& covariance);
  // A camera's intrinsics from a message (wait_for_intrinsics). Throws InputError on a bad index.
  void setCameraModel(int camera_index, const CameraModel& model);
  // The caller's clock, watched for jumps back; true if it reset.
  bool observeClock(TimeNs clock_ns);
  // Lost again (why: for the status).
  void reset(const std::string& why);

  // The estimate at clock_ns; nullopt while lost or when its covariance is
  // faulty. With output_delay_s > 0, the newest published one (see the rules).
  std::optional<OnlineEstimate> estimate(TimeNs clock_ns) const;
  // Publishes every odometry sample held by output_delay_s (the end of a
  // replay) and returns their estimates, oldest first (as estimate() would
  // have given each; faulty ones left out).
  std::vector<OnlineEstimate> flushOutput(TimeNs clock_ns);
  OnlineStatus status(TimeNs clock_ns) const;
  // The rig in use (with the intrinsics given by setCameraModel).
  Rig rig() const;
  const TagMap& map() const { return map_; }
  const LocalizerOptions& options() const { return options_; }

 private:
  struct Camera;
  ImageReport fuse(long generation, const ImageTicket& ticket, const std::vector<TagDetection>& detections,
                   std::chrono::duration<double> max_wait, ImageReport detected);
  void finishLocked(long ticket_id);
  void resetLocked(const std::string& why);
  void buildLocked();
  std::optional<OnlineEstimate> estimateLocked(TimeNs clock_ns) const;
  double staleLocked(TimeNs clock_ns) const;

  const TagMap map_;
  const LocalizerOptions options_;
  LocalizerOptions detector_options_;  // guided.max_range_m = measurement.max_range_m, as Localizer
  mutable std::mutex mutex_;          // everything below but the cameras' detectors
  std::condition_variable odometry_cv_;
  Rig rig_;
  std::vector<bool> have_model_;
  std::unique_ptr<Localizer> localizer_;  // null while waiting for intrinsics
  long generation_ = 0;
  TimeNs newest_odom_ns_ = 0;
  bool have_odom_ = false;
  TimeNs last_odom_clock_ns_ = 0;
  TimeNs last_clock_ns_ = 0;
  bool have_clock_ = false;
  mutable OnlineStatus status_;
  long next_ticket_ = 1;
  std::set<long> pending_;             // admitted tickets not yet fused or withdrawn
  long images_rejected_ = 0;           // bad images (not counted by the Localizer, which never saw them)
  std::vector<std::unique_ptr<Camera>> cameras_;
};

}  // namespace visualloc
