// Internal: the survey's start, with no prior knowledge of the map (maths in
// include/visualloc/survey/tag_survey.h, "Start").
#pragma once

#include <vector>

#include "calibration/calibration_state.h"
#include "visualloc/camera/rig.h"
#include "visualloc/core/stamped_pose.h"
#include "visualloc/map/tag_map.h"

namespace visualloc::survey {

// Mean edge of a tag's corner quadrilateral [px]: how large a sighting is.
double edgePx(const TagCornersPx& c);

struct InitResult {
  std::vector<bool> frame_posed;  // per state frame
  std::vector<bool> tag_placed;   // per map tag
  int replaced = 0;               // tags re-placed from a better candidate
};

// Poses the frames (state->frames, stamp order) and places the tags
// (state->tags, `map` gives their sizes) in a local frame whose origin is
// the first frame's base_link: frames carried by the odometry (T_odom_base)
// from the frame before, or without it (or across a gap in it) from the
// placed tags in view; tags from the first frame that sees them, again
// from a sighting 1.5 times as large (closer) when one comes within
// `replace_within_ns` of the tag's first sighting (with odometry: a frame
// carried by the raw odometry further from that one carries more drift
// than a closer view removes; random world 3). Observations with alive[i]
// false are ignored. Frames no placed
// tag and no odometry can pose are retried in up to two more passes (tags
// placed later in the log may pose them); those left are not posed. With
// `planar`, frame poses are kept on the floor (z = planar_z_m, level).
InitResult initialiseSurvey(const Rig& rig, const TagMap& map, const std::vector<calib::Observation>& observations,
                            const std::vector<bool>& alive, const std::vector<StampedPose>& odometry,
                            TimeNs max_odometry_gap_ns, TimeNs replace_within_ns, bool planar, double planar_z_m,
                            calib::State* state);

}  // namespace visualloc::survey
