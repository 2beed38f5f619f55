// surveyDriveOf (sim/survey_drive.h): the route once each way per lap, slowly.
#include "visualloc/sim/survey_drive.h"

#include <algorithm>
#include <stdexcept>
#include <vector>

namespace visualloc {

Scenario surveyDriveOf(Scenario scenario, const SurveyDriveOptions& options) {
  RouteSpec& r = scenario.route;
  if (options.laps < 1) throw std::invalid_argument("surveyDriveOf: laps must be >= 1");
  if (r.waypoints.size() < 2) throw std::invalid_argument("surveyDriveOf: the route has fewer than 2 waypoints");
  const std::vector<Eigen::Vector2d> w = r.waypoints;
  std::vector<Eigen::Vector2d> both = w;
  if (r.closed) {
    // Back at w0 (the turn on the spot), then the loop the other way:
    // wn-1 .. w1; the closed route returns to w0.
    both.push_back(w.front());
    for (std::size_t i = w.size() - 1; i >= 1; --i) both.push_back(w[i]);
  } else {
    // Out and back along the same path: wn-2 .. w1, then closed back to
    // w0 (a closed route may be driven for laps, an open one only once).
    for (std::size_t i = w.size() - 1; i-- > 1;) both.push_back(w[i]);
    r.closed = true;
  }
  r.waypoints = both;
  r.laps = options.laps;
  r.max_speed_mps = std::min(r.max_speed_mps, options.max_speed_mps);
  r.corner_speed_mps = std::min({r.corner_speed_mps, options.corner_speed_mps, r.max_speed_mps});
  return scenario;
}

}  // namespace visualloc
