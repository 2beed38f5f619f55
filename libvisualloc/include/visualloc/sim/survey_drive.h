// A survey drive over a scenario's world (README "Surveying the map": drive
// slowly near the tags, both directions of every aisle, the loops several
// times). Used by `visualloc bench survey --survey-drive` and the tests to
// survey a randomized world (sim/random_world.h) the way a user is told to,
// without changing the world: the hall, tags, rig, rates and noise (corner
// noise, odometry scale / drift / random walk) stay as drawn; only the
// route's speed, laps and order of waypoints change.
#pragma once

#include "visualloc/sim/scenario.h"

namespace visualloc {

struct SurveyDriveOptions {
  int laps = 2;                   // laps of the two-way route (each lap both directions)
  double max_speed_mps = 0.5;     // capped at the scenario's own speed
  double corner_speed_mps = 0.4;  // ditto
};

// `scenario` with its route driven once each way per lap: a closed route
// w0 .. wn-1 (back to w0) becomes w0 .. wn-1, w0, wn-1 .. w1 (back to w0),
// i.e. round the loop one way, a turn on the spot at w0 (the route's
// spin_above_deg), and round the other way, as scenarios/warehouse_survey.yaml
// does over warehouse_loop; an open route w0 .. wn-1 becomes the closed
// route w0 .. wn-1 .. w1 (back to w0: out and back). Speeds are min(the scenario's, the options'). Throws
// std::invalid_argument on laps < 1 or a route of fewer than 2 waypoints.
Scenario surveyDriveOf(Scenario scenario, const SurveyDriveOptions& options = {});

}  // namespace visualloc
