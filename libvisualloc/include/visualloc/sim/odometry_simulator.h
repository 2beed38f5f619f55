// Wheel odometry of a planar AGV with the errors real encoders have
// (scenario.h, OdometryNoiseSpec): a scale error of the distance, a turn
// scale error, a yaw drift that grows with the distance driven, and the
// four-term random walk of core/odometry_noise.h.
//
// Each step takes the true motion of base_link between two odometry stamps,
// as the increment T_base(k-1)_base(k) (a Pose2: chord dx, dy [m], dyaw
// [rad]), and returns T_odom_base at stamp k. The odom frame is where
// odometry started (identity at the first stamp). Deterministic for a seed.
#pragma once

#include <cstdint>
#include <random>

#include "visualloc/core/transform.h"
#include "visualloc/sim/scenario.h"

namespace visualloc {

class OdometrySimulator {
 public:
  OdometrySimulator(const OdometryNoiseSpec& noise, std::uint64_t seed);

  // Advances by one true increment; returns the new T_odom_base. The chord
  // length ds = |(dx, dy)| (signed by dx) and dyaw are corrupted as in
  // scenario.h and integrated at the mid-step heading, so that without noise
  // the truth is reproduced exactly.
  const Pose2& step(const Pose2& true_increment);
  const Pose2& pose() const { return pose_; }

 private:
  OdometryNoiseSpec noise_;
  OdometryNoiseModel model_;  // noise_'s random walk
  std::mt19937_64 rng_;
  Pose2 pose_;
};

}  // namespace visualloc
