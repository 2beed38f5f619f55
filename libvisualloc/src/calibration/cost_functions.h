// Internal: the Ceres cost functors of the extrinsic calibration
// (maths in include/visualloc/calibration/extrinsic_calibration.h).
// Parameter layouts: calibration_state.h.
#pragma once

#include <ceres/ceres.h>
#include <ceres/rotation.h>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include <array>
#include <cmath>
#include <vector>

#include "calibration/calibration_state.h"
#include "visualloc/camera/camera_model.h"
#include "visualloc/core/tag_geometry.h"
#include "visualloc/core/transform.h"

namespace visualloc::calib {

// The map -> camera transform of one sighting, evaluated once for its four
// corners: p_camera = R_bc^T (R_mb^T (p_map - t_mb) - t_bc)
//                   = R_cm p_map + t_cm.
template <typename T>
struct MapToCamera {
  Eigen::Matrix<T, 3, 3> R_cm;
  Eigen::Matrix<T, 3, 1> t_cm;

  MapToCamera(const T* q_base_camera, const T* t_base_camera, const T* frame_pose) {
    Eigen::Matrix<T, 3, 3> R_mb;
    ceres::AngleAxisToRotationMatrix(frame_pose, ceres::ColumnMajorAdapter3x3(R_mb.data()));
    const Eigen::Map<const Eigen::Quaternion<T>> q_bc(q_base_camera);
    const Eigen::Matrix<T, 3, 3> R_cb = q_bc.conjugate().toRotationMatrix();
    const Eigen::Matrix<T, 3, 1> t_mb(frame_pose[3], frame_pose[4], frame_pose[5]);
    const Eigen::Matrix<T, 3, 1> t_bc(t_base_camera[0], t_base_camera[1], t_base_camera[2]);
    R_cm = R_cb * R_mb.transpose();
    t_cm = -(R_cm * t_mb) - R_cb * t_bc;
  }

  // Pixel of a map point; false (a step Ceres rejects) outside the camera
  // model's domain (CameraModel::canProjectT: behind a pinhole camera, beyond
  // an equidistant lens's largest angle, which may exceed 90 deg). The same
  // domain as observationRms, so that a sighting admitted to the problem can
  // always be evaluated at its start.
  bool project(const CameraModel& camera, const Eigen::Matrix<T, 3, 1>& p_map, T* px) const {
    const Eigen::Matrix<T, 3, 1> p_cam = R_cm * p_map + t_cm;
    if (!camera.canProjectT(p_cam.data())) return false;
    camera.projectT(p_cam.data(), px);
    return true;
  }
  // The same through intrinsics that are parameters (calibration_state.h
  // layout; --refine-intrinsics): the model's projection
  // (CameraModel::projectWithIntrinsics) and its domain at its rig values.
  bool project(const CameraModel& camera, const T* intrinsics, const Eigen::Matrix<T, 3, 1>& p_map, T* px) const {
    const Eigen::Matrix<T, 3, 1> p_cam = R_cm * p_map + t_cm;
    if (!camera.canProjectT(p_cam.data())) return false;
    CameraModel::projectWithIntrinsics(camera.intrinsics().model, intrinsics, p_cam.data(), px);
    return true;
  }
};

// The four corners of one tag sighting whose map position is known (map
// held fixed). Residual: projected - observed [px], 8 values (u0 v0 .. u3 v3).
// One block per sighting: the transforms are evaluated once for its corners,
// and the robust loss acts on the sighting (a wrong tag is wrong as a whole).
class FixedTagCost {
 public:
  FixedTagCost(const CameraModel* camera, const std::array<Eigen::Vector3d, 4>& corners_map,
               const TagCornersPx& observed_px)
      : camera_(camera), corners_map_(corners_map), observed_(observed_px) {}

  template <typename T>
  bool operator()(const T* q_bc, const T* t_bc, const T* frame_pose, T* r) const {
    const MapToCamera<T> T_cm(q_bc, t_bc, frame_pose);
    for (int k = 0; k < 4; ++k) {
      T px[2];
      if (!T_cm.project(*camera_, corners_map_[k].cast<T>(), px)) return false;
      r[2 * k] = px[0] - T(observed_[k][0]);
      r[2 * k + 1] = px[1] - T(observed_[k][1]);
    }
    return true;
  }

  // With the camera's intrinsics a parameter block (kIntrinsicsBlock values).
  template <typename T>
  bool operator()(const T* q_bc, const T* t_bc, const T* frame_pose, const T* intrinsics, T* r) const {
    const MapToCamera<T> T_cm(q_bc, t_bc, frame_pose);
    for (int k = 0; k < 4; ++k) {
      T px[2];
      if (!T_cm.project(*camera_, intrinsics, corners_map_[k].cast<T>(), px)) return false;
      r[2 * k] = px[0] - T(observed_[k][0]);
      r[2 * k + 1] = px[1] - T(observed_[k][1]);
    }
    return true;
  }

  static ceres::CostFunction* Create(const CameraModel* camera, const std::array<Eigen::Vector3d, 4>& corners_map,
                                     const TagCornersPx& observed_px) {
    return new ceres::AutoDiffCostFunction<FixedTagCost, 8, 4, 3, 6>(
        new FixedTagCost(camera, corners_map, observed_px));
  }
  static ceres::CostFunction* CreateWithIntrinsics(const CameraModel* camera,
                                                   const std::array<Eigen::Vector3d, 4>& corners_map,
                                                   const TagCornersPx& observed_px) {
    return new ceres::AutoDiffCostFunction<FixedTagCost, 8, 4, 3, 6, kIntrinsicsBlock>(
        new FixedTagCost(camera, corners_map, observed_px));
  }

 private:
  const CameraModel* camera_;  // not owned; outlives the problem
  const std::array<Eigen::Vector3d, 4> corners_map_;
  const TagCornersPx observed_;
};

// The same with the tag's pose T_map_tag unknown (map refinement):
// p_map = R_mt * corner_tag + t_mt.
class RefinedTagCost {
 public:
  RefinedTagCost(const CameraModel* camera, double tag_size_m, const TagCornersPx& observed_px)
      : camera_(camera), corners_tag_(tagCornersInTag(tag_size_m)), observed_(observed_px) {}

  template <typename T>
  bool operator()(const T* q_bc, const T* t_bc, const T* frame_pose, const T* q_mt, const T* t_mt,
                  T* r) const {
    const MapToCamera<T> T_cm(q_bc, t_bc, frame_pose);
    const Eigen::Map<const Eigen::Quaternion<T>> q(q_mt);
    const Eigen::Matrix<T, 3, 3> R_mt = q.toRotationMatrix();
    const Eigen::Matrix<T, 3, 1> t(t_mt[0], t_mt[1], t_mt[2]);
    for (int k = 0; k < 4; ++k) {
      const Eigen::Matrix<T, 3, 1> p = R_mt * corners_tag_[k].cast<T>() + t;
      T px[2];
      if (!T_cm.project(*camera_, p, px)) return false;
      r[2 * k] = px[0] - T(observed_[k][0]);
      r[2 * k + 1] = px[1] - T(observed_[k][1]);
    }
    return true;
  }

  // With the camera's intrinsics a parameter block (kIntrinsicsBlock values).
  template <typename T>
  bool operator()(const T* q_bc, const T* t_bc, const T* frame_pose, const T* q_mt, const T* t_mt,
                  const T* intrinsics, T* r) const {
    const MapToCamera<T> T_cm(q_bc, t_bc, frame_pose);
    const Eigen::Map<const Eigen::Quaternion<T>> q(q_mt);
    const Eigen::Matrix<T, 3, 3> R_mt = q.toRotationMatrix();
    const Eigen::Matrix<T, 3, 1> t(t_mt[0], t_mt[1], t_mt[2]);
    for (int k = 0; k < 4; ++k) {
      const Eigen::Matrix<T, 3, 1> p = R_mt * corners_tag_[k].cast<T>() + t;
      T px[2];
      if (!T_cm.project(*camera_, intrinsics, p, px)) return false;
      r[2 * k] = px[0] - T(observed_[k][0]);
      r[2 * k + 1] = px[1] - T(observed_[k][1]);
    }
    return true;
  }

  static ceres::CostFunction* Create(const CameraModel* camera, double tag_size_m, const TagCornersPx& observed_px) {
    return new ceres::AutoDiffCostFunction<RefinedTagCost, 8, 4, 3, 6, 4, 3>(
        new RefinedTagCost(camera, tag_size_m, observed_px));
  }
  static ceres::CostFunction* CreateWithIntrinsics(const CameraModel* camera, double tag_size_m,
                                                   const TagCornersPx& observed_px) {
    return new ceres::AutoDiffCostFunction<RefinedTagCost, 8, 4, 3, 6, 4, 3, kIntrinsicsBlock>(
        new RefinedTagCost(camera, tag_size_m, observed_px));
  }

 private:
  const CameraModel* camera_;
  const std::array<Eigen::Vector3d, 4> corners_tag_;
  const TagCornersPx observed_;
};

// An odometry increment D = (R_D, t_D) corrected for the systematic errors
// bias = [s, b, k] (OdometryCost): with d = b |t_D| + (k - 1) yaw(D),
//   R_C = Rz(d) R_D,  t_C = s Rz(d / 2) t_D
// (an odometry integrator sends the step along its mid-step heading, so a
// yaw error d over the step turns its chord by d / 2).
template <typename T>
void correctOdometry(const T* bias, const Eigen::Matrix3d& R_D, const Eigen::Vector3d& t_D, double dist_m,
                     double yaw_rad, Eigen::Matrix<T, 3, 3>* R_C, Eigen::Matrix<T, 3, 1>* t_C) {
  using std::cos;
  using std::sin;
  const T d = bias[1] * T(dist_m) + (bias[2] - T(1.0)) * T(yaw_rad);
  auto Rz = [](const T& a) {
    Eigen::Matrix<T, 3, 3> R = Eigen::Matrix<T, 3, 3>::Identity();
    R(0, 0) = cos(a);
    R(0, 1) = -sin(a);
    R(1, 0) = sin(a);
    R(1, 1) = cos(a);
    return R;
  };
  *R_C = Rz(d) * R_D.cast<T>();
  *t_C = bias[0] * (Rz(T(0.5) * d) * t_D.cast<T>());
}

// Odometry between frames i and j. Each odometry step D_m of the link
// (OdometryLink::steps) is corrected for the systematic errors of wheel
// odometry, bias = [s, b, k]: translation scale s, yaw drift b [rad/m] and
// yaw scale k (wheel radius and wheelbase errors of a differential drive),
// correctOdometry above; step by step, because a yaw error made turning on
// the spot turns all that is driven after it. C = C_1 ... C_n.
// Predicted increment P = inv(T_i) T_j; error e = [R_C^T (t_P - t_C),
// Log(R_C^T R_P)] (P = C Exp(e), in frame j; x forward, y left, z up);
// residual = [sqrt_info (e_x, e_y, e_yaw), e_z / sigma_z,
// (e_roll, e_pitch) / sigma_tilt] (6 values).
class OdometryCost {
 public:
  // Steps that together turn less than kMergeRad are corrected as one (the
  // chord rule of correctOdometry is then exact to < 1e-5 of their length):
  // a link between frames 1/30 s apart is one step, as cheap as the plain
  // increment; a link across a turn on the spot keeps its turn apart from
  // what is driven after it.
  static constexpr double kMergeRad = 0.035;

  explicit OdometryCost(const OdometryLink& link)
      : sqrt_info_(link.sqrt_info), inv_sigma_z_(1.0 / link.sigma_z_m), inv_sigma_tilt_(1.0 / link.sigma_tilt_rad) {
    Pose3 merged = Pose3::Identity();
    bool open = false;
    for (const Pose3& d : link.steps) {
      const Pose3 next = merged * d;
      if (open && std::abs(yawOf(next.linear())) > kMergeRad) {
        addStep(merged);
        merged = d;
      } else {
        merged = next;
      }
      open = true;
    }
    if (open) addStep(merged);
  }

  template <typename T>
  bool operator()(const T* pose_i, const T* pose_j, const T* bias, T* r) const {
    using M3 = Eigen::Matrix<T, 3, 3>;
    using V3 = Eigen::Matrix<T, 3, 1>;
    M3 R_i, R_j;
    ceres::AngleAxisToRotationMatrix(pose_i, ceres::ColumnMajorAdapter3x3(R_i.data()));
    ceres::AngleAxisToRotationMatrix(pose_j, ceres::ColumnMajorAdapter3x3(R_j.data()));
    const V3 t_i(pose_i[3], pose_i[4], pose_i[5]), t_j(pose_j[3], pose_j[4], pose_j[5]);
    const M3 R_P = R_i.transpose() * R_j;
    const V3 t_P = R_i.transpose() * (t_j - t_i);
    M3 R_C = M3::Identity();
    V3 t_C = V3::Zero();
    for (const Step& step : steps_) {
      M3 R_m;
      V3 t_m;
      correctOdometry(bias, step.R, step.t, step.dist_m, step.yaw_rad, &R_m, &t_m);
      t_C += R_C * t_m;
      R_C = R_C * R_m;
    }
    const V3 e_t = R_C.transpose() * (t_P - t_C);
    const M3 E = R_C.transpose() * R_P;
    T e_r[3];
    ceres::RotationMatrixToAngleAxis(ceres::ColumnMajorAdapter3x3(E.data()), e_r);
    const V3 e_planar(e_t[0], e_t[1], e_r[2]);
    const V3 r_planar = sqrt_info_.cast<T>() * e_planar;
    r[0] = r_planar[0];
    r[1] = r_planar[1];
    r[2] = r_planar[2];
    r[3] = e_t[2] * T(inv_sigma_z_);
    r[4] = e_r[0] * T(inv_sigma_tilt_);
    r[5] = e_r[1] * T(inv_sigma_tilt_);
    return true;
  }

  static ceres::CostFunction* Create(const OdometryLink& link) {
    return new ceres::AutoDiffCostFunction<OdometryCost, 6, 6, 6, 3>(new OdometryCost(link));
  }

 private:
  void addStep(const Pose3& d) {
    steps_.push_back({d.linear(), d.translation(), d.translation().norm(), yawOf(d.linear())});
  }

  struct Step {
    Eigen::Matrix3d R;
    Eigen::Vector3d t;
    double dist_m;
    double yaw_rad;
  };
  std::vector<Step> steps_;
  const Eigen::Matrix3d sqrt_info_;
  const double inv_sigma_z_;
  const double inv_sigma_tilt_;
};

// A weak prior on the odometry bias [s, b, k] around [1, 0, 1], so that it
// stays determined on runs that never turn (or never drive straight).
class OdometryBiasPriorCost {
 public:
  OdometryBiasPriorCost(double sigma_scale, double sigma_rad_per_m)
      : inv_sigma_scale_(1.0 / sigma_scale), inv_sigma_drift_(1.0 / sigma_rad_per_m) {}

  template <typename T>
  bool operator()(const T* bias, T* r) const {
    r[0] = (bias[0] - T(1.0)) * T(inv_sigma_scale_);
    r[1] = bias[1] * T(inv_sigma_drift_);
    r[2] = (bias[2] - T(1.0)) * T(inv_sigma_scale_);
    return true;
  }

  static ceres::CostFunction* Create(double sigma_scale, double sigma_rad_per_m) {
    return new ceres::AutoDiffCostFunction<OdometryBiasPriorCost, 3, 3>(
        new OdometryBiasPriorCost(sigma_scale, sigma_rad_per_m));
  }

 private:
  const double inv_sigma_scale_;
  const double inv_sigma_drift_;
};

// base_link on the floor: z of T_map_base near z0, and its z axis vertical
// (the x, y components of R e_z, i.e. about pitch and -roll, near 0).
class PlanarPriorCost {
 public:
  PlanarPriorCost(double z0_m, double sigma_z_m, double sigma_tilt_rad)
      : z0_(z0_m), inv_sigma_z_(1.0 / sigma_z_m), inv_sigma_tilt_(1.0 / sigma_tilt_rad) {}

  template <typename T>
  bool operator()(const T* pose, T* r) const {
    const T ez[3] = {T(0), T(0), T(1)};
    T up[3];
    ceres::AngleAxisRotatePoint(pose, ez, up);
    r[0] = (pose[5] - T(z0_)) * T(inv_sigma_z_);
    r[1] = up[0] * T(inv_sigma_tilt_);
    r[2] = up[1] * T(inv_sigma_tilt_);
    return true;
  }

  static ceres::CostFunction* Create(double z0_m, double sigma_z_m, double sigma_tilt_rad) {
    return new ceres::AutoDiffCostFunction<PlanarPriorCost, 3, 6>(
        new PlanarPriorCost(z0_m, sigma_z_m, sigma_tilt_rad));
  }

 private:
  const double z0_;
  const double inv_sigma_z_;
  const double inv_sigma_tilt_;
};

// A prior holding a pose block (q, t) near a value: the surveyed tag poses
// with refine_map, and a weak one that locates the unobservable directions
// when the covariance is rank-deficient.
// residual = [(t - t0) / sigma_m, 2 vec(q0^-1 q) / sigma_rad].
class PosePriorCost {
 public:
  PosePriorCost(const Eigen::Quaterniond& q0, const Eigen::Vector3d& t0, double sigma_m, double sigma_rad)
      : q0_inv_(q0.conjugate()), t0_(t0), inv_sigma_m_(1.0 / sigma_m), inv_sigma_rad_(1.0 / sigma_rad) {}

  template <typename T>
  bool operator()(const T* q, const T* t, T* r) const {
    const Eigen::Map<const Eigen::Quaternion<T>> qm(q);
    const Eigen::Quaternion<T> dq = q0_inv_.cast<T>() * qm;
    const T sign = dq.w() < T(0) ? T(-1) : T(1);
    for (int k = 0; k < 3; ++k) {
      r[k] = (t[k] - T(t0_[k])) * T(inv_sigma_m_);
      r[3 + k] = T(2.0) * sign * dq.vec()[k] * T(inv_sigma_rad_);
    }
    return true;
  }

  static ceres::CostFunction* Create(const Eigen::Quaterniond& q0, const Eigen::Vector3d& t0, double sigma_m,
                                     double sigma_rad) {
    return new ceres::AutoDiffCostFunction<PosePriorCost, 6, 4, 3>(
        new PosePriorCost(q0, t0, sigma_m, sigma_rad));
  }

 private:
  const Eigen::Quaterniond q0_inv_;
  const Eigen::Vector3d t0_;
  const double inv_sigma_m_;
  const double inv_sigma_rad_;
};

// A weak prior holding the estimated intrinsics near their rig values
// (residual (x - x0) / sigma per value; sigma 0 = no residual, for the
// padding): like the extrinsics' weak prior, negligible against the
// sightings in any direction they determine, and what keeps the covariance
// computable where they determine nothing.
class IntrinsicsPriorCost {
 public:
  IntrinsicsPriorCost(const std::vector<double>& x0, const std::vector<double>& sigma) {
    for (int i = 0; i < kIntrinsicsBlock; ++i) {
      x0_[i] = x0[i];
      inv_sigma_[i] = sigma[i] > 0.0 ? 1.0 / sigma[i] : 0.0;
    }
  }

  template <typename T>
  bool operator()(const T* x, T* r) const {
    for (int i = 0; i < kIntrinsicsBlock; ++i) r[i] = (x[i] - T(x0_[i])) * T(inv_sigma_[i]);
    return true;
  }

  static ceres::CostFunction* Create(const std::vector<double>& x0, const std::vector<double>& sigma) {
    return new ceres::AutoDiffCostFunction<IntrinsicsPriorCost, kIntrinsicsBlock, kIntrinsicsBlock>(
        new IntrinsicsPriorCost(x0, sigma));
  }

 private:
  double x0_[kIntrinsicsBlock];
  double inv_sigma_[kIntrinsicsBlock];
};

}  // namespace visualloc::calib
