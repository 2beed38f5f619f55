// Internal: the reprojection residual of one tag corner as a function of the
// planar robot pose (x, y, yaw) = T_map_base.
//
//   p_base = R(yaw)^T (p_map - (x, y, 0))        (base_link on the floor)
//   p_cam  = R_cam_base p_base + t_cam_base       (T_camera_base = inv(T_base_camera))
//   r      = (pi(p_cam) - u_observed) / sigma_px  (raw pixels, distortion included)
// A point outside the camera model's domain (CameraModel::canProjectT: behind
// a pinhole camera, beyond a fisheye's largest angle; a fisheye's points
// beyond 90 deg off its axis are inside it) makes the evaluation fail, which
// Ceres treats as an unusable step.
#pragma once

#include <cmath>

#include <ceres/ceres.h>

#include "visualloc/camera/camera_model.h"
#include "visualloc/core/transform.h"

namespace visualloc {

class PlanarReprojectionCost {
 public:
  PlanarReprojectionCost(const CameraModel* camera, const Pose3& T_camera_base,
                         const Eigen::Vector3d& p_map, const Eigen::Vector2d& observed_px,
                         double sigma_px)
      : camera_(camera),
        R_cam_base_(T_camera_base.linear()),
        t_cam_base_(T_camera_base.translation()),
        p_map_(p_map),
        observed_px_(observed_px),
        inv_sigma_(1.0 / sigma_px) {}

  template <typename T>
  bool operator()(const T* pose, T* residual) const {
    using std::cos;
    using std::sin;
    const T c = cos(pose[2]), s = sin(pose[2]);
    const T dx = T(p_map_.x()) - pose[0];
    const T dy = T(p_map_.y()) - pose[1];
    const T p_base[3] = {c * dx + s * dy, -s * dx + c * dy, T(p_map_.z())};
    T p_cam[3];
    for (int i = 0; i < 3; ++i)
      p_cam[i] = T(R_cam_base_(i, 0)) * p_base[0] + T(R_cam_base_(i, 1)) * p_base[1] +
                 T(R_cam_base_(i, 2)) * p_base[2] + T(t_cam_base_(i));
    if (!camera_->canProjectT(p_cam)) return false;
    T px[2];
    camera_->projectT(p_cam, px);
    residual[0] = (px[0] - T(observed_px_.x())) * T(inv_sigma_);
    residual[1] = (px[1] - T(observed_px_.y())) * T(inv_sigma_);
    return true;
  }

  static ceres::CostFunction* Create(const CameraModel* camera, const Pose3& T_camera_base,
                                     const Eigen::Vector3d& p_map, const Eigen::Vector2d& observed_px,
                                     double sigma_px) {
    return new ceres::AutoDiffCostFunction<PlanarReprojectionCost, 2, 3>(
        new PlanarReprojectionCost(camera, T_camera_base, p_map, observed_px, sigma_px));
  }

 private:
  const CameraModel* camera_;
  const Eigen::Matrix3d R_cam_base_;
  const Eigen::Vector3d t_cam_base_;
  const Eigen::Vector3d p_map_;
  const Eigen::Vector2d observed_px_;
  const double inv_sigma_;
};

// The prior on the planar pose, weighted by its square-root information L
// (L^T L = P^-1): r = L (x - x_prior), the yaw difference wrapped.
class PlanarPriorCost {
 public:
  PlanarPriorCost(const Pose2& prior, const Eigen::Matrix3d& sqrt_information)
      : prior_(prior), L_(sqrt_information) {}

  template <typename T>
  bool operator()(const T* pose, T* residual) const {
    using std::atan2;
    using std::cos;
    using std::sin;
    const T dyaw = pose[2] - T(prior_.yaw);
    const T d[3] = {pose[0] - T(prior_.x), pose[1] - T(prior_.y), atan2(sin(dyaw), cos(dyaw))};
    for (int i = 0; i < 3; ++i) residual[i] = T(L_(i, 0)) * d[0] + T(L_(i, 1)) * d[1] + T(L_(i, 2)) * d[2];
    return true;
  }

  static ceres::CostFunction* Create(const Pose2& prior, const Eigen::Matrix3d& sqrt_information) {
    return new ceres::AutoDiffCostFunction<PlanarPriorCost, 3, 3>(new PlanarPriorCost(prior, sqrt_information));
  }

 private:
  const Pose2 prior_;
  const Eigen::Matrix3d L_;
};

}  // namespace visualloc
