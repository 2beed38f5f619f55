// The robot's true motion along a route (scenario.h, RouteSpec): straight
// lines with a trapezoidal speed profile (max_accel_mps2), corners rounded
// with arcs driven at constant speed, sharp turns and U-turns on the spot
// (trapezoidal yaw rate), at rest at the start and the end.
//
// Frames: poses are T_map_base on the floor (Pose2: x, y [m], yaw [rad]).
// Time t [s] runs from 0 (start of the start dwell) to duration_s().
#pragma once

#include <string>
#include <vector>

#include <Eigen/Core>

#include "visualloc/core/transform.h"
#include "visualloc/sim/scenario.h"

namespace visualloc {

struct RobotState {
  Pose2 pose;              // T_map_base
  double speed_mps = 0.0;  // forward, base_link x
  double yaw_rate_rad_s = 0.0;
  double distance_m = 0.0;  // path length driven since t = 0
};

class RouteTrajectory {
 public:
  // Plans the motion. Throws InputError (file = source_file, key route.*)
  // when the route cannot be driven (waypoints too close together for a
  // corner, an open route with laps > 1).
  explicit RouteTrajectory(const RouteSpec& route, const std::string& source_file = "");

  double duration_s() const { return duration_s_; }
  double length_m() const { return length_m_; }
  // The state at t (clamped to [0, duration_s()]).
  RobotState at(double t_s) const;

 private:
  // One phase of a 1-D trapezoidal profile: distance (or angle) s(tau).
  struct Profile {
    double length = 0, v_in = 0, v_peak = 0, v_out = 0, accel = 1;
    double t_acc = 0, t_cruise = 0, t_dec = 0;
    double duration() const { return t_acc + t_cruise + t_dec; }
    void eval(double tau, double* s, double* v) const;
  };
  static Profile makeProfile(double length, double v_in, double v_out, double v_max, double accel);

  enum class Kind { kDwell, kLine, kArc, kSpin };
  struct Piece {
    Kind kind = Kind::kDwell;
    double t0 = 0, duration = 0, distance0 = 0;
    Eigen::Vector2d p0 = Eigen::Vector2d::Zero();  // start point (arc: centre)
    double heading0 = 0;                           // start heading
    double sign = 1;                               // arcs and spins: +1 = left turn
    double radius = 0;
    double speed = 0;                              // arcs
    Profile profile;                               // lines (metres) and spins (radians)
  };
  void append(Piece p);

  std::vector<Piece> pieces_;
  double duration_s_ = 0.0;
  double length_m_ = 0.0;
};

}  // namespace visualloc
