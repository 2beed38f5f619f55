#include "calibration/calibration_covariance.h"

#include <algorithm>
#include <utility>

#include "calibration/cost_functions.h"

namespace visualloc::calib {

namespace {

// Fills `out` (one per camera, zero for cameras not estimated); false when
// Ceres cannot compute the covariance (rank-deficient Jacobian).
bool cameraBlocks(ceres::Problem* problem, State* state, const std::vector<int>& cameras, int num_threads,
                  std::vector<Cov6>* out, std::string* message) {
  std::vector<PoseBlocks> poses;
  for (int c : cameras) poses.push_back({state->cameras[c].q, state->cameras[c].t});
  std::vector<Cov6> blocks;
  if (!poseCovariances(problem, poses, num_threads, &blocks)) {
    *message = "the Jacobian is rank-deficient: some extrinsic DOF are not observable from these data";
    return false;
  }
  out->assign(state->cameras.size(), Cov6::Zero());
  for (std::size_t k = 0; k < cameras.size(); ++k) (*out)[cameras[k]] = blocks[k];
  return true;
}

}  // namespace

bool poseCovariances(ceres::Problem* problem, const std::vector<PoseBlocks>& poses, int num_threads,
                     std::vector<Cov6>* out) {
  ceres::Covariance::Options options;
  options.num_threads = std::max(1, num_threads);
  options.algorithm_type = ceres::SPARSE_QR;
  ceres::Covariance covariance(options);
  std::vector<std::pair<const double*, const double*>> blocks;
  for (const PoseBlocks& p : poses) {
    blocks.emplace_back(p.t, p.t);
    blocks.emplace_back(p.q, p.q);
    blocks.emplace_back(p.t, p.q);
  }
  if (!covariance.Compute(blocks, problem)) return false;
  out->assign(poses.size(), Cov6::Zero());
  for (std::size_t k = 0; k < poses.size(); ++k) {
    Eigen::Matrix<double, 3, 3, Eigen::RowMajor> tt, qq, tq;
    covariance.GetCovarianceBlockInTangentSpace(poses[k].t, poses[k].t, tt.data());
    covariance.GetCovarianceBlockInTangentSpace(poses[k].q, poses[k].q, qq.data());
    covariance.GetCovarianceBlockInTangentSpace(poses[k].t, poses[k].q, tq.data());
    // Ceres' quaternion tangent delta is half the rotation vector (Plus: q =
    // [cos|d|, sin|d| d/|d|] * q0 turns by 2|d|): the rotation's covariance
    // is 4x, its cross terms 2x the tangent's.
    qq *= 4.0;
    tq *= 2.0;
    Cov6& C = (*out)[k];
    C.topLeftCorner<3, 3>() = tt;
    C.bottomRightCorner<3, 3>() = qq;
    C.topRightCorner<3, 3>() = tq;
    C.bottomLeftCorner<3, 3>() = tq.transpose();
  }
  return true;
}

ExtrinsicCovariance computeExtrinsicCovariance(CalibrationProblem* problem, State* state, int num_threads) {
  ExtrinsicCovariance result;
  std::vector<int> cameras;
  for (std::size_t c = 0; c < state->cameras.size(); ++c)
    if (problem->cameraEstimated(static_cast<int>(c))) cameras.push_back(static_cast<int>(c));
  if (cameras.empty()) {
    result.computed = true;
    result.covariance.assign(state->cameras.size(), Cov6::Zero());
    return result;
  }
  result.computed = cameraBlocks(&problem->problem(), state, cameras, num_threads, &result.covariance, &result.message);
  if (result.computed) return result;

  result.rank_deficient = true;
  std::vector<ceres::ResidualBlockId> priors;
  for (int c : cameras) {
    const Pose3 T = fromQuatPose(state->cameras[c]);
    priors.push_back(problem->problem().AddResidualBlock(
        PosePriorCost::Create(Eigen::Quaterniond(T.linear()), T.translation(), kWeakPriorSigmaM,
                                  kWeakPriorSigmaRad),
        nullptr, state->cameras[c].q, state->cameras[c].t));
  }
  std::string ignored;
  result.weak_prior_computed =
      cameraBlocks(&problem->problem(), state, cameras, num_threads, &result.with_weak_prior, &ignored);
  for (ceres::ResidualBlockId id : priors) problem->problem().RemoveResidualBlock(id);
  return result;
}

std::vector<std::string> weakDegreesOfFreedom(const Eigen::Matrix<double, 6, 1>& stddev, double max_m,
                                              double max_rad) {
  static const char* kNames[6] = {"x", "y", "z", "rot_x", "rot_y", "rot_z"};
  std::vector<std::string> out;
  for (int i = 0; i < 6; ++i) {
    const double limit = i < 3 ? max_m : max_rad;
    if (!(stddev[i] <= limit)) out.push_back(kNames[i]);  // NaN counts as weak
  }
  return out;
}

}  // namespace visualloc::calib
