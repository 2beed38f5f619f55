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

  static ceres::CostFunction* Create(const CameraModel* camera, const Pose3& T_base_camera, double tag_size_m,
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

}  // namespace visualloc::survey
