// A calibration drive over a scenario's world, as the README ("Calibrating
// the camera extrinsics", How to drive) tells a user to record one: up and
// down every aisle with a turn on the spot at both ends, the corners turned
// on the spot too, slowly, so that every camera sees the tags while the
// robot turns about base_link (what places base_link among the cameras when
// none is held fixed). Used by the calibration's randomized-world test and
// `visualloc bench calibration --calibration-drive`. The world is kept: the
// hall, tags, rig, rates and noise stay as drawn; only the route's order of
// waypoints, speeds, yaw rate and laps change.
#pragma once

#include "visualloc/sim/scenario.h"

namespace visualloc {

struct CalibrationDriveOptions {
  int passes = 3;                  // times each side of the route is driven (odd: up, down, up): >= 1
  // At each end of each pass, this many more turns on the spot: the robot
  // turns round, creeps turn_step_m back and turns round again (two U-turns
  // each), as a user turns on the spot "a few times" where tags are seen.
  int turns_at_ends = 2;           // >= 0
  double turn_step_m = 0.6;        // > 0.5 (scenario waypoints must be >= 0.5 m apart)
  double max_speed_mps = 0.5;      // capped at the scenario's own speed
  double corner_speed_mps = 0.3;   // ditto
  double max_yaw_rate_deg_s = 30.0;  // turns on the spot no faster than this (ditto)
  double spin_above_deg = 60.0;    // every corner sharper than this is turned on the spot
};

// `scenario` with its route w0 .. wn-1 (closed: back to w0) driven side by
// side: each side wi -> wi+1 `passes` times back and forth (a U-turn on the
// spot at each end, plus turns_at_ends pairs of U-turns turn_step_m apart),
// then on to the next side, the corners turned on the spot; one lap. An
// even `passes` is raised by one so that the drive goes on from the far end
// of each side. Throws std::invalid_argument on passes < 1, turns_at_ends
// < 0, a route of fewer than 2 waypoints, a side shorter than 2
// turn_step_m, or non-positive speeds.
Scenario calibrationDriveOf(Scenario scenario, const CalibrationDriveOptions& options = {});

}  // namespace visualloc
