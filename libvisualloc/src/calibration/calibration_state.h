// Internal: the unknowns of the extrinsic calibration and the resolved
// observations, shared by initialisation, problem building and covariance.
//
// Parameter layout (what Ceres sees):
//   camera / tag pose: q[4] Eigen layout [x, y, z, w] (EigenQuaternion
//     manifold, core/ceres_compat.h) + t[3] [m]; T_base_camera resp. T_map_tag.
//   frame pose T_map_base: one block of 6, [angle-axis (3, rad), t (3, m)],
//     one block so that the Schur solvers can eliminate it as a whole, and no
//     manifold needed (angle-axis is regular for |angle| < 2 pi).
//   camera intrinsics (--refine-intrinsics): one block of kIntrinsicsBlock
//     values [fx, fy, cx, cy (px), distortion coefficients (unitless)]
//     (CameraModel::packIntrinsics order), padded with zeros held constant
//     for models with fewer coefficients.
#pragma once

#include <array>
#include <cmath>
#include <cstddef>
#include <limits>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "visualloc/camera/rig.h"
#include "visualloc/core/tag_geometry.h"
#include "visualloc/core/time.h"
#include "visualloc/core/transform.h"
#include "visualloc/map/tag_map.h"

namespace visualloc::calib {

struct QuatPose {
  double q[4] = {0, 0, 0, 1};  // [x, y, z, w]
  double t[3] = {0, 0, 0};
};

struct FramePose {
  double x[6] = {0, 0, 0, 0, 0, 0};  // angle-axis [rad], translation [m]
};

inline QuatPose toQuatPose(const Pose3& T) {
  QuatPose p;
  const Eigen::Quaterniond q(T.linear());
  p.q[0] = q.x(); p.q[1] = q.y(); p.q[2] = q.z(); p.q[3] = q.w();
  for (int i = 0; i < 3; ++i) p.t[i] = T.translation()[i];
  return p;
}

inline Pose3 fromQuatPose(const QuatPose& p) {
  return makePose(Eigen::Vector3d(p.t[0], p.t[1], p.t[2]),
                  Eigen::Quaterniond(p.q[3], p.q[0], p.q[1], p.q[2]));  // Eigen: (w, x, y, z)
}

inline FramePose toFramePose(const Pose3& T) {
  FramePose f;
  const Eigen::AngleAxisd aa(T.linear());
  const Eigen::Vector3d v = aa.angle() * aa.axis();
  for (int i = 0; i < 3; ++i) {
    f.x[i] = v[i];
    f.x[3 + i] = T.translation()[i];
  }
  return f;
}

inline Pose3 fromFramePose(const FramePose& f) {
  const Eigen::Vector3d v(f.x[0], f.x[1], f.x[2]);
  const double angle = v.norm();
  Pose3 T = Pose3::Identity();
  if (angle > 1e-15) T.linear() = Eigen::AngleAxisd(angle, v / angle).toRotationMatrix();
  T.translation() = Eigen::Vector3d(f.x[3], f.x[4], f.x[5]);
  return T;
}

// One usable sighting, resolved to indices.
struct Observation {
  std::size_t sighting = 0;  // index into the caller's sightings
  int camera = 0;            // rig index
  int tag = 0;               // map index
  int frame = -1;            // index into State::frames
  TagCornersPx corners_px;   // raw pixels
};

struct Frame {
  TimeNs stamp_ns = 0;
  std::vector<int> observations;  // indices into the observation list
  FramePose pose;                 // T_map_base
};

// An odometry increment between two frames: D = T_base_i^-1 T_base_j, kept
// as the odometry's own steps between its samples (the first and last
// interpolated at the frame stamps), so that the systematic errors can be
// corrected step by step (OdometryCost), and with the noise of the composed
// increment (odometry_links.h).
struct OdometryLink {
  int frame_i = 0;
  int frame_j = 0;
  Pose3 increment = Pose3::Identity();  // the composition of `steps`
  std::vector<Pose3> steps;
  // Planar error (x [m], y [m], yaw [rad], in frame j): r = sqrt_info * e,
  // sqrt_info^T sqrt_info = the inverse of its covariance.
  Eigen::Matrix3d sqrt_info = Eigen::Matrix3d::Identity();
  double sigma_z_m = 1.0;       // out of the plane: height
  double sigma_tilt_rad = 1.0;  // roll, pitch
};

constexpr int kIntrinsicsBlock = CameraModel::kMaxIntrinsics;

struct State {
  std::vector<QuatPose> cameras;  // T_base_camera, rig order
  // Per camera: its intrinsics as a parameter block of kIntrinsicsBlock
  // values when they are estimated (--refine-intrinsics), else empty (the
  // rig's model is used as it is).
  std::vector<std::vector<double>> intrinsics;
  std::vector<QuatPose> tags;     // T_map_tag, map order
  std::vector<Frame> frames;
  // Systematic odometry errors [translation scale, yaw drift rad/m, yaw
  // scale] (cost_functions.h, OdometryCost).
  double odometry_bias[3] = {1.0, 0.0, 1.0};
};

// Corner residuals (projected - observed, px) of one observation with the
// robot at T_map_base and the state's extrinsics, intrinsics and map. Returns false when
// a corner lies outside the camera model's domain (CameraModel::project:
// behind a pinhole camera, beyond an equidistant lens's largest angle).
inline bool observationResiduals(const Rig& rig, const TagMap& map, const State& state,
                                 const Observation& o, const Pose3& T_map_base,
                                 std::array<Eigen::Vector2d, 4>* res) {
  const Pose3 T_camera_map = (T_map_base * fromQuatPose(state.cameras[o.camera])).inverse();
  const Pose3 T_map_tag = fromQuatPose(state.tags[o.tag]);
  const auto corners = tagCornersInTag(map.tags()[o.tag].size_m);
  const CameraModel& model = rig.cameras[o.camera].model;
  const bool estimated = static_cast<std::size_t>(o.camera) < state.intrinsics.size() &&
                         !state.intrinsics[o.camera].empty();
  for (int k = 0; k < 4; ++k) {
    const Eigen::Vector3d p = T_camera_map * (T_map_tag * corners[k]);
    Eigen::Vector2d px;
    if (estimated) {  // the state's intrinsics, the rig model's domain (as the costs)
      if (!model.canProject(p)) return false;
      CameraModel::projectWithIntrinsics(model.intrinsics().model, state.intrinsics[o.camera].data(), p.data(),
                                         px.data());
    } else if (!model.project(p, &px)) {
      return false;
    }
    (*res)[k] = px - o.corners_px[k];
  }
  return true;
}

// RMS corner residual [px] of one observation; +infinity when behind the camera.
inline double observationRms(const Rig& rig, const TagMap& map, const State& state,
                             const Observation& o, const Pose3& T_map_base) {
  std::array<Eigen::Vector2d, 4> r;
  if (!observationResiduals(rig, map, state, o, T_map_base, &r))
    return std::numeric_limits<double>::infinity();
  double s = 0.0;
  for (const auto& e : r) s += e.squaredNorm();
  return std::sqrt(s / 4.0);
}

// The same with the robot at its frame's pose in the state.
inline double observationRms(const Rig& rig, const TagMap& map, const State& state,
                             const Observation& o) {
  return observationRms(rig, map, state, o, fromFramePose(state.frames[o.frame].pose));
}

}  // namespace visualloc::calib
