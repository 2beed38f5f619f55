// The random-walk noise of wheel odometry: the one model the simulator
// (sim/odometry_simulator.h), the EKF (fusion/ekf_filter.h) and the
// calibration's odometry links (calibration/extrinsic_calibration.h) use.
//
// The maths: the standard odometry motion model (the "alpha" model of
// probabilistic robotics). An increment that drives a distance d [m] (the
// chord) and turns by an angle theta [rad] carries independent errors in its
// distance and its heading, each a random walk (encoder errors add up step by
// step, so VARIANCES, not standard deviations, grow linearly):
//   var(distance) = a1^2 |d| + a2^2 |theta|
//   var(heading)  = a3^2 |theta| + a4^2 |d|
// a1 distance per sqrt(m): wheel radius noise, tyre compression;
// a2 distance per sqrt(rad): a turn drags the wheels (the base's origin
//    moves a little while it turns on the spot);
// a3 heading per sqrt(rad): wheel base noise, skid in turns;
// a4 heading per sqrt(m): "rotation from translation", wheel slip and floor
//    joints turn the base while it drives straight. Leaving it out makes an
//    odometry far too confident about straight runs.
// The systematic errors (distance scale, turn scale, yaw drift per metre)
// are not noise: the EKF and the calibration estimate them as states.
//
// Defaults: a warehouse AGV's wheel odometry on a smooth concrete floor
// (1 cm after 1 m, 0.05 deg of heading after 1 m straight, 0.32 deg after a
// full radian of turn; the EKF's tuning, fusion/ekf_filter.h). A model that
// is too small makes the odometry over-confident, one too large wastes some
// of its information: on a floor with joints a4 is several times larger;
// `visualloc calibrate` estimates all four terms from a drive.
#pragma once

#include <cmath>

namespace visualloc {

struct OdometryNoiseModel {
  double distance_m_per_sqrt_m = 0.010;    // a1 [m / sqrt(m driven)]
  double distance_m_per_sqrt_rad = 0.002;  // a2 [m / sqrt(rad turned)]
  double heading_rad_per_sqrt_rad = 0.0055;  // a3 [rad / sqrt(rad turned)]
  double heading_rad_per_sqrt_m = 0.0009;  // a4 [rad / sqrt(m driven)]
};

// Variances of one increment's errors: along its chord [m^2] and of its
// heading [rad^2].
struct OdometryIncrementVariance {
  double distance_m2 = 0.0;
  double heading_rad2 = 0.0;
};

// The increment's variances for a chord of distance_m and a turn of
// turn_rad (signs ignored).
inline OdometryIncrementVariance odometryIncrementVariance(const OdometryNoiseModel& n, double distance_m,
                                                           double turn_rad) {
  const double d = std::fabs(distance_m), th = std::fabs(turn_rad);
  OdometryIncrementVariance v;
  v.distance_m2 = n.distance_m_per_sqrt_m * n.distance_m_per_sqrt_m * d +
                  n.distance_m_per_sqrt_rad * n.distance_m_per_sqrt_rad * th;
  v.heading_rad2 = n.heading_rad_per_sqrt_rad * n.heading_rad_per_sqrt_rad * th +
                   n.heading_rad_per_sqrt_m * n.heading_rad_per_sqrt_m * d;
  return v;
}

// True when every term is finite and >= 0.
inline bool validOdometryNoise(const OdometryNoiseModel& n) {
  for (double v : {n.distance_m_per_sqrt_m, n.distance_m_per_sqrt_rad, n.heading_rad_per_sqrt_rad,
                   n.heading_rad_per_sqrt_m})
    if (!(v >= 0.0) || !std::isfinite(v)) return false;
  return true;
}

}  // namespace visualloc
