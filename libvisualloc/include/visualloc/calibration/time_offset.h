// Camera time offsets against the odometry clock, estimated with the
// extrinsics (`visualloc calibrate --estimate-time-offset`).
//
// Convention (RigCamera::time_offset_s, rig.yaml time_offset_s):
//   true capture time (odometry clock) = stamp + time_offset_s
// A camera whose driver stamps its images 25 ms late has -0.025 s.
//
// The maths: the calibration takes each frame's odometry at stamp +
// time_offset_s of its camera (the robot pose interpolated between odometry
// samples, odometry_links.h), so the odometry links of a wrong offset pull
// against the sightings wherever the robot accelerates or turns. The offsets
// minimise the calibration's final Ceres cost (the extrinsics, frames and
// odometry errors re-solved for every offset): Newton steps on a quadratic
// fitted by central differences (h = 20, 8, 4, 2 ms) over all cameras at
// once, each cost a full re-calibration from the first solution with the
// corner noise and the odometry noise held at the first solution's (so
// that costs of different offsets compare). The standard deviation is the
// marginal of the inverse Hessian of that cost (the cost is 0.5 chi^2): the
// formal figure. Needs odometry.
//
// Limits: cameras synchronised with each other (frames of several cameras)
// share their frame's pose; a frame then takes the mean offset of its
// cameras, and only their mean is determined.
#pragma once

#include <string>
#include <vector>

#include "visualloc/calibration/extrinsic_calibration.h"

namespace visualloc {

struct TimeOffsetEstimate {
  std::vector<double> offset_s;  // per rig camera, true capture time = stamp + offset
  std::vector<double> sigma_s;   // per rig camera; NaN when the cost showed no minimum
  std::vector<bool> estimated;   // per rig camera: had sightings and a minimum was found
  int evaluations = 0;           // calibrations run
  std::vector<std::string> warnings;
};

// Throws InputError without odometry, or when the calibration itself cannot
// be posed (calibrateExtrinsics).
TimeOffsetEstimate estimateTimeOffsets(const TagMap& map, const Rig& rig, const std::vector<Sighting>& sightings,
                                       const std::vector<StampedPose>& odometry, const CalibrationOptions& options);

}  // namespace visualloc
