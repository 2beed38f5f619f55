// The one place where the plugin converts between the core's Eigen types,
// ROS messages and Ogre. Quaternion orders: Eigen (w, x, y, z) constructor,
// Ogre (w, x, y, z) constructor, ROS / files fields x, y, z, w.
#pragma once

#include <cmath>

#include <Eigen/Geometry>
#include <OgreQuaternion.h>
#include <OgreVector3.h>
#include <geometry_msgs/Pose.h>

#include "visualloc/core/transform.h"

namespace visualloc_rviz {

inline Ogre::Vector3 toOgre(const Eigen::Vector3d& v) {
  return Ogre::Vector3(static_cast<float>(v.x()), static_cast<float>(v.y()), static_cast<float>(v.z()));
}

inline Ogre::Quaternion toOgre(const Eigen::Quaterniond& q) {
  return Ogre::Quaternion(static_cast<float>(q.w()), static_cast<float>(q.x()), static_cast<float>(q.y()),
                          static_cast<float>(q.z()));
}

// Rotation whose columns are the given orthonormal axes.
inline Ogre::Quaternion orientationFromAxes(const Eigen::Vector3d& x, const Eigen::Vector3d& y,
                                            const Eigen::Vector3d& z) {
  Eigen::Matrix3d R;
  R.col(0) = x;
  R.col(1) = y;
  R.col(2) = z;
  return toOgre(Eigen::Quaterniond(R).normalized());
}

// A message pose as a core pose. Returns false (T untouched) when a value is
// not finite or the quaternion is far from unit length (e.g. all zeros: a
// pose that was never filled in).
inline bool fromRosPose(const geometry_msgs::Pose& p, visualloc::Pose3* T) {
  const double v[7] = {p.position.x, p.position.y, p.position.z, p.orientation.x,
                       p.orientation.y, p.orientation.z, p.orientation.w};
  for (double x : v) {
    if (!std::isfinite(x)) return false;
  }
  const Eigen::Quaterniond q = visualloc::quaternionFromXyzw({v[3], v[4], v[5], v[6]});
  if (std::abs(q.norm() - 1.0) > 1e-3) return false;
  *T = visualloc::makePose(Eigen::Vector3d(v[0], v[1], v[2]), q);
  return true;
}

}  // namespace visualloc_rviz
