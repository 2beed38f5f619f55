// Step 3 of solveJointPose (joint_pose_steps.h): the Ceres solve over the
// planar robot pose, the covariance of its reprojection residuals, and the
// measurement equivalent to a MAP fit with the prior.
#include <algorithm>
#include <cmath>

#include <ceres/ceres.h>

#include "planar_reprojection_cost.h"
#include "pose/joint_pose_steps.h"

namespace visualloc::joint_pose_detail {

namespace {

// The covariance of a fit from its whitened residuals (each divided by
// sigma_px) and their Jacobian J (3 columns: x, y, yaw) at the optimum.
// Fills out.corners, out.tag_rms_px (members.size() tags of kTagCorners
// corners, residuals in that order), out.information = J^T J / scale and,
// when J^T J is invertible, out.cov = (J^T J)^-1 * scale, where scale is the
// noise level pooled from sigma_px and the residuals over sigma_px^2.
// Returns false (out.cov untouched) when J^T J is singular and there is no
// prior to make the fit determined; out.cost_px2 is the sum of squared pixel
// residuals in any case.
bool reprojectionCovariance(const std::vector<double>& residuals, const ceres::CRSMatrix& J,
                            std::size_t members, bool with_prior, const JointPoseOptions& o,
                            RefineResult& out) {
  Eigen::Matrix3d JtJ = Eigen::Matrix3d::Zero();
  for (int r = 0; r < J.num_rows; ++r) {
    Eigen::Vector3d row = Eigen::Vector3d::Zero();
    for (int i = J.rows[r]; i < J.rows[r + 1]; ++i) row(J.cols[i]) = J.values[i];
    JtJ += row * row.transpose();
  }
  const double s2 = o.pixel_sigma_px * o.pixel_sigma_px;
  out.corners = static_cast<int>(members) * kTagCorners;
  out.tag_rms_px.resize(members);
  double ssr_px2 = 0.0;
  for (std::size_t i = 0; i < members; ++i) {
    double t = 0.0;
    for (int k = 0; k < 2 * kTagCorners; ++k) t += residuals[i * 2 * kTagCorners + k] * residuals[i * 2 * kTagCorners + k];
    t *= s2;
    ssr_px2 += t;
    out.tag_rms_px[i] = std::sqrt(t / kTagCorners);
  }
  out.cost_px2 = ssr_px2;
  out.information = JtJ;
  Eigen::FullPivLU<Eigen::Matrix3d> lu(JtJ);
  if (!lu.isInvertible() && !with_prior) return false;
  // Noise level: the configured sigma pooled with what the residuals say
  // (nu0 pseudo-observations of the configured value), so that a fit worse
  // than modelled is reported as less certain and a better one as more.
  const int dof = 2 * out.corners - 3;
  const double nu0 = 8.0;
  const double s2_est = (ssr_px2 + nu0 * s2) / (std::max(dof, 0) + nu0);
  const double scale = s2_est / s2;
  out.information /= scale;
  if (lu.isInvertible()) {
    out.cov = lu.inverse() * scale;
    out.cov = 0.5 * (out.cov + out.cov.transpose());
  }
  return true;
}

}  // namespace

RefineResult refine(const std::vector<ObservationData>& data, const std::vector<TagObservation>& obs,
                    const std::vector<int>& members, const Pose2& start, const JointPoseOptions& o,
                    const std::pair<Pose2, Cov3>* prior) {
  RefineResult out;
  double x[3] = {start.x, start.y, start.yaw};
  ceres::Problem::Options problem_options;
  ceres::Problem problem(problem_options);
  std::vector<ceres::ResidualBlockId> blocks;
  for (int m : members) {
    const ObservationData& d = data[m];
    const Pose3 T_camera_base = d.camera->T_base_camera.inverse();
    for (int k = 0; k < kTagCorners; ++k) {
      const Eigen::Vector3d p_map = d.tag->T_map_tag * tagCornerInTag(k, d.tag->size_m);
      blocks.push_back(problem.AddResidualBlock(
          PlanarReprojectionCost::Create(&d.camera->model, T_camera_base, p_map, obs[m].corners_px[k],
                                         o.pixel_sigma_px),
          nullptr, x));
    }
  }
  if (prior) {
    const Eigen::Matrix3d info = prior->second.inverse();
    const Eigen::Matrix3d L = Eigen::LLT<Eigen::Matrix3d>(info).matrixU();
    problem.AddResidualBlock(PlanarPriorCost::Create(prior->first, L), nullptr, x);
  }
  ceres::Solver::Options options;
  options.linear_solver_type = ceres::DENSE_QR;
  options.max_num_iterations = 20;
  options.logging_type = ceres::SILENT;
  options.minimizer_progress_to_stdout = false;
  options.num_threads = 1;
  ceres::Solver::Summary summary;
  ceres::Solve(options, &problem, &summary);
  if (!summary.IsSolutionUsable()) return out;

  // Residuals and Jacobian at the optimum, of the reprojection blocks only
  // (residuals are already divided by sigma).
  std::vector<double> residuals;
  ceres::CRSMatrix J;
  ceres::Problem::EvaluateOptions eval;
  eval.residual_blocks = blocks;
  double cost = 0.0;
  if (!problem.Evaluate(eval, &cost, &residuals, nullptr, &J)) return out;
  if (!reprojectionCovariance(residuals, J, members.size(), prior != nullptr, o, out)) return out;
  out.pose = Pose2{x[0], x[1], wrapAngle(x[2])};
  out.ok = std::isfinite(out.pose.x) && std::isfinite(out.pose.y) && std::isfinite(out.pose.yaw) &&
           out.cov.allFinite();
  return out;
}

RefineResult equivalentMeasurement(const RefineResult& map_fit, const std::pair<Pose2, Cov3>& prior) {
  RefineResult out = map_fit;
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(0.5 * (map_fit.information + map_fit.information.transpose()));
  Eigen::Vector3d d = eig.eigenvalues();
  for (int i = 0; i < 3; ++i) d(i) = std::max(d(i), 1e-6);  // unobserved directions: variance <= 1e6
  const Eigen::Matrix3d R = eig.eigenvectors() * d.cwiseInverse().asDiagonal() * eig.eigenvectors().transpose();
  const Eigen::Vector3d dx(map_fit.pose.x - prior.first.x, map_fit.pose.y - prior.first.y,
                           wrapAngle(map_fit.pose.yaw - prior.first.yaw));
  const Eigen::Vector3d z =
      Eigen::Vector3d(map_fit.pose.x, map_fit.pose.y, map_fit.pose.yaw) + R * prior.second.ldlt().solve(dx);
  out.pose = Pose2{z.x(), z.y(), wrapAngle(z.z())};
  out.cov = 0.5 * (R + R.transpose());
  return out;
}

}  // namespace visualloc::joint_pose_detail
