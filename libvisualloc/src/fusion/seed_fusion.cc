#include "visualloc/fusion/seed_fusion.h"

#include <algorithm>
#include <cmath>

namespace visualloc {

SeedFusion::SeedFusion(const SeedOptions& options) : o_(options) {}

void SeedFusion::setPose(const Pose2& p) { estimate_ = p; }

double SeedFusion::weightFor(double distance_m) const {
  if (distance_m < o_.range_near_m) return o_.w_near;
  if (distance_m < o_.range_mid_m) return o_.w_mid;
  return o_.w_far;
}

void SeedFusion::addOdometry(TimeNs /*stamp_ns*/, const Pose3& T_odom_base) {
  const Pose2 odom = toPose2(T_odom_base);
  // estimate_odom(t) = final(t-1) composed with the increment in the robot frame.
  if (last_odom_ && estimate_) estimate_ = compose(*estimate_, between(*last_odom_, odom));
  last_odom_ = odom;
}

namespace {

// The thesis's weighted mean: x, y linear, yaw circular; the weight of the
// result is the largest weight.
struct Weighted {
  Pose2 pose;
  double w = 0.0;
};

Weighted weightedMean(const std::vector<Weighted>& items) {
  double sw = 0, sx = 0, sy = 0, ss = 0, sc = 0, wmax = 0;
  for (const auto& it : items) {
    sw += it.w;
    sx += it.w * it.pose.x;
    sy += it.w * it.pose.y;
    ss += it.w * std::sin(it.pose.yaw);
    sc += it.w * std::cos(it.pose.yaw);
    wmax = std::max(wmax, it.w);
  }
  return Weighted{Pose2{sx / sw, sy / sw, std::atan2(ss, sc)}, wmax};
}

}  // namespace

int SeedFusion::addVisual(const std::vector<SeedTagEstimate>& estimates) {
  // outsidersFilter: the disk around the previous estimate.
  std::vector<Weighted> kept;
  for (const auto& e : estimates) {
    if (estimate_) {
      // The thesis's angular difference, folded into [0, pi].
      double diff = e.T_map_base.yaw - estimate_->yaw;
      if (diff < 0) diff += 2 * M_PI;
      if (diff > M_PI) diff = 2 * M_PI - diff;
      const double dist = std::hypot(e.T_map_base.x - estimate_->x, e.T_map_base.y - estimate_->y);
      if (diff > o_.disk_angle_rad || dist > o_.disk_radius_m) continue;
    }
    kept.push_back(Weighted{e.T_map_base, weightFor(e.distance_m)});
  }
  if (kept.empty()) return 0;
  const Weighted visual = weightedMean(kept);
  if (!estimate_) {
    estimate_ = visual.pose;
    return static_cast<int>(kept.size());
  }
  // Odometry's weight: none when the visual result came from the near range.
  const double w_odom = visual.w >= o_.w_near ? 0.0 : o_.odom_weight;
  estimate_ = weightedMean({visual, Weighted{*estimate_, w_odom}}).pose;
  return static_cast<int>(kept.size());
}

}  // namespace visualloc
