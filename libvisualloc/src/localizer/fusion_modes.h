// One fusion mode behind the Localizer (LocalizerOptions::mode), one class
// each: what an odometry sample, an operator's pose and one image's tags do
// to the estimate. The Localizer (localizer.h) does what all share: input
// checks (finite, increasing odometry; camera index), capture stamps,
// detection, the counters of images and tags seen; a mode fills the image's
// report (each tag's verdict, outcome, measured / applied, measure and fuse
// costs) and counts its measurements in the shared LocalizerStatus.
//
//   ekf       the filter (fusion/ekf_filter.h), the published pose
//             (output_smoother.h), the output delay (OnlineOptions::output_delay_s),
//             the suspicious-tag tracker (suspicious_tags.h): ekf_mode.cc
//   seed      the 2015 thesis (fusion/seed_fusion.h): one pose per tag (IPPE)
//   odometry  dead reckoning from the first several-tag measurement (or the operator's pose)
//
// Units: stamps in ns (the odometry clock), metres, radians; poses T_map_base.
#pragma once

#include <memory>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "visualloc/localizer/localizer.h"

namespace visualloc {

// What a mode reads and counts in (owned by the Localizer, outliving the mode).
struct ModeContext {
  const TagMap* map = nullptr;
  const Rig* rig = nullptr;
  const LocalizerOptions* options = nullptr;
  LocalizerStatus* status = nullptr;
};

class ModeFusion {
 public:
  virtual ~ModeFusion() = default;
  // An accepted odometry sample (finite, newer than the last: the Localizer checks).
  virtual void addOdometry(TimeNs stamp_ns, const Pose3& T_odom_base) = 0;
  // The operator's pose at stamp_ns with its covariance.
  virtual void setPose(TimeNs stamp_ns, const Pose2& T_map_base, const Cov3& covariance) = 0;
  // One image's tags (observations[i] is report->tags[i], already filled
  // with family, id and corners), taken at capture_ns on the odometry clock.
  virtual void addObservations(TimeNs capture_ns, int camera_index, const std::vector<TagObservation>& observations,
                               ImageReport* report) = 0;
  // The published estimate; nullopt while lost (the Localizer: before any odometry too).
  virtual std::optional<Estimate> estimate() const = 0;
  // initialized, dropped_too_old, suspicious_tags.
  virtual void fillStatus(LocalizerStatus* status) const = 0;
  // The pose at stamp_ns with its uncertainty for a guided search (ekf only).
  virtual std::optional<GuidedPrior> predict(TimeNs /*stamp_ns*/) const { return std::nullopt; }
  // The estimates still held by output_delay_s (ekf only), published now.
  virtual std::vector<Estimate> flushOutput() { return {}; }
};

std::unique_ptr<ModeFusion> makeModeFusion(const ModeContext& context);
std::unique_ptr<ModeFusion> makeEkfMode(const ModeContext& context);  // ekf_mode.cc

class SuspiciousTags;

// The joint measurement of one image (ekf and odometry modes,
// pose/joint_pose.h) with the prior given: each tag's verdict into the
// report (rejected tags counted in status), the tags seen and rejected
// against the others into `suspicious`; measured / measurement when valid,
// else outcome "no_measurement".
JointPoseResult measureJointly(const ModeContext& context, const std::vector<TagObservation>& observations,
                               const std::optional<std::pair<Pose2, Cov3>>& prior, ImageReport* report,
                               SuspiciousTags* suspicious);

// Stage costs are thread CPU time (threadCpuMs), ms.
double msSince(double t0_ms);

}  // namespace visualloc
