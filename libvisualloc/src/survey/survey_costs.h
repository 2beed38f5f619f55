// Internal: the survey's sighting cost. The calibration's RefinedTagCost
// (calibration/cost_functions.h) with the extrinsic T_base_camera held: it is
// a constant of the functor, not a parameter block, so that automatic
// differentiation carries 13 derivatives (frame 6, tag rotation 4, tag
// position 3) instead of 20 (the profile of a survey: ~60 % of its time was
// spent in the Jet arithmetic of the sighting costs).
#pragma once

#include <ceres/ceres.h>
#include <ceres/rotation.h>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include <array>
#include <cmath>

#include "visualloc/camera/camera_model.h"
#include "visualloc/core/tag_geometry.h"
#include "visualloc/core/transform.h"

namespace visualloc::survey {

// Corner k of tag j seen by a camera at T_base_camera from the frame pose
// T_map_base (angle-axis [rad], translation [m]; calibration_state.h):
//   r = project(R_cb (R_mb^T (R_mt c_k + t_mt - t_mb)) + t_cb) - observed [px]
// with R_cb = R_bc^T, t_cb = -R_bc^T t_bc (8 values, u0 v0 .. u3 v3). A corner
// outside the camera model's domain fails the evaluation (a step Ceres
// rejects), as in the calibration.
class SurveyTagCost {
 public:
  SurveyTagCost(const CameraModel* camera, const Pose3& T_base_camera, double tag_size_m,
                const TagCornersPx& observed_px)
      : camera_(camera), corners_tag_(tagCornersInTag(tag_size_m)), observed_(observed_px) {
    R_cb_ = T_base_camera.linear().transpose();
    t_cb_ = -(R_cb_ * T_base_camera.translation());
  }

  template <typename T>
  bool operator()(const T* frame_pose, const T* q_mt, const T* t_mt, T* r) const {
    using M3 = Eigen::Matrix<T, 3, 3>;
    using V3 = Eigen::Matrix<T, 3, 1>;
    M3 R_mb;
    ceres::AngleAxisToRotationMatrix(frame_pose, ceres::ColumnMajorAdapter3x3(R_mb.data()));
    const V3 t_mb(frame_pose[3], frame_pose[4], frame_pose[5]);
    const M3 R_cm = R_cb_.cast<T>() * R_mb.transpose();
    const V3 t_cm = t_cb_.cast<T>() - R_cm * t_mb;
    const Eigen::Map<const Eigen::Quaternion<T>> q(q_mt);
    const M3 R_ct = R_cm * q.toRotationMatrix();
    const V3 t_ct = R_cm * V3(t_mt[0], t_mt[1], t_mt[2]) + t_cm;
    for (int k = 0; k < 4; ++k) {
      const V3 p = R_ct * corners_tag_[k].cast<T>() + t_ct;
      if (!camera_->canProjectT(p.data())) return false;
      T px[2];
      camera_->projectT(p.data(), px);
      r[2 * k] = px[0] - T(observed_[k][0]);
      r[2 * k + 1] = px[1] - T(observed_[k][1]);
    }
    return true;
  }

  // The cost the survey uses: the analytic one below (same residuals).
  static ceres::CostFunction* Create(const CameraModel* camera, const Pose3& T_base_camera, double tag_size_m,
                                     const TagCornersPx& observed_px);
  // The same by automatic differentiation (the reference the analytic
  // Jacobian is tested against: survey_costs_test.cc).
  static ceres::CostFunction* CreateAutoDiff(const CameraModel* camera, const Pose3& T_base_camera, double tag_size_m,
                                             const TagCornersPx& observed_px) {
    return new ceres::AutoDiffCostFunction<SurveyTagCost, 8, 6, 4, 3>(
        new SurveyTagCost(camera, T_base_camera, tag_size_m, observed_px));
  }

 private:
  const CameraModel* camera_;  // not owned; outlives the problem
  const std::array<Eigen::Vector3d, 4> corners_tag_;
  const TagCornersPx observed_;
  Eigen::Matrix3d R_cb_;
  Eigen::Vector3d t_cb_;
};

// SurveyTagCost with its Jacobian written out (a survey spends most of its
// time evaluating these: automatic differentiation carried 13 derivatives
// through the whole chain; here only the camera model's 2x3 projection
// Jacobian is differentiated, by CameraModel::project). With
//   X = R(q) c_k + t_mt (corner, map), v = X - t_mb, y = R_mb^T v (base),
//   p = R_cb y + t_cb (camera), r = project(p) - observed:
//   dr/dp = J (2x3, the camera model)
//   dp/dw = R_cb R_mb^T [v]x J_l(w)   (w the frame's angle-axis, J_l the
//                                      left Jacobian of SO(3): R(w + dw) =
//                                      exp(J_l dw) R(w))
//   dp/dt_mb = -R_cb R_mb^T,  dp/dt_mt = R_cb R_mb^T
//   dp/dq = R_cb R_mb^T dX/dq, with R(q) c = c + 2 q_w (u x c) + 2 u x (u x c)
//           (u = q_xyz; Eigen's toRotationMatrix, the same polynomial), so
//           dX/dq_w = 2 u x c, dX/du = -2 q_w [c]x + 2 ((u.c) I + u c^T - 2 c u^T)
//   (Ceres's EigenQuaternion manifold then maps the 4 to 3 tangent values).
// A corner outside the camera model's domain fails the evaluation.
class SurveyTagCostAnalytic : public ceres::SizedCostFunction<8, 6, 4, 3> {
 public:
  SurveyTagCostAnalytic(const CameraModel* camera, const Pose3& T_base_camera, double tag_size_m,
                        const TagCornersPx& observed_px)
      : camera_(camera), corners_tag_(tagCornersInTag(tag_size_m)), observed_(observed_px) {
    R_cb_ = T_base_camera.linear().transpose();
    t_cb_ = -(R_cb_ * T_base_camera.translation());
  }

  bool Evaluate(double const* const* parameters, double* residuals, double** jacobians) const override {
    const double* x = parameters[0];
    const Eigen::Map<const Eigen::Quaterniond> q(parameters[1]);
    const Eigen::Map<const Eigen::Vector3d> t_mt(parameters[2]);
    Eigen::Matrix3d R_mb;
    ceres::AngleAxisToRotationMatrix(x, ceres::ColumnMajorAdapter3x3(R_mb.data()));
    const Eigen::Vector3d t_mb(x[3], x[4], x[5]);
    const Eigen::Matrix3d R_cm = R_cb_ * R_mb.transpose();
    const Eigen::Matrix3d R_mt = q.toRotationMatrix();
    const bool want = jacobians != nullptr;
    Eigen::Matrix3d Jl = Eigen::Matrix3d::Identity();
    if (want && jacobians[0]) Jl = leftJacobian(Eigen::Vector3d(x[0], x[1], x[2]));
    const Eigen::Vector3d u = q.vec();
    const double qw = q.w();
    for (int k = 0; k < 4; ++k) {
      const Eigen::Vector3d& c = corners_tag_[k];
      const Eigen::Vector3d X = R_mt * c + t_mt;
      const Eigen::Vector3d v = X - t_mb;
      const Eigen::Vector3d p = R_cm * v + t_cb_;
      Eigen::Vector2d px;
      Eigen::Matrix<double, 2, 3> J;
      if (!camera_->project(p, &px, want ? &J : nullptr)) return false;
      residuals[2 * k] = px.x() - observed_[k].x();
      residuals[2 * k + 1] = px.y() - observed_[k].y();
      if (!want) continue;
      const Eigen::Matrix<double, 2, 3> JR = J * R_cm;  // d r / d (a map-frame displacement of the corner)
      if (jacobians[0]) {
        Eigen::Map<Eigen::Matrix<double, 8, 6, Eigen::RowMajor>> Jf(jacobians[0]);
        Jf.block<2, 3>(2 * k, 0) = JR * skew(v) * Jl;
        Jf.block<2, 3>(2 * k, 3) = -JR;
      }
      if (jacobians[1]) {
        Eigen::Map<Eigen::Matrix<double, 8, 4, Eigen::RowMajor>> Jq(jacobians[1]);
        Eigen::Matrix<double, 3, 4> dX;  // columns q_x q_y q_z q_w (Eigen's storage order)
        dX.leftCols<3>() = -2.0 * qw * skew(c) +
                           2.0 * (u.dot(c) * Eigen::Matrix3d::Identity() + u * c.transpose() - 2.0 * c * u.transpose());
        dX.col(3) = 2.0 * u.cross(c);
        Jq.block<2, 4>(2 * k, 0) = JR * dX;
      }
      if (jacobians[2]) {
        Eigen::Map<Eigen::Matrix<double, 8, 3, Eigen::RowMajor>> Jt(jacobians[2]);
        Jt.block<2, 3>(2 * k, 0) = JR;
      }
    }
    return true;
  }

 private:
  static Eigen::Matrix3d skew(const Eigen::Vector3d& a) {
    Eigen::Matrix3d m;
    m << 0, -a.z(), a.y(), a.z(), 0, -a.x(), -a.y(), a.x(), 0;
    return m;
  }
  // J_l(w) = I + (1 - cos th) / th^2 [w]x + (th - sin th) / th^3 [w]x^2
  // (series below 1e-4 rad).
  static Eigen::Matrix3d leftJacobian(const Eigen::Vector3d& w) {
    const double th2 = w.squaredNorm(), th = std::sqrt(th2);
    const Eigen::Matrix3d W = skew(w);
    double a, b;
    if (th < 1e-4) {
      a = 0.5 - th2 / 24.0;
      b = 1.0 / 6.0 - th2 / 120.0;
    } else {
      a = (1.0 - std::cos(th)) / th2;
      b = (th - std::sin(th)) / (th2 * th);
    }
    return Eigen::Matrix3d::Identity() + a * W + b * W * W;
  }

  const CameraModel* camera_;  // not owned; outlives the problem
  const std::array<Eigen::Vector3d, 4> corners_tag_;
  const TagCornersPx observed_;
  Eigen::Matrix3d R_cb_;
  Eigen::Vector3d t_cb_;
};

inline ceres::CostFunction* SurveyTagCost::Create(const CameraModel* camera, const Pose3& T_base_camera,
                                                  double tag_size_m, const TagCornersPx& observed_px) {
  return new SurveyTagCostAnalytic(camera, T_base_camera, tag_size_m, observed_px);
}

}  // namespace visualloc::survey
