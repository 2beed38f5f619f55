// What became of a tag and of an image (TagReport::reason,
// ImageReport::outcome, localizer/localizer.h): enums, one name each, the
// text ~detections, the debug image, the diagnostics and the CLI print.
#pragma once

#include <string>

#include "visualloc/fusion/ekf_filter.h"
#include "visualloc/pose/joint_pose.h"

namespace visualloc {

// One tag of one image.
enum class TagReason {
  kUsed,            // in the measurement
  kNotInMap,        // id not in the map
  kNoPose,          // no pose from its corners
  kImplausible,     // its centre far off its mapped height
  kOutlierCluster,  // disagrees with the other tags
  kHighResidual,    // its residual stayed high in the joint solve
  kTooFar,          // beyond JointPoseOptions::max_range_m
  kGated,           // in a measurement the filter gated out
  kWithheld,        // the image was kept from the filter (OnlineLocalizer: see the image's outcome)
};
// The joint pose's verdict names (tagVerdictName: "used", "not_in_map",
// "no_pose", "implausible", "outlier", "high_residual", "too_far"), "gated", "withheld".
const char* tagReasonName(TagReason r);
TagReason tagReasonOf(TagVerdict v);

// One image.
enum class ImageOutcome {
  kNotProcessed,          // nothing done yet (a default report)
  // What the filter did with its measurement (MeasurementOutcome):
  kApplied,
  kGated,
  kInitialized,
  kRelocalized,
  kTooOld,
  kIgnoredLost,
  // Why nothing reached the filter:
  kNoTags,                // no tag detected
  kNoMeasurement,         // tags, but no pose from them
  kOdometryMode,          // fusion mode odometry: tags not fused
  kDiskRejected,          // seed: every per-tag pose outside the thesis' disk
  kBadImage,              // the image itself is unusable (size, channels, encoding): detail says why
  kUnknownCamera,         // no such camera index: detail names it
  kWaitingForIntrinsics,  // the camera's intrinsics (CameraInfo) not known yet
  kDropped,               // OnlineLocalizer: not processed (too soon after the previous image, or before a reset)
  kNotFused,              // OnlineLocalizer: detected, kept from the filter (odometry missing, gap, ahead)
  kFailed,                // an exception while processing it (the node): detail says what
};
// "not_processed", "applied", "gated", "initialized", "relocalized",
// "too_old", "ignored_lost", "no_tags", "no_measurement", "odometry_mode",
// "disk_rejected", "bad_image", "unknown camera index", "waiting for
// intrinsics", "dropped", "not fused", "failed".
const char* imageOutcomeName(ImageOutcome o);
ImageOutcome imageOutcomeOf(MeasurementOutcome o);

// "name" or "name: detail".
std::string outcomeText(ImageOutcome o, const std::string& detail);
std::string reasonText(TagReason r, const std::string& detail);

}  // namespace visualloc
