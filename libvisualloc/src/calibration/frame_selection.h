// Internal: which frames and cameras a calibration problem can use.
//
// A frame constrains an unknown only when something ties its pose: an
// odometry link, the planar prior, or two cameras seeing at once (then the
// frame pose cancels and their relative pose remains); with refine_map also
// two tags seen at once. A camera that is not fixed is observable when a
// chain of shared frames connects it to a fixed camera, or when odometry or
// the planar prior ties the base frame.
#pragma once

#include <vector>

#include "calibration/calibration_state.h"
#include "visualloc/calibration/extrinsic_calibration.h"

namespace visualloc::calib {

struct FrameSelection {
  std::vector<int> active;            // observations in the problem
  std::vector<bool> frame_used;       // per state frame
  std::vector<bool> camera_observable;  // per rig camera (fixed ones: true)
  std::vector<OdometryLink> links;    // between used frames
  int frames_used = 0;
  int frames_uninformative = 0;       // had live observations but constrain nothing
};

// alive: per observation, not rejected. fixed: per rig camera.
FrameSelection selectFrames(const State& state, const std::vector<Observation>& observations,
                            const std::vector<bool>& alive, const std::vector<bool>& fixed,
                            const std::vector<StampedPose>& odometry, bool planar_prior,
                            const CalibrationOptions& options);

}  // namespace visualloc::calib
