// Covariance order: the one place for it.
//
// A 6x6 pose covariance in the core is ordered like ROS's
// PoseWithCovariance: (x, y, z, rot_x, rot_y, rot_z), translation first, in
// metres and radians, the rotation part being a small rotation about the axes
// of the parent frame (the yaw entry is var(yaw)). A planar covariance is
// (x, y, yaw).
#pragma once

#include <Eigen/Core>

namespace visualloc {

using Cov3 = Eigen::Matrix3d;              // planar (x, y, yaw)
using Cov6 = Eigen::Matrix<double, 6, 6>;  // (x, y, z, rot_x, rot_y, rot_z)

// Index of each component in a Cov6.
enum Cov6Index { kCovX = 0, kCovY = 1, kCovZ = 2, kCovRotX = 3, kCovRotY = 4, kCovRotZ = 5 };

// Embeds a planar covariance into a 6x6 one; z, roll and pitch get
// `unobserved_variance` on the diagonal (the planar robot does not estimate them).
Cov6 planarToCov6(const Cov3& c, double unobserved_variance = 1e-6);
// Picks (x, y, yaw) out of a 6x6 covariance.
Cov3 cov6ToPlanar(const Cov6& c);

}  // namespace visualloc
