// The survey's analytic sighting cost (survey_costs.h) against automatic
// differentiation of the same residuals (ceres::Jet through the templated
// functor): residuals and all three Jacobians, for each camera model, at
// random frame and tag poses (rotations up to ~3 rad, and near zero where
// the left Jacobian takes its series), and the failure outside the domain.
// And the survey's tag covariance by the Schur complement
// (survey_covariance.h) against ceres::Covariance on the same problem.
#include <gtest/gtest.h>

#include <random>

#include "calibration/cost_functions.h"
#include "core/ceres_compat.h"
#include "survey/survey_costs.h"
#include "survey/survey_covariance.h"

namespace visualloc::survey {
namespace {

CameraModel makeCamera(DistortionModel m) {
  CameraIntrinsics k;
  k.width_px = 640;
  k.height_px = 480;
  k.fx = 520;
  k.fy = 515;
  k.cx = 321;
  k.cy = 238;
  k.model = m;
  if (m == DistortionModel::kPlumbBob) k.coefficients = {-0.06, 0.012, 0.0004, -0.0003, 0.001};
  if (m == DistortionModel::kEquidistant) k.coefficients = {0.02, -0.01, 0.003, -0.0005};
  return CameraModel(k);
}

// Evaluates `cost` at the parameters; false when it fails.
bool evaluate(const ceres::CostFunction& cost, const double* frame, const double* q, const double* t, double* r,
              double* J0, double* J1, double* J2) {
  const double* params[3] = {frame, q, t};
  double* jac[3] = {J0, J1, J2};
  return cost.Evaluate(params, r, jac);
}

TEST(SurveyCosts, AnalyticJacobianMatchesAutomaticDifferentiation) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> U(-1.0, 1.0);
  int compared = 0;
  for (DistortionModel m : {DistortionModel::kNone, DistortionModel::kPlumbBob, DistortionModel::kEquidistant}) {
    const CameraModel cam = makeCamera(m);
    for (int trial = 0; trial < 200; ++trial) {
      // Frame: T_map_base; camera on the base; tag 2-5 m in front of the camera.
      const double scale = trial % 4 == 0 ? 1e-6 : 3.0;  // every 4th: a rotation near zero (the series)
      Eigen::Vector3d w(U(rng), U(rng), U(rng));
      w *= scale / std::max(1.0, w.norm()) * std::abs(U(rng));
      double frame[6] = {w.x(), w.y(), w.z(), 5 * U(rng), 5 * U(rng), 0.1 * U(rng)};
      Pose3 T_bc = Pose3::Identity();
      T_bc.linear() = Eigen::AngleAxisd(0.5 * U(rng), Eigen::Vector3d(U(rng), U(rng), U(rng)).normalized()).matrix() *
                      (Eigen::Matrix3d() << 0, 0, 1, -1, 0, 0, 0, -1, 0).finished();  // optical z = base x
      T_bc.translation() = Eigen::Vector3d(0.3 * U(rng), 0.2 * U(rng), 0.5);
      Eigen::Matrix3d R_mb;
      ceres::AngleAxisToRotationMatrix(frame, ceres::ColumnMajorAdapter3x3(R_mb.data()));
      const Pose3 T_mb = Eigen::Translation3d(frame[3], frame[4], frame[5]) * Eigen::Quaterniond(R_mb);
      Pose3 T_ct = Pose3::Identity();  // facing the camera, turned a little
      T_ct.linear() = Eigen::AngleAxisd(M_PI + 0.6 * U(rng), Eigen::Vector3d(U(rng), U(rng), 3.0).normalized()).matrix();
      T_ct.translation() = Eigen::Vector3d(0.5 * U(rng), 0.5 * U(rng), 3.5 + 1.5 * U(rng));
      const Pose3 T_mt = T_mb * T_bc * T_ct;
      const Eigen::Quaterniond qt(T_mt.linear());
      double q[4] = {qt.x(), qt.y(), qt.z(), qt.w()}, t[3] = {T_mt.translation().x(), T_mt.translation().y(),
                                                            T_mt.translation().z()};
      TagCornersPx obs;
      for (int k = 0; k < 4; ++k) obs[k] = Eigen::Vector2d(300 + 40 * U(rng), 240 + 40 * U(rng));
      std::unique_ptr<ceres::CostFunction> analytic(SurveyTagCost::Create(&cam, T_bc, 0.2, obs));
      std::unique_ptr<ceres::CostFunction> autodiff(SurveyTagCost::CreateAutoDiff(&cam, T_bc, 0.2, obs));
      double ra[8], rb[8], A0[48], A1[32], A2[24], B0[48], B1[32], B2[24];
      ASSERT_TRUE(evaluate(*analytic, frame, q, t, ra, A0, A1, A2));
      ASSERT_TRUE(evaluate(*autodiff, frame, q, t, rb, B0, B1, B2));
      for (int i = 0; i < 8; ++i) EXPECT_NEAR(ra[i], rb[i], 1e-9);
      // Jacobians in px per rad / m / quaternion unit: entries up to ~1e3.
      for (int i = 0; i < 48; ++i) EXPECT_NEAR(A0[i], B0[i], 1e-6 * (1.0 + std::abs(B0[i]))) << "frame " << i;
      for (int i = 0; i < 32; ++i) EXPECT_NEAR(A1[i], B1[i], 1e-6 * (1.0 + std::abs(B1[i]))) << "quaternion " << i;
      for (int i = 0; i < 24; ++i) EXPECT_NEAR(A2[i], B2[i], 1e-6 * (1.0 + std::abs(B2[i]))) << "position " << i;
      // Residuals alone (no Jacobian requested) are the same.
      double rc[8];
      const double* params[3] = {frame, q, t};
      ASSERT_TRUE(analytic->Evaluate(params, rc, nullptr));
      for (int i = 0; i < 8; ++i) EXPECT_NEAR(rc[i], rb[i], 1e-9);
      ++compared;
    }
  }
  EXPECT_EQ(compared, 600);
}

TEST(SurveyCosts, CornerBehindTheCameraFailsTheEvaluation) {
  const CameraModel cam = makeCamera(DistortionModel::kPlumbBob);
  Pose3 T_bc = Pose3::Identity();
  T_bc.linear() << 0, 0, 1, -1, 0, 0, 0, -1, 0;  // optical z = base x
  double frame[6] = {0, 0, 0, 0, 0, 0};
  double q[4] = {0, 0, 0, 1}, t[3] = {-3.0, 0.0, 0.0};  // 3 m behind the camera
  TagCornersPx obs;
  for (auto& c : obs) c = Eigen::Vector2d(320, 240);
  std::unique_ptr<ceres::CostFunction> analytic(SurveyTagCost::Create(&cam, T_bc, 0.2, obs));
  double r[8], J0[48], J1[32], J2[24];
  EXPECT_FALSE(evaluate(*analytic, frame, q, t, r, J0, J1, J2));
}

// A small survey: 40 frames along x (angle-axis + position), 3 tags ahead,
// noisy corners, a Cauchy loss, a planar prior on every frame, the first
// frame held. The tag covariances by the Schur complement equal Ceres's
// (sparse QR of the whole Jacobian), to 1e-6 relative.
TEST(SurveyCovariance, SchurComplementEqualsCeresCovariance) {
  const CameraModel cam = makeCamera(DistortionModel::kPlumbBob);
  Pose3 T_bc = Pose3::Identity();
  T_bc.linear() << 0, 0, 1, -1, 0, 0, 0, -1, 0;  // optical z = base x
  T_bc.translation() = Eigen::Vector3d(0.3, 0.0, 0.5);
  std::mt19937 rng(3);
  std::normal_distribution<double> noise(0.0, 0.3);
  std::vector<std::array<double, 6>> frames(40);
  for (int f = 0; f < 40; ++f) frames[f] = {0, 0, 0.01 * f, 0.1 * f, 0.02 * f, 0};
  std::vector<Pose3> tags_true;
  for (int j = 0; j < 3; ++j) {
    Pose3 T = Pose3::Identity();  // facing -x (towards the frames), turned a little
    T.linear() = Eigen::AngleAxisd(0.2 * j, Eigen::Vector3d::UnitZ()) *
                 (Eigen::Matrix3d() << 0, 0, -1, 1, 0, 0, 0, -1, 0).finished();
    T.translation() = Eigen::Vector3d(9.0, -1.0 + j, 0.8 + 0.3 * j);
    tags_true.push_back(T);
  }
  std::vector<std::array<double, 4>> q(3);
  std::vector<std::array<double, 3>> t(3);
  for (int j = 0; j < 3; ++j) {
    const Eigen::Quaterniond qq(tags_true[j].linear());
    q[j] = {qq.x(), qq.y(), qq.z(), qq.w()};
    t[j] = {tags_true[j].translation().x() + 0.01, tags_true[j].translation().y(), tags_true[j].translation().z()};
  }
  ceres::Problem problem;
  ceres::CauchyLoss* loss = new ceres::CauchyLoss(1.0);  // owned by the problem (shared)
  for (int f = 0; f < 40; ++f) {
    Eigen::Matrix3d R;
    ceres::AngleAxisToRotationMatrix(frames[f].data(), ceres::ColumnMajorAdapter3x3(R.data()));
    const Pose3 T_mb = Eigen::Translation3d(frames[f][3], frames[f][4], frames[f][5]) * Eigen::Quaterniond(R);
    for (int j = 0; j < 3; ++j) {
      TagCornersPx obs;
      const auto corners = tagCornersInTag(0.2);
      for (int k = 0; k < 4; ++k) {
        Eigen::Vector2d px;
        ASSERT_TRUE(cam.project((T_mb * T_bc).inverse() * tags_true[j] * corners[k], &px));
        obs[k] = px + Eigen::Vector2d(noise(rng), noise(rng));
      }
      problem.AddResidualBlock(SurveyTagCost::Create(&cam, T_bc, 0.2, obs), loss, frames[f].data(), q[j].data(),
                               t[j].data());
    }
    problem.AddResidualBlock(calib::PlanarPriorCost::Create(0.0, 0.005, 0.005), nullptr, frames[f].data());
  }
  for (int j = 0; j < 3; ++j) ceres_compat::setEigenQuaternion(&problem, q[j].data());
  problem.SetParameterBlockConstant(frames[0].data());
  ceres::Solver::Options so;
  so.linear_solver_type = ceres::SPARSE_NORMAL_CHOLESKY;
  ceres::Solver::Summary summary;
  ceres::Solve(so, &problem, &summary);
  ASSERT_TRUE(summary.IsSolutionUsable());

  std::vector<calib::PoseBlocks> poses;
  for (int j = 0; j < 3; ++j) poses.push_back({q[j].data(), t[j].data()});
  std::vector<Cov6> schur, reference;
  ASSERT_TRUE(schurPoseCovariances(&problem, poses, &schur));
  ASSERT_TRUE(calib::poseCovariances(&problem, poses, 1, &reference));
  for (int j = 0; j < 3; ++j) {
    EXPECT_GT(reference[j](0, 0), 0.0);
    EXPECT_LT((schur[j] - reference[j]).norm(), 1e-6 * reference[j].norm()) << "tag " << j << "\n"
                                                                            << schur[j] << "\n"
                                                                            << reference[j];
  }
  // Nothing holds the gauge (x, y, yaw free under the planar prior):
  // rank-deficient, and said so.
  problem.SetParameterBlockVariable(frames[0].data());
  EXPECT_FALSE(schurPoseCovariances(&problem, poses, &schur));
}

}  // namespace
}  // namespace visualloc::survey
