// Internal: the covariance of the tag poses of a solved survey problem, by
// the Schur complement instead of ceres::Covariance's sparse QR of the whole
// Jacobian (on a 6-lap drive, ~48,000 frame parameters for ~340 tag ones,
// that QR was ~15 % of a survey's time). Same Gauss-Newton covariance
// (J^T J)^-1 at the solution, with the robust loss's weights as Ceres
// applies them:
//   H = J^T J = [A B; B^T C]  (A: frames and odometry bias, C: tags),
//   Cov(tags) = (C - B^T A^-1 B)^-1,
// A factored by a sparse Cholesky (Eigen SimplicialLLT). Blocks held
// constant are not parameters.
#pragma once

#include <vector>

#include <ceres/ceres.h>

#include "calibration/calibration_covariance.h"
#include "visualloc/core/covariance.h"

namespace visualloc::survey {

// Per pose (q: Eigen quaternion [x y z w] with Ceres's EigenQuaternion
// manifold; t: position [m]) its 6x6 covariance (x, y, z, rotation about
// the map axes [rad]), the layout of calib::poseCovariances. False when A or
// the Schur complement is not positive definite (a rank-deficient problem:
// a gauge not fixed, a pose nothing constrains).
bool schurPoseCovariances(ceres::Problem* problem, const std::vector<calib::PoseBlocks>& poses,
                          std::vector<Cov6>* out);

}  // namespace visualloc::survey
