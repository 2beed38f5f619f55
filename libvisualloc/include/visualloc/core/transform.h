// Rigid transforms and the one place for the quaternion order.
//
// Naming: T_a_b maps points in frame b into frame a (the pose of b in a):
//   p_a = T_a_b * p_b,   T_a_c = T_a_b * T_b_c.
// Files and messages store quaternions as [x, y, z, w]; Eigen's constructor
// takes (w, x, y, z). Convert only through the functions below.
#pragma once

#include <array>

#include <Eigen/Core>
#include <Eigen/Geometry>

namespace visualloc {

using Pose3 = Eigen::Isometry3d;

// [x, y, z, w] (files, ROS messages) <-> Eigen. quaternionFromXyzw does not
// normalize: callers that read user data validate the norm first.
Eigen::Quaterniond quaternionFromXyzw(const std::array<double, 4>& xyzw);
std::array<double, 4> quaternionToXyzw(const Eigen::Quaterniond& q);

// Pose from translation [m] and quaternion [x, y, z, w] (normalized here).
Pose3 makePose(const Eigen::Vector3d& t, const Eigen::Quaterniond& q);
Pose3 makePose(const std::array<double, 3>& t, const std::array<double, 4>& q_xyzw);

// A planar pose of the robot on the floor: x, y [m] in the map (or odom)
// plane, yaw [rad] about +z, in (-pi, pi].
struct Pose2 {
  double x = 0.0;
  double y = 0.0;
  double yaw = 0.0;
};

// Wraps an angle [rad] into (-pi, pi].
double wrapAngle(double a_rad);
// Yaw of a 3-D rotation: the heading of its x axis projected on the xy plane.
double yawOf(const Eigen::Matrix3d& R);
// Planar pose -> 3-D pose at z = 0, roll = pitch = 0; and back (z, roll, pitch dropped).
Pose3 toPose3(const Pose2& p);
Pose2 toPose2(const Pose3& T);
// Planar composition a * b and inverse, same semantics as Pose3.
Pose2 compose(const Pose2& a, const Pose2& b);
Pose2 inverse(const Pose2& a);
// b expressed in a: inverse(a) * b (the increment from a to b, in a's frame).
Pose2 between(const Pose2& a, const Pose2& b);

// Rotation angle [rad] of R_a^T R_b (geodesic distance on SO(3)).
double rotationAngleBetween(const Eigen::Matrix3d& R_a, const Eigen::Matrix3d& R_b);

// Interpolates between two poses (linear in translation, slerp in rotation),
// s in [0, 1].
Pose3 interpolate(const Pose3& a, const Pose3& b, double s);

}  // namespace visualloc
