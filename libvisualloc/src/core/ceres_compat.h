// Internal: the one place that hides Ceres' parameterization API change
// (LocalParameterization up to 2.1, Manifold from 2.1, the former gone in 2.2),
// so the code builds with Debian 12's Ceres 2.1 and Ubuntu 20.04's 1.14.
#pragma once

#include <vector>

#include <ceres/ceres.h>
#include <ceres/version.h>

#if CERES_VERSION_MAJOR > 2 || (CERES_VERSION_MAJOR == 2 && CERES_VERSION_MINOR >= 1)
#define VISUALLOC_CERES_HAS_MANIFOLD 1
#else
#define VISUALLOC_CERES_HAS_MANIFOLD 0
#endif

namespace visualloc::ceres_compat {

// q points at an Eigen-layout quaternion [x, y, z, w] (Eigen::Quaterniond::coeffs()).
inline void setEigenQuaternion(ceres::Problem* problem, double* q) {
#if VISUALLOC_CERES_HAS_MANIFOLD
  problem->SetManifold(q, new ceres::EigenQuaternionManifold);
#else
  problem->SetParameterization(q, new ceres::EigenQuaternionParameterization);
#endif
}

// Holds the listed coordinates of a block of `size` values constant.
inline void setSubsetConstant(ceres::Problem* problem, double* x, int size,
                              const std::vector<int>& constant) {
#if VISUALLOC_CERES_HAS_MANIFOLD
  problem->SetManifold(x, new ceres::SubsetManifold(size, constant));
#else
  problem->SetParameterization(x, new ceres::SubsetParameterization(size, constant));
#endif
}

}  // namespace visualloc::ceres_compat
