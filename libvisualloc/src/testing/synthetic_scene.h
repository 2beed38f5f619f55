// Test support (header-only, tests only): a small rig and map, and exact
// projections of tag corners, so that tests compare against ground truth
// they construct themselves.
#pragma once

#include <optional>
#include <random>
#include <vector>

#include "visualloc/camera/rig.h"
#include "visualloc/core/tag_geometry.h"
#include "visualloc/map/tag_map.h"
#include "visualloc/pose/joint_pose.h"

namespace visualloc::testing {

// A 640x480, ~60 deg HFOV camera with mild plumb_bob distortion.
inline CameraModel testCamera() {
  CameraIntrinsics k;
  k.width_px = 640;
  k.height_px = 480;
  k.fx = k.fy = 554.0;
  k.cx = 319.5;
  k.cy = 239.5;
  k.model = DistortionModel::kPlumbBob;
  k.coefficients = {-0.05, 0.01, 0.0005, -0.0003, 0.0};
  return CameraModel(k);
}

// T_base_camera of a forward camera at height h, yawed by `yaw` (left +),
// optical frame z forward, x right, y down.
inline Pose3 forwardCamera(double x, double y, double h, double yaw) {
  Eigen::Matrix3d R_base_optical;
  R_base_optical << 0, 0, 1, -1, 0, 0, 0, -1, 0;  // columns: optical x,y,z in base
  Pose3 T = Pose3::Identity();
  T.linear() = Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()).toRotationMatrix() * R_base_optical;
  T.translation() = Eigen::Vector3d(x, y, h);
  return T;
}

inline Rig testRig() {
  Rig rig;
  rig.cameras.push_back(RigCamera{"left", testCamera(), forwardCamera(0.3, 0.1, 0.5, 0.5)});
  rig.cameras.push_back(RigCamera{"right", testCamera(), forwardCamera(0.3, -0.1, 0.5, -0.5)});
  return rig;
}

// A tag on a wall facing -x (its z axis points to -x, i.e. towards a viewer at
// smaller x), centre at (x, y, z).
inline MapTag wallTag(int id, double x, double y, double z, double size = 0.2) {
  MapTag t;
  t.id = id;
  t.size_m = size;
  Eigen::Matrix3d R;  // tag x -> map +y? facing -x: z_tag = -x_map, y_tag = z_map, x_tag = z x... right-handed
  const Eigen::Vector3d z_tag(-1, 0, 0), y_tag(0, 0, 1);
  const Eigen::Vector3d x_tag = y_tag.cross(z_tag);
  R.col(0) = x_tag;
  R.col(1) = y_tag;
  R.col(2) = z_tag;
  t.T_map_tag = Pose3::Identity();
  t.T_map_tag.linear() = R;
  t.T_map_tag.translation() = Eigen::Vector3d(x, y, z);
  return t;
}

// The tag's corners in camera `cam` of `rig` with the robot at T_map_base,
// with Gaussian pixel noise; nullopt if a corner is behind or outside the image.
inline std::optional<TagCornersPx> projectTag(const Rig& rig, int cam, const Pose3& T_map_base, const MapTag& tag,
                                              double noise_px = 0.0, std::mt19937* rng = nullptr) {
  const Pose3 T_cam_map = (T_map_base * rig.cameras[cam].T_base_camera).inverse();
  TagCornersPx out;
  std::normal_distribution<double> n(0.0, 1.0);
  for (int k = 0; k < 4; ++k) {
    Eigen::Vector2d px;
    if (!rig.cameras[cam].model.project(T_cam_map * tag.T_map_tag * tagCornerInTag(k, tag.size_m), &px))
      return std::nullopt;
    if (!rig.cameras[cam].model.inImage(px, 1.0)) return std::nullopt;
    if (noise_px > 0 && rng) {
      // Drawn one by one, y first: a function's arguments are evaluated in an
      // unspecified order (gcc right to left, clang left to right), and the
      // noise must not depend on the compiler.
      const double ny = n(*rng);
      const double nx = n(*rng);
      px += noise_px * Eigen::Vector2d(nx, ny);
    }
    out[k] = px;
  }
  return out;
}

}  // namespace visualloc::testing
