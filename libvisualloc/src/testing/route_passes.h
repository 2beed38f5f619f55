// Test support (header-only, tests only): how a simulated drive covers its
// route, read off the driven trajectory (sim/route_trajectory.h) rather than
// the waypoint list.
#pragma once

#include <Eigen/Core>

#include <cmath>

#include "visualloc/core/transform.h"
#include "visualloc/sim/route_trajectory.h"

namespace visualloc::testing {

// How often the trajectory passes within 0.3 m of p [m, map frame] heading
// along dir_rad (within 20 deg), one count per pass; sampled every 0.05 s.
inline int passesNear(const RouteTrajectory& route, const Eigen::Vector2d& p, double dir_rad) {
  int n = 0;
  bool inside = false;
  for (double t = 0.0; t <= route.duration_s(); t += 0.05) {
    const RobotState s = route.at(t);
    const bool near = (Eigen::Vector2d(s.pose.x, s.pose.y) - p).norm() < 0.3 &&
                      std::abs(wrapAngle(s.pose.yaw - dir_rad)) < 20.0 * M_PI / 180.0;
    n += near && !inside;
    inside = near;
  }
  return n;
}

}  // namespace visualloc::testing
