// Test support for the calibration tests (header-only): a warehouse-like room
// with tags on its walls, a two-camera rig angled outwards, a planar loop
// trajectory, exact projections with Gaussian pixel noise, and noisy wheel
// odometry. Everything is constructed here, so tests compare against the
// truth they made.
#pragma once

#include <cmath>
#include <random>
#include <vector>

#include "visualloc/camera/rig.h"
#include "visualloc/core/sighting.h"
#include "visualloc/core/stamped_pose.h"
#include "visualloc/core/tag_geometry.h"
#include "visualloc/map/tag_map.h"
#include "visualloc/sim/odometry_simulator.h"

namespace visualloc::calib_test {

// Two / three normals drawn one by one, the last coordinate first: a
// function's arguments are evaluated in an unspecified order (gcc right to
// left, clang left to right), and a scene must not depend on the compiler.
inline Eigen::Vector2d normal2(std::normal_distribution<double>& n, std::mt19937& rng) {
  const double y = n(rng);
  const double x = n(rng);
  return {x, y};
}
inline Eigen::Vector3d normal3(std::normal_distribution<double>& n, std::mt19937& rng) {
  const double z = n(rng);
  const double y = n(rng);
  const double x = n(rng);
  return {x, y, z};
}

inline CameraModel sceneCamera() {
  CameraIntrinsics k;
  k.width_px = 640;
  k.height_px = 480;
  k.fx = k.fy = 420.0;
  k.cx = 319.5;
  k.cy = 239.5;
  k.model = DistortionModel::kPlumbBob;
  k.coefficients = {-0.08, 0.02, 0.0004, -0.0002, 0.0};
  return CameraModel(k);
}

// T_base_camera of a camera at (x, y, h) yawed by `yaw` (left +) and pitched
// up by `pitch_up`; optical frame z forward, x right, y down.
inline Pose3 mountedCamera(double x, double y, double h, double yaw, double pitch_up) {
  Eigen::Matrix3d R_base_optical;
  R_base_optical << 0, 0, 1, -1, 0, 0, 0, -1, 0;  // columns: optical x, y, z in base
  Pose3 T = Pose3::Identity();
  T.linear() = Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()).toRotationMatrix() *
               Eigen::AngleAxisd(-pitch_up, Eigen::Vector3d::UnitY()).toRotationMatrix() * R_base_optical;
  T.translation() = Eigen::Vector3d(x, y, h);
  return T;
}

inline Rig sceneRig() {
  Rig rig;
  rig.cameras.push_back(RigCamera{"left", sceneCamera(), mountedCamera(0.35, 0.12, 0.55, 0.6, 0.12)});
  rig.cameras.push_back(RigCamera{"right", sceneCamera(), mountedCamera(0.35, -0.12, 0.50, -0.6, 0.10)});
  return rig;
}

// A tag at `centre` whose face (tag z) points along `normal` (horizontal),
// tag y up.
inline MapTag wallTag(int id, const Eigen::Vector3d& centre, const Eigen::Vector3d& normal, double size = 0.2) {
  MapTag t;
  t.id = id;
  t.size_m = size;
  const Eigen::Vector3d z = normal.normalized(), y(0, 0, 1);
  Pose3 T = Pose3::Identity();
  T.linear().col(0) = y.cross(z);
  T.linear().col(1) = y;
  T.linear().col(2) = z;
  T.translation() = centre;
  t.T_map_tag = T;
  return t;
}

// A 16 m x 9 m room, tags every 1.6 m on its walls at 1.0 .. 1.9 m, facing in.
inline TagMap sceneMap() {
  TagMap map;
  map.default_size_m = 0.2;
  int id = 0;
  auto height = [&](int i) { return 1.0 + 0.3 * (i % 4); };
  for (double x = 0.8; x < 16.0; x += 1.6) {
    map.add(wallTag(id, {x, 0.0, height(id)}, {0, 1, 0})), ++id;
    map.add(wallTag(id, {x, 9.0, height(id)}, {0, -1, 0})), ++id;
  }
  for (double y = 0.8; y < 9.0; y += 1.6) {
    map.add(wallTag(id, {0.0, y, height(id)}, {1, 0, 0})), ++id;
    map.add(wallTag(id, {16.0, y, height(id)}, {-1, 0, 0})), ++id;
  }
  return map;
}

// T_map_base at time t [s] on a rounded-rectangle loop (3..13 x 2.5..6.5 m,
// corner radius 1.5 m) driven at speed_mps, base_link on the floor, heading
// along the path.
inline Pose3 loopPose(double t_s, double speed_mps = 0.6) {
  const double x0 = 3.0, x1 = 13.0, y0 = 2.5, y1 = 6.5, r = 1.5;
  const double lx = x1 - x0 - 2 * r, ly = y1 - y0 - 2 * r, arc = 0.5 * M_PI * r;
  const double perimeter = 2 * lx + 2 * ly + 4 * arc;
  double s = std::fmod(t_s * speed_mps, perimeter);
  Pose2 p;
  // Segments, counter-clockwise from the bottom edge.
  const double segs[8] = {lx, arc, ly, arc, lx, arc, ly, arc};
  const double corner_cx[4] = {x1 - r, x1 - r, x0 + r, x0 + r};
  const double corner_cy[4] = {y0 + r, y1 - r, y1 - r, y0 + r};
  for (int i = 0; i < 8; ++i) {
    if (s > segs[i] && i < 7) {
      s -= segs[i];
      continue;
    }
    const int side = i / 2;
    if (i % 2 == 0) {
      const double yaw = side * 0.5 * M_PI;
      const double sx[4] = {x0 + r, x1, x1 - r, x0};
      const double sy[4] = {y0, y0 + r, y1, y1 - r};
      p = Pose2{sx[side] + s * std::cos(yaw), sy[side] + s * std::sin(yaw), yaw};
    } else {
      const double a0 = -0.5 * M_PI + side * 0.5 * M_PI, a = a0 + s / r;
      p = Pose2{corner_cx[side] + r * std::cos(a), corner_cy[side] + r * std::sin(a), wrapAngle(a + 0.5 * M_PI)};
    }
    break;
  }
  return toPose3(p);  // heading along the path: a wheeled base does not slide sideways
}

struct SceneOptions {
  double duration_s = 50.0;
  double rate_hz = 5.0;
  double noise_px = 0.2;
  // Stamp offset of camera c [s] (unsynchronised when they differ); cameras
  // beyond the list have none.
  std::vector<double> camera_offsets_s;
  unsigned seed = 7;
};

// Sightings of every tag fully in view (corners >= 2 px inside, tag facing
// the camera, edge >= 12 px), stamps in ns from 1e9.
inline std::vector<Sighting> sceneSightings(const TagMap& map, const Rig& rig, const SceneOptions& o) {
  std::mt19937 rng(o.seed);
  std::normal_distribution<double> n01(0.0, 1.0);
  std::vector<Sighting> out;
  const int steps = static_cast<int>(o.duration_s * o.rate_hz);
  for (int i = 0; i < steps; ++i) {
    for (std::size_t c = 0; c < rig.cameras.size(); ++c) {
      const double t = i / o.rate_hz + (c < o.camera_offsets_s.size() ? o.camera_offsets_s[c] : 0.0);
      const Pose3 T_camera_map = (loopPose(t) * rig.cameras[c].T_base_camera).inverse();
      for (const MapTag& tag : map.tags()) {
        const Pose3 T_camera_tag = T_camera_map * tag.T_map_tag;
        if (T_camera_tag.translation().z() < 0.3 || T_camera_tag.translation().norm() > 9.0) continue;
        const Eigen::Vector3d view = T_camera_tag.translation().normalized();
        if (view.dot(T_camera_tag.linear().col(2)) > -0.25) continue;  // seen edge-on or from behind
        Sighting s;
        s.stamp_ns = 1000000000LL + secondsToNs(t);
        s.camera = rig.cameras[c].name;
        s.family = tag.family;
        s.tag_id = tag.id;
        bool ok = true;
        for (int k = 0; k < 4 && ok; ++k) {
          Eigen::Vector2d px;
          ok = rig.cameras[c].model.project(T_camera_tag * tagCornerInTag(k, tag.size_m), &px) &&
               rig.cameras[c].model.inImage(px, 2.0);
          s.corners_px[k] = px;
        }
        if (!ok || (s.corners_px[0] - s.corners_px[2]).norm() < 12.0 * std::sqrt(2.0)) continue;
        for (auto& px : s.corners_px) px += o.noise_px * normal2(n01, rng);
        out.push_back(s);
      }
    }
  }
  std::stable_sort(out.begin(), out.end(), [](const Sighting& a, const Sighting& b) { return a.stamp_ns < b.stamp_ns; });
  return out;
}

struct OdometryNoise {
  double scale_error = 0.005;       // wheels read 0.5 % long
  double yaw_drift_rad_per_m = 0.002;
  double yaw_noise_rad_per_sqrt_m = 0.0005;
  double xy_noise_m_per_sqrt_m = 0.001;
};

// Wheel odometry T_odom_base at rate_hz over [0, duration]: the true planar
// increments with a scale error, a yaw drift per metre and random noise.
inline std::vector<StampedPose> sceneOdometry(double duration_s, const OdometryNoise& noise = {},
                                              double rate_hz = 50.0, unsigned seed = 11) {
  std::mt19937 rng(seed);
  std::normal_distribution<double> n01(0.0, 1.0);
  std::vector<StampedPose> out;
  Pose2 odom{0, 0, 0};
  Pose2 previous = toPose2(loopPose(0.0));
  const int steps = static_cast<int>(duration_s * rate_hz) + 2;
  for (int i = 0; i < steps; ++i) {
    const double t = i / rate_hz;
    const Pose2 now = toPose2(loopPose(t));
    Pose2 d = between(previous, now);
    const double dist = std::hypot(d.x, d.y);
    d.x *= 1.0 + noise.scale_error;
    d.y *= 1.0 + noise.scale_error;
    d.yaw += noise.yaw_drift_rad_per_m * dist + noise.yaw_noise_rad_per_sqrt_m * std::sqrt(dist) * n01(rng);
    d.x += noise.xy_noise_m_per_sqrt_m * std::sqrt(dist) * n01(rng);  // along the wheels only
    odom = compose(odom, d);
    previous = now;
    out.push_back({1000000000LL + secondsToNs(t), toPose3(odom)});
  }
  return out;
}

// The same drive's odometry from the simulator's error model
// (sim/odometry_simulator.h: scale, turn scale, yaw drift and the four-term
// random walk of core/odometry_noise.h).
inline std::vector<StampedPose> sceneOdometrySim(double duration_s, const OdometryNoiseSpec& noise,
                                                 double rate_hz = 50.0, unsigned seed = 11) {
  OdometrySimulator odo(noise, seed);
  std::vector<StampedPose> out;
  Pose2 previous = toPose2(loopPose(0.0));
  const int steps = static_cast<int>(duration_s * rate_hz) + 2;
  for (int i = 0; i < steps; ++i) {
    const double t = i / rate_hz;
    const Pose2 now = toPose2(loopPose(t));
    if (i > 0) odo.step(between(previous, now));
    previous = now;
    out.push_back({1000000000LL + secondsToNs(t), toPose3(odo.pose())});
  }
  return out;
}

// `T` moved by `dist_m` along a random direction and turned by `angle_rad`
// about a random axis.
inline Pose3 perturbed(const Pose3& T, double dist_m, double angle_rad, unsigned seed) {
  std::mt19937 rng(seed);
  std::normal_distribution<double> n01(0.0, 1.0);
  const Eigen::Vector3d dir = normal3(n01, rng).normalized();
  const Eigen::Vector3d axis = normal3(n01, rng).normalized();
  Pose3 out = T;
  out.translation() += dist_m * dir;
  out.linear() = Eigen::AngleAxisd(angle_rad, axis).toRotationMatrix() * T.linear();
  return out;
}

}  // namespace visualloc::calib_test
