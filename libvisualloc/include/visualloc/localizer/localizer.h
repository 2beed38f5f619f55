// The localizer: what the node and `visualloc localize` run.
//
//   images (N cameras) --detect--> corners --measure--> T_map_base (+ cov) --+
//   odometry T_odom_base -------------------------------------------------> fuse --> estimate
//
// Feed it odometry and images (or detections) as they arrive, in arrival
// order; image stamps may lag odometry and arrive out of order. It never
// throws on per-message problems: they are reported in the returned results
// and in the counters of status(). Single-threaded: OnlineLocalizer
// (localizer/online_localizer.h) serialises the calls and adds the online
// rules (gaps, staleness, time jumps); the node and `visualloc localize` use that.
// Each fusion mode (FusionMode) is one class behind it (src/localizer/fusion_modes.h).
#pragma once

#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "visualloc/camera/rig.h"
#include "visualloc/core/covariance.h"
#include "visualloc/core/image_view.h"
#include "visualloc/core/time.h"
#include "visualloc/detection/guided_detector.h"
#include "visualloc/detection/tag_detector.h"
#include "visualloc/fusion/ekf_filter.h"
#include "visualloc/fusion/seed_fusion.h"
#include "visualloc/localizer/report_outcomes.h"
#include "visualloc/map/tag_map.h"
#include "visualloc/pose/joint_pose.h"

namespace visualloc {

enum class FusionMode { kEkf, kSeed, kOdometry };
// "ekf" | "seed" | "odometry"; false on an unknown name.
bool parseFusionMode(const std::string& name, FusionMode* mode);
const char* fusionModeName(FusionMode m);

// The online loop's rules (localizer/online_localizer.h): what is fused
// and published between messages. Stamps and the caller's clock in seconds.
struct OnlineOptions {
  double odom_timeout_s = 0.5;     // odometry older than this (clock) is stale; a longer stall (stamps) is a gap [s]
  double max_image_ahead_s = 0.1;  // an image this much newer than the newest odometry is not fused [s]
  double time_jump_reset_s = 1.0;  // the clock or odometry stamps going back by more: reset [s]
  // Stale odometry: the covariance grows as if the robot moved at up to these rates [m/s, rad/s].
  double stale_odom_speed_mps = 1.5;
  double stale_odom_yaw_rate_rad_s = 1.0;
  // Per camera, by stamp: images closer to the previous are dropped (0: off) [Hz].
  double max_image_rate_hz = 60.0;
  // Seed and odometry modes estimate no covariance: the estimate carries this
  // nominal one (1 sigma, m and rad), never zeros.
  double nominal_sigma_m = 0.1;
  double nominal_sigma_rad = 0.05;
  // Intrinsics come from messages (CameraInfo): nothing is fused before every camera's.
  bool wait_for_intrinsics = false;
  // ekf: the estimate for an odometry sample stamped t is published once
  // odometry stamped t + output_delay_s has arrived (or, OnlineLocalizer, no
  // odometry came for that long of clock: all held samples go out), and is
  // then the filter's state at t with every image stamped <= t fused that
  // arrived by then (EkfFilter::stateAt). So the published estimates are a
  // function of the data, not of when images arrive, for images arriving up
  // to output_delay_s after their stamp (detection included); a later one is
  // still fused, for the estimates after it, and counted
  // (LocalizerStatus::images_after_output). Output latency: output_delay_s
  // plus one odometry period. 0: publish at each sample the state as it is
  // then (an image arriving after the next sample is missing from that
  // sample's estimate: the estimates then depend on the images' latency,
  // 1.6 mm RMS between 0 and 20 ms, 2.8 mm between 0 and 60 ms on a 20 s
  // warehouse_loop). 0.1 s covers a robot's 40-100 ms image latency.
  // [s], < ekf.history_s
  double output_delay_s = 0.1;
};

struct LocalizerOptions {
  FusionMode mode = FusionMode::kEkf;
  // The published pose (ekf) follows the filter, but a correction (tags
  // seen again after a long stretch) is spread out at no more than this
  // speed instead of jumping; the part not yet applied is added to the
  // reported covariance. The first fix, the operator's pose and large
  // relocalizations apply at once. <= 0: publish the filter state as it is.
  double max_correction_speed_mps = 0.5;
  double max_correction_rate_rad_s = 0.1;
  double max_smoothed_relocalization_m = 1.0;  // larger relocalizations apply at once
  // ekf: a fix from tags alone (the first one, and after each relocalization)
  // is published only once the filter's position sigma, sqrt(var x + var y),
  // is at most this [m]: a lone far tag (a fisheye's edge) gives a fix
  // 10-30 cm off with a sigma to match, and a robot must not drive on it.
  // Until then estimate() is nullopt (lost). So is an operator's pose given
  // with a larger sigma (a rough "about here", EkfOptions::init_sigma_m):
  // it is a prior until the tags confirm it. <= 0: publish at once.
  double first_fix_max_sigma_m = 0.05;
  DetectorOptions detector;
  // addImage: whole frames (full: at detector.decimate; d2: at decimate 2) or
  // guided (detection/guided_detector.h) by the filter's prediction at the
  // image stamp. Guided needs the ekf's covariance: in seed and odometry
  // modes it searches whole frames. guided.max_range_m is replaced by
  // measurement.max_range_m (tags farther are not used anyway).
  DetectionMode detection = DetectionMode::kGuided;
  GuidedDetectionOptions guided;
  JointPoseOptions measurement;
  EkfOptions ekf;
  SeedOptions seed;
  OnlineOptions online;
};

// What became of one tag of one image.
struct TagReport {
  std::string family;
  int id = 0;
  TagCornersPx corners_px;
  bool accepted = false;
  TagReason reason = TagReason::kUsed;
  std::string reason_detail;   // with kWithheld: why the image was (its outcome's text)
  std::string reasonText() const { return visualloc::reasonText(reason, reason_detail); }
  double residual_rms_px = 0.0;
  double distance_m = 0.0;
  Pose3 T_camera_tag = Pose3::Identity();
};

// What became of one image.
struct ImageReport {
  TimeNs stamp_ns = 0;
  int camera_index = 0;
  std::vector<TagReport> tags;
  bool measured = false;        // a joint pose could be solved
  bool applied = false;         // the filter took it
  ImageOutcome outcome = ImageOutcome::kNotProcessed;
  std::string outcome_detail;   // what the name alone does not say (the bad image's fault, why not fused, ...)
  std::string outcomeText() const { return visualloc::outcomeText(outcome, outcome_detail); }
  bool bad_image = false;       // addImage: the image itself was unusable (size, channels); outcome says why
  bool withheld = false;        // OnlineLocalizer: detected but kept from the filter; outcome says why
  Pose2 measurement;
  Cov3 measurement_covariance = Cov3::Zero();
  double detect_ms = 0.0, measure_ms = 0.0, fuse_ms = 0.0;  // thread CPU time per stage
  // addImage: what the detector searched (guided: the regions' share of the pixels).
  bool full_frame = true;
  double searched_fraction = 1.0;
  std::string search;  // why this search: GuidedFrameInfo::why, or "full" / "d2"
};

struct Estimate {
  TimeNs stamp_ns = 0;          // the newest odometry stamp
  Pose3 T_map_base = Pose3::Identity();
  Cov3 covariance = Cov3::Identity();  // (x, y, yaw); seed/odometry modes: not estimated (zero)
  Pose3 T_map_odom = Pose3::Identity();  // REP-105: T_map_base * inv(T_odom_base)
  int tags_used = 0;            // by the last applied measurement
};

struct LocalizerStatus {
  bool initialized = false;
  long images = 0, images_with_tags = 0, measurements_applied = 0, measurements_rejected = 0;
  long tags_seen = 0, tags_rejected = 0, relocalizations = 0, dropped_too_old = 0;
  long odometry_rejected = 0;   // non-finite or out-of-order samples
  long images_rejected = 0;     // addImage: unusable images (ImageReport::bad_image), not counted in `images`
  // ekf with OnlineOptions::output_delay_s > 0: images fused after the
  // estimate at their stamp was published (they arrived later than the delay).
  long images_after_output = 0;
  // Mapped tags that repeatedly disagree with the others (moved since the map
  // was made?): "family:id", with how often they were rejected as outliers.
  std::vector<std::pair<std::string, int>> suspicious_tags;
};

class Localizer {
 public:
  // Throws InputError if the options or the rig are unusable.
  Localizer(TagMap map, Rig rig, const LocalizerOptions& options);
  ~Localizer();

  void addOdometry(TimeNs stamp_ns, const Pose3& T_odom_base);
  // stamp_ns is the camera's stamp; the image is fused at the capture time on
  // the odometry clock, stamp_ns + the camera's RigCamera::time_offset_s
  // (rig.yaml, `visualloc calibrate --estimate-time-offset`). Reports keep stamp_ns.
  ImageReport addDetections(TimeNs stamp_ns, int camera_index, const std::vector<TagDetection>& detections);
  // Detects (one detector per camera), then addDetections. A bad image (empty,
  // wrong channels) yields a report whose outcome names the problem.
  ImageReport addImage(TimeNs stamp_ns, int camera_index, const ImageView& image);
  // The operator's pose (initial_pose.csv, rviz's "2D Pose Estimate").
  void setPose(TimeNs stamp_ns, const Pose2& T_map_base, const Cov3& covariance);

  // Nullopt while lost (no estimate written before the localizer has one).
  // With OnlineOptions::output_delay_s > 0 (ekf): the newest published one,
  // stamped output_delay_s or more before the newest odometry.
  std::optional<Estimate> estimate() const;
  // output_delay_s > 0: publishes every odometry sample still held (the
  // odometry stopped, or the end of a replay) and returns their estimates
  // (oldest first; none while lost); estimate() is then the newest.
  std::vector<Estimate> flushOutput();
  // The filter's pose at stamp_ns (an image's) with its uncertainty, for a
  // guided search; nullopt while lost and in seed / odometry modes (no covariance).
  std::optional<GuidedPrior> predict(TimeNs stamp_ns) const;
  LocalizerStatus status() const;

  const TagMap& map() const { return map_; }
  const Rig& rig() const { return rig_; }
  const LocalizerOptions& options() const { return options_; }

 private:
  // stamp_ns + the camera's time offset (camera_index valid).
  TimeNs captureStamp(int camera_index, TimeNs stamp_ns) const;
  struct Impl;
  TagMap map_;
  Rig rig_;
  LocalizerOptions options_;
  std::unique_ptr<Impl> impl_;
};

}  // namespace visualloc
