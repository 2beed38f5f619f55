// calibrationDriveOf (sim/calibration_drive.h): every side of the route up
// and down with turns on the spot, slowly.
#include "visualloc/sim/calibration_drive.h"

#include <algorithm>
#include <stdexcept>
#include <string>
#include <vector>

namespace visualloc {

Scenario calibrationDriveOf(Scenario scenario, const CalibrationDriveOptions& options) {
  RouteSpec& r = scenario.route;
  if (options.passes < 1) throw std::invalid_argument("calibrationDriveOf: passes must be >= 1");
  if (r.waypoints.size() < 2) throw std::invalid_argument("calibrationDriveOf: the route has fewer than 2 waypoints");
  if (options.turns_at_ends < 0) throw std::invalid_argument("calibrationDriveOf: turns_at_ends must be >= 0");
  if (!(options.turn_step_m > 0.5)) throw std::invalid_argument("calibrationDriveOf: turn_step_m must be > 0.5 m");
  if (!(options.max_speed_mps > 0.0 && options.corner_speed_mps > 0.0 && options.max_yaw_rate_deg_s > 0.0))
    throw std::invalid_argument("calibrationDriveOf: speeds and the yaw rate must be > 0");
  const int passes = options.passes % 2 == 1 ? options.passes : options.passes + 1;
  const std::vector<Eigen::Vector2d> w = r.waypoints;
  // The sides: wi -> wi+1, and for a closed route wn-1 -> w0.
  const std::size_t sides = r.closed ? w.size() : w.size() - 1;
  std::vector<Eigen::Vector2d> drive = {w.front()};
  for (std::size_t i = 0; i < sides; ++i) {
    const Eigen::Vector2d& a = w[i];
    const Eigen::Vector2d& b = w[(i + 1) % w.size()];
    const double len = (b - a).norm();
    if (len < 2.0 * options.turn_step_m)
      throw std::invalid_argument("calibrationDriveOf: side " + std::to_string(i) + " is shorter than 2 turn_step_m");
    const Eigen::Vector2d u = (b - a) / len;
    // At an end p, arrived heading along `dir`: turn round, creep back
    // turn_step_m, turn round, come back to p (two U-turns on the spot).
    auto turns = [&](const Eigen::Vector2d& p, const Eigen::Vector2d& dir) {
      for (int k = 0; k < options.turns_at_ends; ++k) {
        drive.push_back(p - options.turn_step_m * dir);
        drive.push_back(p);
      }
    };
    if (i == 0) turns(a, -u);  // at the start, as at every end
    for (int p = 0; p < passes; ++p) {
      const bool up = p % 2 == 0;
      drive.push_back(up ? b : a);  // ends at b (passes odd)
      turns(up ? b : a, up ? u : -u);
    }
  }
  // A closed route ends back at w0 (the last side's far end); an open one
  // at wn-1. Either way it is one lap of a route that is not closed.
  r.waypoints = drive;
  r.closed = false;
  r.laps = 1;
  r.max_speed_mps = std::min(r.max_speed_mps, options.max_speed_mps);
  r.corner_speed_mps = std::min({r.corner_speed_mps, options.corner_speed_mps, r.max_speed_mps});
  r.max_yaw_rate_deg_s = std::min(r.max_yaw_rate_deg_s, options.max_yaw_rate_deg_s);
  r.spin_above_deg = std::min(r.spin_above_deg, options.spin_above_deg);
  return scenario;
}

}  // namespace visualloc
