// Split-half consistency check of an extrinsic calibration: the drive cut at
// its middle frame stamp, each half calibrated alone with the same options,
// and the two solutions compared against their combined standard deviations.
// Two halves of one rig's drive must agree within their sigmas; when they do
// not, the sigmas are too small (or the rig moved, or the drive does not
// observe the same thing in both halves).
//
// Difference of camera c: (t_B - t_A [m], Log(R_B R_A^T) [rad]), the
// rotation about the base frame's axes; combined sigma per DOF
// sqrt(sigma_A^2 + sigma_B^2) from each half's CameraCalibration::stddev
// (the honest figure). A camera passes when every DOF lies within
// `max_sigmas` combined sigmas.
#pragma once

#include <string>
#include <vector>

#include <Eigen/Core>

#include "visualloc/calibration/extrinsic_calibration.h"

namespace visualloc {

struct SplitHalfCamera {
  std::string name;
  Eigen::Matrix<double, 6, 1> difference = Eigen::Matrix<double, 6, 1>::Zero();  // B - A, m / rad
  Eigen::Matrix<double, 6, 1> sigma = Eigen::Matrix<double, 6, 1>::Zero();       // combined, m / rad
  double max_ratio = 0.0;  // max over DOF of |difference| / sigma
  bool within = false;     // max_ratio <= max_sigmas
};

struct SplitHalfCheck {
  bool available = false;  // both halves calibrated (else `message` says why)
  std::string message;
  double max_sigmas = 3.0;
  TimeNs split_stamp_ns = 0;     // first stamp of the second half
  int frames_first = 0, frames_second = 0;  // frames used by each half
  std::vector<SplitHalfCamera> cameras;     // the cameras estimated in both halves
  bool passed = false;                      // available and every camera within
};

// Runs the check. `options` as for calibrateExtrinsics (its progress is not
// called). Never throws on data a half cannot calibrate: that is reported
// (available = false).
SplitHalfCheck splitHalfCheck(const TagMap& map, const Rig& rig, const std::vector<Sighting>& sightings,
                              const std::vector<StampedPose>& odometry, const CalibrationOptions& options,
                              double max_sigmas = 3.0);

// A markdown section ("## Split-half consistency") of a check.
std::string splitHalfMarkdown(const SplitHalfCheck& check);

}  // namespace visualloc
