#include "survey/survey_covariance.h"

#include <unordered_map>

#include <Eigen/Cholesky>
#include <Eigen/SparseCholesky>
#include <Eigen/SparseCore>

namespace visualloc::survey {

bool schurPoseCovariances(ceres::Problem* problem, const std::vector<calib::PoseBlocks>& poses,
                          std::vector<Cov6>* out) {
  // Parameter order: every other free block first, then per pose q, t.
  std::unordered_map<const double*, bool> is_pose;
  for (const calib::PoseBlocks& p : poses) {
    if (!problem->HasParameterBlock(p.q) || !problem->HasParameterBlock(p.t) ||
        problem->IsParameterBlockConstant(const_cast<double*>(p.q)) ||
        problem->IsParameterBlockConstant(const_cast<double*>(p.t)))
      return false;
    is_pose[p.q] = is_pose[p.t] = true;
  }
  std::vector<double*> all, blocks;
  problem->GetParameterBlocks(&all);
  int n_other = 0;
  for (double* b : all)
    if (!is_pose.count(b) && !problem->IsParameterBlockConstant(b)) {
      blocks.push_back(b);
      n_other += problem->ParameterBlockTangentSize(b);
    }
  for (const calib::PoseBlocks& p : poses) {
    blocks.push_back(const_cast<double*>(p.q));
    blocks.push_back(const_cast<double*>(p.t));
  }
  const int n_pose = 6 * static_cast<int>(poses.size());  // tangent: q 3, t 3

  ceres::Problem::EvaluateOptions eo;
  eo.parameter_blocks = blocks;  // the others count as constants
  eo.apply_loss_function = true;
  ceres::CRSMatrix crs;
  if (!problem->Evaluate(eo, nullptr, nullptr, nullptr, &crs)) return false;
  if (crs.num_cols != n_other + n_pose) return false;
  Eigen::SparseMatrix<double, Eigen::RowMajor> J(crs.num_rows, crs.num_cols);
  std::vector<Eigen::Triplet<double>> triplets;
  triplets.reserve(crs.values.size());
  for (int r = 0; r < crs.num_rows; ++r)
    for (int k = crs.rows[r]; k < crs.rows[r + 1]; ++k) triplets.emplace_back(r, crs.cols[k], crs.values[k]);
  J.setFromTriplets(triplets.begin(), triplets.end());
  const Eigen::SparseMatrix<double> H = Eigen::SparseMatrix<double>(J.transpose()) * J;

  Eigen::MatrixXd S = Eigen::MatrixXd(H.bottomRightCorner(n_pose, n_pose));
  if (n_other > 0) {
    const Eigen::SparseMatrix<double> A = H.topLeftCorner(n_other, n_other);
    Eigen::SimplicialLLT<Eigen::SparseMatrix<double>> llt(A);
    if (llt.info() != Eigen::Success) return false;
    // B is sparse (a tag touches the frames that see it): B^T X as a
    // sparse-dense product, not a dense 340 x 48,000 one.
    const Eigen::SparseMatrix<double> B = H.topRightCorner(n_other, n_pose);
    const Eigen::MatrixXd X = llt.solve(Eigen::MatrixXd(B));
    if (llt.info() != Eigen::Success) return false;
    S -= Eigen::SparseMatrix<double>(B.transpose()) * X;
  }
  S = 0.5 * (S + S.transpose());
  Eigen::LLT<Eigen::MatrixXd> s_llt(S);
  if (s_llt.info() != Eigen::Success) return false;
  // A nearly singular S (an unobservable direction) shows as a tiny pivot:
  // the reciprocal condition number of the factor, as Ceres's default
  // min_reciprocal_condition_number (1e-14).
  const Eigen::VectorXd d = Eigen::MatrixXd(s_llt.matrixL()).diagonal();
  if (!(d.minCoeff() * d.minCoeff() > 1e-14 * d.maxCoeff() * d.maxCoeff())) return false;
  const Eigen::MatrixXd C = s_llt.solve(Eigen::MatrixXd::Identity(n_pose, n_pose));

  out->assign(poses.size(), Cov6::Zero());
  for (std::size_t k = 0; k < poses.size(); ++k) {
    const int i = 6 * static_cast<int>(k);  // q tangent at i..i+2, t at i+3..i+5
    const Eigen::Matrix3d qq = 4.0 * C.block<3, 3>(i, i);
    const Eigen::Matrix3d tt = C.block<3, 3>(i + 3, i + 3);
    const Eigen::Matrix3d tq = 2.0 * C.block<3, 3>(i + 3, i);
    // Ceres's quaternion tangent delta is half the rotation vector: the
    // rotation's covariance is 4x, its cross terms 2x the tangent's (as in
    // calib::poseCovariances).
    Cov6& c = (*out)[k];
    c.topLeftCorner<3, 3>() = tt;
    c.bottomRightCorner<3, 3>() = qq;
    c.topRightCorner<3, 3>() = tq;
    c.bottomLeftCorner<3, 3>() = tq.transpose();
  }
  return true;
}

}  // namespace visualloc::survey
