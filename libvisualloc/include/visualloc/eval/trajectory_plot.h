// A top view of a run, in the spirit of the thesis's figure 5.3: walls,
// columns and tags of the building, the true path, odometry alone (aligned
// at the start) and the estimates, with a legend, a scale bar, the figures
// and, below, the position error over time. Drawn with OpenCV into a PNG.
//
// Frames: everything in the map frame (x right, y up on the page), metres.
#pragma once

#include <string>
#include <vector>

#include "visualloc/core/stamped_pose.h"
#include "visualloc/eval/trajectory_metrics.h"
#include "visualloc/map/tag_map.h"
#include "visualloc/sim/world.h"

namespace visualloc {

struct TrajectoryPlotInput {
  std::string title;
  const World* world = nullptr;             // walls and columns, optional
  const TagMap* map = nullptr;              // tags, optional
  std::vector<StampedPose> truth;           // T_map_base
  std::vector<StampedPose> odometry;        // T_map_base from odometry alone (alignOdometryAtStart)
  std::vector<StampedPose> estimates;       // T_map_base
  const TrajectoryMetrics* metrics = nullptr;       // the estimates' errors (summary, error plot)
  const TrajectoryMetrics* odometry_metrics = nullptr;  // odometry's errors, optional
};

// Writes the plot (about 1600 px wide). Throws InputError naming the path
// when there is nothing to draw or the file cannot be written.
void writeTrajectoryPlot(const std::string& png_path, const TrajectoryPlotInput& input);

}  // namespace visualloc
