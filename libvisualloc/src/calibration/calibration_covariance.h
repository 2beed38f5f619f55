// Internal: covariance of the estimated extrinsics (ceres::Covariance) and
// the observability check built on it.
#pragma once

#include <string>
#include <vector>

#include "calibration/calibration_problem.h"
#include "visualloc/core/covariance.h"

namespace visualloc::calib {

struct ExtrinsicCovariance {
  // The solver's covariance (J^T J)^-1 at the optimum for unit pixel noise,
  // per camera, ordered (x, y, z, rot_x, rot_y, rot_z) in the base frame
  // (the EigenQuaternion tangent is a rotation applied on the left, i.e.
  // about the base axes). Valid when `computed`.
  bool computed = false;
  std::vector<Cov6> covariance;
  // When the Jacobian is rank-deficient (some DOF not observable), the
  // covariance recomputed with a weak prior (1 m, 1 rad) on every estimated
  // extrinsic, to say which DOF: those whose std dev approaches the prior's.
  bool rank_deficient = false;
  std::vector<Cov6> with_weak_prior;
  bool weak_prior_computed = false;
  std::string message;
};

constexpr double kWeakPriorSigmaM = 1.0;
constexpr double kWeakPriorSigmaRad = 1.0;

// A quaternion pose's parameter blocks in a problem: q (Eigen layout
// [x, y, z, w], EigenQuaternion manifold) and t.
struct PoseBlocks {
  const double* q = nullptr;
  const double* t = nullptr;
};

// The covariance of each pose, (x, y, z, rot_x, rot_y, rot_z): the rotation
// as a small rotation vector applied on the left, i.e. about the parent
// frame's axes (core/covariance.h). Ceres' quaternion tangent is half that
// rotation vector, so its blocks are scaled here, in the one place.
// False when Ceres cannot compute it (rank-deficient Jacobian).
bool poseCovariances(ceres::Problem* problem, const std::vector<PoseBlocks>& poses, int num_threads,
                     std::vector<Cov6>* out);

// Computes the covariance blocks of every camera the problem estimates.
// May add (and then removes) prior residual blocks on the problem.
ExtrinsicCovariance computeExtrinsicCovariance(CalibrationProblem* problem, State* state, int num_threads);

// Names of the DOF (x, y, z, rot_x, ...) of a camera whose standard deviation
// (stddev: x, y, z [m], rot [rad]) exceeds the thresholds.
std::vector<std::string> weakDegreesOfFreedom(const Eigen::Matrix<double, 6, 1>& stddev, double max_m,
                                              double max_rad);

}  // namespace visualloc::calib
