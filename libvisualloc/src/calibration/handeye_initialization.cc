#include "calibration/handeye_initialization.h"

#include <algorithm>
#include <cmath>

#include <ceres/ceres.h>

#include "calibration/cost_functions.h"
#include "calibration/frame_initialization.h"
#include "core/ceres_compat.h"

namespace visualloc::calib {

namespace {

constexpr double kMinPairSeconds = 0.5;
constexpr double kMaxPairSeconds = 3.0;
constexpr double kSigmaM = 0.01, kSigmaPerM = 0.02;        // pair misfit: vision + odometry
constexpr double kSigmaRad = 0.005, kSigmaRadPerRad = 0.02;

// B X = X A for one pair (header): params q_X[4] (Eigen x, y, z, w), t_X[3], bias[3].
class HandEyeCost {
 public:
  HandEyeCost(const Pose3& A, const Pose3& B)
      : R_A_(A.linear()), t_A_(A.translation()), R_B_(B.linear()), t_B_(B.translation()),
        dist_m_(B.translation().norm()), yaw_rad_(yawOf(B.linear())),
        inv_sigma_m_(1.0 / (kSigmaM + kSigmaPerM * dist_m_)),
        inv_sigma_rad_(1.0 / (kSigmaRad + kSigmaRadPerRad * std::abs(Eigen::AngleAxisd(B.linear()).angle()))) {}

  template <typename T>
  bool operator()(const T* q_x, const T* t_x, const T* bias, T* r) const {
    using M3 = Eigen::Matrix<T, 3, 3>;
    using V3 = Eigen::Matrix<T, 3, 1>;
    const M3 R_X = Eigen::Map<const Eigen::Quaternion<T>>(q_x).toRotationMatrix();
    const V3 t_X(t_x[0], t_x[1], t_x[2]);
    M3 R_B;
    V3 t_B;
    correctOdometry(bias, R_B_, t_B_, dist_m_, yaw_rad_, &R_B, &t_B);
    // E = inv(B X) (X A)
    const M3 R_BX = R_B * R_X;
    const V3 t_BX = R_B * t_X + t_B;
    const M3 R_XA = R_X * R_A_.cast<T>();
    const V3 t_XA = R_X * t_A_.cast<T>() + t_X;
    const M3 R_E = R_BX.transpose() * R_XA;
    const V3 t_E = R_BX.transpose() * (t_XA - t_BX);
    T e_r[3];
    ceres::RotationMatrixToAngleAxis(ceres::ColumnMajorAdapter3x3(R_E.data()), e_r);
    for (int k = 0; k < 3; ++k) {
      r[k] = t_E[k] * T(inv_sigma_m_);
      r[3 + k] = e_r[k] * T(inv_sigma_rad_);
    }
    return true;
  }

  static ceres::CostFunction* Create(const Pose3& A, const Pose3& B) {
    return new ceres::AutoDiffCostFunction<HandEyeCost, 6, 4, 3, 3>(new HandEyeCost(A, B));
  }

 private:
  const Eigen::Matrix3d R_A_;
  const Eigen::Vector3d t_A_;
  const Eigen::Matrix3d R_B_;
  const Eigen::Vector3d t_B_;
  const double dist_m_, yaw_rad_, inv_sigma_m_, inv_sigma_rad_;
};

}  // namespace

HandEyeResult handEyeFromOdometry(const std::vector<StampedPose>& camera_poses,
                                  const std::vector<StampedPose>& odometry, const Pose3& T_base_camera_start,
                                  const CalibrationOptions& options) {
  HandEyeResult result;
  result.T_base_camera = T_base_camera_start;
  const TimeNs max_gap_ns = secondsToNs(options.max_odometry_gap_s);
  const TimeNs min_dt = secondsToNs(kMinPairSeconds), max_dt = secondsToNs(kMaxPairSeconds);

  // Motion pairs: each frame with the first one at least kMinPairSeconds later.
  struct Pair {
    Pose3 A, B;
  };
  std::vector<Pair> pairs;
  std::size_t j = 0;
  for (std::size_t i = 0; i < camera_poses.size(); ++i) {
    j = std::max(j, i + 1);
    while (j < camera_poses.size() && camera_poses[j].stamp_ns - camera_poses[i].stamp_ns < min_dt) ++j;
    if (j >= camera_poses.size()) break;
    if (camera_poses[j].stamp_ns - camera_poses[i].stamp_ns > max_dt) continue;
    const auto oi = interpolateOdometry(odometry, camera_poses[i].stamp_ns, max_gap_ns);
    const auto oj = interpolateOdometry(odometry, camera_poses[j].stamp_ns, max_gap_ns);
    if (!oi || !oj) continue;
    bool gap = false;  // odometry samples must cover the pair without a gap
    auto it = std::lower_bound(odometry.begin(), odometry.end(), camera_poses[i].stamp_ns,
                               [](const StampedPose& p, TimeNs t) { return p.stamp_ns < t; });
    for (TimeNs last = camera_poses[i].stamp_ns; it != odometry.end() && it->stamp_ns <= camera_poses[j].stamp_ns; ++it) {
      gap = gap || it->stamp_ns - last > max_gap_ns;
      last = it->stamp_ns;
    }
    if (gap) continue;
    pairs.push_back({camera_poses[i].pose.inverse() * camera_poses[j].pose, oi->inverse() * *oj});
  }
  result.pairs = static_cast<int>(pairs.size());
  if (pairs.size() < 10) return result;

  QuatPose x = toQuatPose(T_base_camera_start);
  double bias[3] = {1.0, 0.0, 1.0};
  ceres::Problem problem;
  ceres::LossFunction* loss = new ceres::CauchyLoss(1.0);  // owned by the problem, shared
  for (const Pair& p : pairs) problem.AddResidualBlock(HandEyeCost::Create(p.A, p.B), loss, x.q, x.t, bias);
  problem.AddResidualBlock(PosePriorCost::Create(Eigen::Quaterniond(T_base_camera_start.linear()),
                                                 T_base_camera_start.translation(), 1.0, 1.0),
                           nullptr, x.q, x.t);
  problem.AddResidualBlock(OdometryBiasPriorCost::Create(0.05, 0.05), nullptr, bias);
  ceres_compat::setEigenQuaternion(&problem, x.q);
  if (!options.estimate_odometry_bias) problem.SetParameterBlockConstant(bias);

  ceres::Solver::Options solver;
  solver.linear_solver_type = ceres::DENSE_QR;
  solver.max_num_iterations = 50;
  solver.num_threads = std::max(1, options.num_threads);
  solver.logging_type = ceres::SILENT;
  ceres::Solver::Summary summary;
  ceres::Solve(solver, &problem, &summary);
  if (!summary.IsSolutionUsable()) return result;

  result.solved = true;
  result.T_base_camera = fromQuatPose(x);
  std::copy(bias, bias + 3, result.odometry_bias);
  std::vector<double> misfit;
  for (const Pair& p : pairs) {
    const Pose3 E = (p.B * result.T_base_camera).inverse() * (result.T_base_camera * p.A);
    misfit.push_back(E.translation().norm());
  }
  std::nth_element(misfit.begin(), misfit.begin() + misfit.size() / 2, misfit.end());
  result.median_error_m = misfit[misfit.size() / 2];
  return result;
}

}  // namespace visualloc::calib
