// Internal: the odometry links of the extrinsic calibration, increments
// between consecutive frames with the covariance of a random-walk odometry
// (CalibrationOptions: variance linear in the distance and the angle of
// every odometry step), propagated through the steps of the increment: a
// heading error made while turning on the spot moves what is driven after
// it sideways, in proportion to that distance.
#pragma once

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
// (forward / sideways along its chord, yaw) carried to the end by the steps
// after it, plus the floors of options.
Eigen::Matrix3d odometryCovariance(const std::vector<Pose3>& steps, const CalibrationOptions& options);

}  // namespace visualloc::calib
