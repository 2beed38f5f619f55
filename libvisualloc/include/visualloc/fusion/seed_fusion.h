// Mode `seed`: the 2015 thesis algorithm, faithful to it (doc/seed.md), kept as
// the baseline every figure is compared with.
//   per tag:  robot = T_map_tag * inv(T_camera_tag) * inv(T_base_camera)
//             (T_camera_tag: the better-fitting IPPE solution, as solvePnP gave)
//   weights:  camera-to-tag distance in [0, r1) -> w_near, [r1, r2) -> w_mid,
//             >= r2 -> w_far
//   disk:     a per-tag estimate farther than disk_radius_m or disk_angle_rad
//             from the previous estimate is dropped (not while there is none)
//   mean:     x, y weighted mean; yaw = atan2(sum w sin, sum w cos); the
//             result's weight is the max weight
//   odometry: est_odom(t) = final(t-1) (+) odometry increment in the robot
//             frame; its weight is 0 when the visual result came from the near
//             range, else odom_weight; then the same weighted mean of the two
//   no tags:  the output follows odometry alone.
#pragma once

#include <optional>
#include <vector>

#include "visualloc/core/time.h"
#include "visualloc/core/transform.h"

namespace visualloc {

struct SeedOptions {
  double range_near_m = 1.0;  // [0, 1) m
  double range_mid_m = 2.0;   // [1, 2) m; beyond: far
  double w_near = 3.0;
  double w_mid = 2.0;
  double w_far = 1.0;
  double disk_radius_m = 3.0;
  double disk_angle_rad = 30.0 * M_PI / 180.0;
  double odom_weight = 1.5;
};

struct SeedTagEstimate {
  Pose2 T_map_base;
  double distance_m = 0.0;  // camera to tag
};

class SeedFusion {
 public:
  explicit SeedFusion(const SeedOptions& options = {});

  void setPose(const Pose2& p);
  // Odometry sample (T_odom_base); moves the estimate by the increment.
  void addOdometry(TimeNs stamp_ns, const Pose3& T_odom_base);
  // The per-tag estimates of one cycle; returns how many passed the disk.
  int addVisual(const std::vector<SeedTagEstimate>& estimates);

  bool initialized() const { return estimate_.has_value(); }
  std::optional<Pose2> estimate() const { return estimate_; }
  double weightFor(double distance_m) const;

 private:
  SeedOptions o_;
  std::optional<Pose2> estimate_;
  std::optional<Pose2> last_odom_;
};

}  // namespace visualloc
