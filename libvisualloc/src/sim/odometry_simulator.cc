#include "visualloc/sim/odometry_simulator.h"

#include <cmath>

#include "sim/random.h"

namespace visualloc {

OdometrySimulator::OdometrySimulator(const OdometryNoiseSpec& noise, std::uint64_t seed)
    : noise_(noise), model_(noise.noiseModel()), rng_(seed) {}

const Pose2& OdometrySimulator::step(const Pose2& inc) {
  constexpr double kDeg = M_PI / 180.0;
  const double chord = std::hypot(inc.x, inc.y);
  const double ds = inc.x < 0.0 ? -chord : chord;
  const double dyaw = inc.yaw;
  const double abs_ds = std::fabs(ds), abs_dyaw = std::fabs(dyaw);
  // The random walk of core/odometry_noise.h (the same model the EKF and
  // the calibration weight odometry with).
  const OdometryIncrementVariance var = odometryIncrementVariance(model_, abs_ds, abs_dyaw);
  const double ds_odo = ds * (1.0 + noise_.scale_error) + std::sqrt(var.distance_m2) * sim_internal::gaussian(rng_);
  const double yaw_sigma = std::sqrt(var.heading_rad2);
  const double dyaw_odo = dyaw * (1.0 + noise_.turn_scale_error) + noise_.yaw_drift_deg_per_m * kDeg * abs_ds +
                          yaw_sigma * sim_internal::gaussian(rng_);
  // The chord leaves at the true chord direction, turned by half the yaw
  // error (the mid-step heading): without noise the truth comes back exactly.
  double dir = 0.0;
  if (chord > 1e-12) {
    dir = std::atan2(inc.y, inc.x);
    if (inc.x < 0.0) dir = wrapAngle(dir - M_PI);
    dir += 0.5 * (dyaw_odo - dyaw);
  }
  pose_ = compose(pose_, Pose2{ds_odo * std::cos(dir), ds_odo * std::sin(dir), dyaw_odo});
  return pose_;
}

}  // namespace visualloc
