// Internal: --refine-intrinsics (CalibrationOptions::refine_intrinsics).
// What the drive shows of a camera's image (coverage, before solving), which
// intrinsics it can determine, and their covariance after solving.
//
// Intrinsics are in the CameraModel::packIntrinsics order: fx, fy, cx, cy
// [px], then the distortion coefficients of the model (plumb_bob k1 k2 p1
// p2 k3, equidistant k1..k4; unitless).
#pragma once

#include <string>
#include <vector>

#include <Eigen/Core>

#include "calibration/calibration_problem.h"
#include "calibration/calibration_state.h"

namespace visualloc::calib {

constexpr int kCoverageCellsX = 8;
constexpr int kCoverageCellsY = 6;

// Names of a model's intrinsics ("fx", "fy", "cx", "cy", "k1", ...).
std::vector<std::string> intrinsicNames(DistortionModel model);

struct IntrinsicsCoverage {
  int sightings = 0;
  double cell_fraction = 0.0;    // of the kCoverageCellsX x kCoverageCellsY cells holding a corner
  double radius_fraction = 0.0;  // largest corner distance from (cx, cy) / half the image diagonal
  double depth_min_m = 0.0, depth_max_m = 0.0;  // tag centres along the optical axis
  double max_view_angle_rad = 0.0;  // between a tag's normal and the line of sight to it
  // Fraction of the corners in each half of the image about (cx, cy):
  // left (x < cx), right, top (y < cy), bottom (image x right, y down).
  double half[4] = {0, 0, 0, 0};
};

// "left", "right", "top", "bottom" for IntrinsicsCoverage::half's index.
const char* halfName(int h);

// The coverage of camera c's image by the given observations, the depths
// and viewing angles at the state's frame poses and extrinsics.
IntrinsicsCoverage measureCoverage(const Rig& rig, const TagMap& map, const State& state,
                                   const std::vector<Observation>& obs, const std::vector<int>& active, int c);

// Indices (packIntrinsics order) of the distortion terms the coverage
// cannot determine, held at the rig's values (CalibrationOptions rules).
std::vector<int> heldDistortionTerms(DistortionModel model, const IntrinsicsCoverage& coverage,
                                     const CalibrationOptions& options);

// How far a change of intrinsic i by `delta` moves a pixel [px] at the
// largest radius the sightings reached (normalized radius r_n = distance
// from the axis / focal length), to judge a standard deviation.
double pixelEffect(DistortionModel model, int i, double delta, double focal_px, double r_n);

struct IntrinsicsCovariance {
  bool computed = false;
  // Per camera (empty when not estimated): kIntrinsicsBlock^2 covariance of
  // the block (held values 0) and, when the camera's extrinsics are
  // estimated, the cross-covariance with its translation (kIntrinsicsBlock x
  // 3, base frame) and the translation's own (3 x 3).
  std::vector<Eigen::MatrixXd> intrinsics;
  std::vector<Eigen::MatrixXd> with_translation;
  std::vector<Eigen::Matrix3d> translation;
};

// The solver's covariance of the estimated intrinsics blocks (ceres::
// Covariance, SPARSE_QR); computed = false when the Jacobian is rank-deficient.
IntrinsicsCovariance computeIntrinsicsCovariance(CalibrationProblem* problem, State* state, int num_threads);

}  // namespace visualloc::calib
