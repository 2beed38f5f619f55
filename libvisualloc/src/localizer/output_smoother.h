// The ekf mode's published pose (LocalizerOptions: max_correction_*,
// max_smoothed_relocalization_m, first_fix_max_sigma_m): it follows the
// filter, but once the filter has converged a correction (tags seen again
// after a long stretch) is spread out at no more than max_correction_speed_mps
// / max_correction_rate_rad_s of odometry-stamp time instead of jumping; the
// part not yet applied is added to the reported covariance. Taken at once:
// the first pose, the operator's poses, relocalizations farther than
// max_smoothed_relocalization_m (a kidnapped robot), anything while not
// converged (position sigma >= 0.1 m per axis). A fix from tags (the first
// one, after each relocalization) is withheld (estimate() nullopt) until the
// filter's position sigma sqrt(var x + var y) is <= first_fix_max_sigma_m;
// so is an operator's pose given with a larger sigma.
//
// Units: metres, radians, stamps in ns; poses T_map_base, odometry T_odom_base
// (planar). Failure modes: none (a lost filter, s = nullopt, resets it).
#pragma once

#include <optional>

#include "visualloc/fusion/ekf_filter.h"
#include "visualloc/localizer/localizer.h"

namespace visualloc {

class OutputSmoother {
 public:
  explicit OutputSmoother(const LocalizerOptions& options);

  // The filter state s at the odometry sample (stamp_ns, odom), which
  // includes `relocalizations` relocalizations and `operator_poses` operator
  // poses (counts since the start): the published pose moves on.
  void update(TimeNs stamp_ns, const Pose2& odom, const std::optional<EkfState>& s, long relocalizations,
              long operator_poses);
  // The filter (re)initialized from tags in state s: published once sure enough.
  void startFixFromTags(const std::optional<EkfState>& s);
  // The operator gave a pose with this covariance (a rough one is a prior, not a fix).
  void operatorPose(const Cov3& covariance);
  // What is published for the sample (stamp_ns, odom) with filter state s:
  // the published pose, covariance s->P plus the correction not yet applied;
  // nullopt while lost or not yet sure enough.
  std::optional<Estimate> estimate(TimeNs stamp_ns, const Pose2& odom, const std::optional<EkfState>& s,
                                   int tags_used) const;

 private:
  double max_speed_mps_, max_rate_rad_s_, max_smoothed_m_, first_fix_max_sigma_m_;
  std::optional<Pose2> published_;
  Pose2 published_odom_;
  TimeNs published_stamp_ = 0;
  long published_resets_ = -1;  // relocalizations + operator poses when last updated
  long published_operator_ = 0;
  bool converged_ = false, converged_before_ = false;  // sigma < 0.1 m per axis since the last snap
  bool fix_confirmed_ = false;
};

}  // namespace visualloc
