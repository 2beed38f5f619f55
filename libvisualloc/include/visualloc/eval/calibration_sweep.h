// The calibration on randomized worlds (sim/random_world.h) with corner
// noise correlated within a tag (NoiseSpec::corner_noise_per_tag_px): does
// the honest standard deviation cover the error against the simulator's
// truth? What `visualloc bench calibration` sweeps and its gtest samples.
//
// Per world: the world's drive with its corners turned on the spot
// (spin_above_deg 60: what places base_link among the cameras), no camera
// fixed, every camera started 5 cm / 5 deg off the truth in a direction
// drawn from the seed. A camera is "within" when every DOF of its error
// (translation in the base frame; rotation Log(R R_true^T) about the base
// axes) lies within `sigmas` of its standard deviation: honest
// (CameraCalibration::stddev) and, for comparison, formal.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "visualloc/calibration/extrinsic_calibration.h"

namespace visualloc {

struct CalibrationSweepOptions {
  double corner_noise_per_tag_px = 0.2;  // the common shift per tag per image (std per coordinate)
  int bootstrap_replicates = 30;
  double sigmas = 3.0;
  int laps = 1;
};

struct CalibrationSweepCamera {
  std::string name;
  bool observable = false;
  Eigen::Matrix<double, 6, 1> error = Eigen::Matrix<double, 6, 1>::Zero();  // m, rad
  Eigen::Matrix<double, 6, 1> stddev = Eigen::Matrix<double, 6, 1>::Zero();
  Eigen::Matrix<double, 6, 1> formal_stddev = Eigen::Matrix<double, 6, 1>::Zero();
  double max_ratio = 0.0;         // max |error| / honest sigma over the DOF
  double max_formal_ratio = 0.0;  // the same against the formal sigma
};

struct CalibrationSweepRow {
  std::uint64_t seed = 0;
  std::string rig;            // rigModelsLabel
  int cameras = 0;
  bool stopped = false;       // the calibration ended with an error (or threw)
  std::string message;        // why, when stopped
  std::vector<CalibrationSweepCamera> results;  // every camera of the rig
  bool within = false;        // every observable camera within `sigmas` honest sigmas
  bool formal_within = false;  // the same with the formal sigmas
  double seconds = 0.0;
};

CalibrationSweepRow runCalibrationWorld(std::uint64_t seed, const CalibrationSweepOptions& options);

}  // namespace visualloc
