#include "localizer/output_smoother.h"

#include <algorithm>
#include <cmath>

namespace visualloc {
namespace {

// Corrections are spread out only once the filter has been this sure (1 sigma per axis, m).
constexpr double kConvergedSigmaM = 0.1;

// Position sigma [m] of a filter state: sqrt(var x + var y).
double positionSigma(const Cov3& P) { return std::sqrt(std::max(0.0, P(0, 0) + P(1, 1))); }

}  // namespace

OutputSmoother::OutputSmoother(const LocalizerOptions& o)
    : max_speed_mps_(o.max_correction_speed_mps),
      max_rate_rad_s_(o.max_correction_rate_rad_s),
      max_smoothed_m_(o.max_smoothed_relocalization_m),
      first_fix_max_sigma_m_(o.first_fix_max_sigma_m) {}

void OutputSmoother::startFixFromTags(const std::optional<EkfState>& s) {
  fix_confirmed_ = first_fix_max_sigma_m_ <= 0 || (s && positionSigma(s->P) <= first_fix_max_sigma_m_);
}

void OutputSmoother::operatorPose(const Cov3& covariance) {
  fix_confirmed_ = first_fix_max_sigma_m_ <= 0 || positionSigma(covariance) <= first_fix_max_sigma_m_;
}

void OutputSmoother::update(TimeNs stamp_ns, const Pose2& odom, const std::optional<EkfState>& s,
                            long relocalizations, long operator_poses) {
  if (!s) {
    published_.reset();
    fix_confirmed_ = false;
    return;
  }
  // Nothing was published before the fix was confirmed: the first published pose is the filter's.
  const bool unpublished = !fix_confirmed_;
  if (first_fix_max_sigma_m_ <= 0 || positionSigma(s->P) <= first_fix_max_sigma_m_) fix_confirmed_ = true;
  const long resets = relocalizations + operator_poses;
  const double dt = published_ ? std::max(0.0, nsToSeconds(stamp_ns - published_stamp_)) : 0.0;
  // A relocalization by less than max_smoothed_relocalization_m (the filter
  // drifted further than it believed, in a long stretch without tags) is a
  // correction like any other; a larger one (kidnapped robot) and the
  // operator's pose are taken at once.
  bool snap = !published_ || unpublished || max_speed_mps_ <= 0 || operator_poses != published_operator_;
  if (!snap && resets != published_resets_) {
    const Pose2 carried = compose(*published_, between(published_odom_, odom));
    snap = std::hypot(carried.x - s->x.x, carried.y - s->x.y) > max_smoothed_m_ || !converged_before_;
  }
  // Not yet localized (an operator's rough pose, a start): the first fix is taken at once too.
  if (snap) converged_ = false;
  if (std::sqrt(std::max(s->P(0, 0), s->P(1, 1))) < kConvergedSigmaM) converged_ = true;
  if (snap || !converged_before_) {
    published_ = s->x;
  } else {
    // Where the last published pose is now by odometry, and the filter's correction of it.
    const Pose2 carried = compose(*published_, between(published_odom_, odom));
    Pose2 d = between(carried, s->x);
    const double max_t = max_speed_mps_ * dt;
    const double max_r = max_rate_rad_s_ * dt;
    const double t = std::hypot(d.x, d.y);
    if (t > max_t) d.x *= max_t / t, d.y *= max_t / t;
    d.yaw = std::clamp(d.yaw, -max_r, max_r);
    published_ = compose(carried, d);
  }
  converged_before_ = converged_;
  published_operator_ = operator_poses;
  published_odom_ = odom;
  published_stamp_ = stamp_ns;
  published_resets_ = resets;
}

std::optional<Estimate> OutputSmoother::estimate(TimeNs stamp_ns, const Pose2& odom, const std::optional<EkfState>& s,
                                                 int tags_used) const {
  if (!s) return std::nullopt;
  // A fix from tags not yet sure enough to publish (first_fix_max_sigma_m).
  if (first_fix_max_sigma_m_ > 0 && !fix_confirmed_ && positionSigma(s->P) > first_fix_max_sigma_m_)
    return std::nullopt;
  Estimate e;
  e.stamp_ns = stamp_ns;
  e.tags_used = tags_used;
  const Pose2 pose = published_ ? *published_ : s->x;
  // The correction not yet published is error we know of: report it.
  const Eigen::Vector3d off(s->x.x - pose.x, s->x.y - pose.y, wrapAngle(s->x.yaw - pose.yaw));
  e.covariance = s->P + off * off.transpose();
  e.T_map_base = toPose3(pose);
  e.T_map_odom = e.T_map_base * toPose3(odom).inverse();
  return e;
}

}  // namespace visualloc
