// Internal: a better starting T_base_camera from odometry (hand-eye).
//
// Why: with odometry and unsynchronised cameras every frame is placed by its
// own camera, through that camera's initial extrinsic. Centimetres and
// degrees of error there make consecutive frames of different cameras
// disagree by decimetres, which the millimetre-tight odometry links then
// have to undo: a long, stiff path for the joint solver. Solving each
// camera's extrinsic from its own motion first removes most of it.
//
// The maths (X = T_base_camera): between two frames i, j of one camera,
// vision gives the camera motion A = inv(T_map_camera_i) T_map_camera_j and
// odometry the base motion B = inv(T_odom_base_i) T_odom_base_j, corrected
// for the odometry bias [s, b, k] (cost_functions.h). Then B X = X A;
// residual = [t(E) / sigma_m, Log(R(E)) / sigma_rad], E = inv(B X) X A,
// under a Cauchy loss, with a weak prior holding X near its start (planar
// motion leaves X's height free) and the bias near [1, 0, 1].
#pragma once

#include <vector>

#include "visualloc/calibration/extrinsic_calibration.h"
#include "visualloc/core/stamped_pose.h"

namespace visualloc::calib {

struct HandEyeResult {
  bool solved = false;
  Pose3 T_base_camera = Pose3::Identity();
  double odometry_bias[3] = {1.0, 0.0, 1.0};
  int pairs = 0;               // motion pairs used
  double median_error_m = 0.0;  // median translation misfit of the pairs at the solution
};

// camera_poses: T_map_camera of the frames that the camera itself placed,
// in stamp order. Pairs are frames 0.5 .. 3 s apart with odometry between
// them (options.max_odometry_gap_s). Not solved with fewer than 10 pairs.
HandEyeResult handEyeFromOdometry(const std::vector<StampedPose>& camera_poses,
                                  const std::vector<StampedPose>& odometry, const Pose3& T_base_camera_start,
                                  const CalibrationOptions& options);

}  // namespace visualloc::calib
