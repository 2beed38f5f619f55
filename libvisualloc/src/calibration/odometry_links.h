// Internal: the odometry links of the extrinsic calibration, increments
// between consecutive frames with the covariance of a random-walk odometry
// (CalibrationOptions, core/odometry_noise.h: variance linear in the
// distance and the angle of every odometry step), propagated through the steps of the increment: a
// heading error made while turning on the spot moves what is driven after
// it sideways, in proportion to that distance.
#pragma once

#include <array>
#include <vector>

#include <Eigen/Core>

#include "calibration/calibration_state.h"
#include "visualloc/calibration/extrinsic_calibration.h"

namespace visualloc::calib {

// Links between consecutive frames (stamp order) whose odometry could be
// interpolated without a gap longer than options.max_odometry_gap_s.
std::vector<OdometryLink> buildOdometryLinks(const std::vector<Frame>& frames,
                                             const std::vector<StampedPose>& odometry,
                                             const CalibrationOptions& options);

// Covariance of the planar error (x, y [m], yaw [rad]) of the composition of
// `steps`, expressed in the frame at its end: each step adds its own noise
// (forward / sideways along its chord, yaw: the four-term model of
// core/odometry_noise.h plus the sideways term) carried to the end by the
// steps after it, plus the floors of options.
Eigen::Matrix3d odometryCovariance(const std::vector<Pose3>& steps, const CalibrationOptions& options);

// The same covariance split by noise term, for estimating the terms from
// residuals: odometryCovariance = sum of the kOdomTerms parts.
enum OdometryTerm {
  kTermFloor = 0,         // the three floors (min_sigma_m, min_lateral_sigma_m, min_sigma_rad)
  kTermDistPerM,          // a1, odom_sigma_per_sqrt_m
  kTermDistPerRad,        // a2, odom_sigma_m_per_sqrt_rad
  kTermLateralPerM,       // odom_lateral_sigma_per_sqrt_m
  kTermHeadingPerRad,     // a3, odom_sigma_rad_per_sqrt_rad
  kTermHeadingPerM,       // a4, odom_sigma_rad_per_sqrt_m
  kOdomTerms
};
std::array<Eigen::Matrix3d, kOdomTerms> odometryCovarianceTerms(const std::vector<Pose3>& steps,
                                                               const CalibrationOptions& options);

}  // namespace visualloc::calib
