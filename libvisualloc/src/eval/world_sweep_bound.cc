// The lower bound on a simulated run's localization error (world_sweep.h,
// sweepLowerBound): what no estimator fed the same sightings and odometry
// can beat, so that "the fisheye rig is worse than 1.5x the pinhole rig" can
// be told apart as a fault of the filter or a limit of the sightings.
//
// A posterior Cramer-Rao bound by the information recursion along the TRUE
// trajectory: the planar pose (x, y, yaw) in the map, propagated with the
// true odometry increments and the world's own odometry random walk
// (core/odometry_noise.h, as sim/odometry_simulator.cc draws it: distance
// noise along the chord, heading noise, the chord turned by half the heading
// error), and updated with every sighting of a mapped tag: the Jacobian of
// its four corners [px] with respect to the pose, at the truth, by central
// differences through the camera model, weighted by the simulator's corner
// noise (independent pixel_noise_px per coordinate plus the shift common to
// a tag's four corners, corner_noise_per_tag_px). Units: m, rad inside,
// deg out.
//
// What it leaves out makes it a lower bound still: the odometry's systematic
// errors (scale, turn scale, yaw drift) are taken as known (the ekf has to
// estimate them), the map as exact, every sighting as correctly identified.
// Sightings too close to the model's edge for the central difference (a
// corner outside its domain) are left out (they are a handful).
#include <algorithm>
#include <cmath>

#include <Eigen/Dense>

#include "eval/world_sweep.h"
#include "visualloc/core/odometry_noise.h"
#include "visualloc/core/tag_geometry.h"
#include "visualloc/sim/simulator.h"

namespace visualloc {
namespace {

using Mat3 = Eigen::Matrix3d;

// T_map_base moved by (dx, dy) in the map and turned by dyaw about its own z.
Pose3 perturbed(const Pose3& T, const Eigen::Vector3d& d) {
  Pose3 out = T;
  out.translation() += Eigen::Vector3d(d.x(), d.y(), 0.0);
  out.linear() = Eigen::AngleAxisd(d.z(), Eigen::Vector3d::UnitZ()).toRotationMatrix() * T.linear();
  return out;
}

// Information [1/m^2, 1/(m rad), 1/rad^2] of one sighting about the robot's
// planar pose at T_map_base; false when a corner leaves the camera's domain.
bool sightingInformation(const SimulatedRun& run, const Sighting& s, const Pose3& T_map_base, Mat3* info) {
  const MapTag* tag = run.map.find(s.family, s.tag_id);
  const RigCamera* cam = run.rig.find(s.camera);
  if (!tag || !cam) return false;
  Eigen::Matrix<double, 8, 3> J;
  constexpr double kStep = 1e-6;  // m and rad
  for (int j = 0; j < 3; ++j) {
    Eigen::Vector3d d = Eigen::Vector3d::Zero();
    d[j] = kStep;
    const Pose3 T_cam_map_plus = (perturbed(T_map_base, d) * cam->T_base_camera).inverse();
    const Pose3 T_cam_map_minus = (perturbed(T_map_base, -d) * cam->T_base_camera).inverse();
    for (int k = 0; k < kTagCorners; ++k) {
      const Eigen::Vector3d p_map = tag->T_map_tag * tagCornerInTag(k, tag->size_m);
      Eigen::Vector2d plus, minus;
      if (!cam->model.project(T_cam_map_plus * p_map, &plus) || !cam->model.project(T_cam_map_minus * p_map, &minus))
        return false;
      J.block<2, 1>(2 * k, j) = (plus - minus) / (2.0 * kStep);
    }
  }
  // Corner noise: independent per coordinate, plus one shift per tag and
  // coordinate common to the four corners.
  const double s_ind = run.scenario.noise.pixel_noise_px, s_tag = run.scenario.noise.corner_noise_per_tag_px;
  Eigen::Matrix<double, 8, 8> R = s_ind * s_ind * Eigen::Matrix<double, 8, 8>::Identity();
  for (int a = 0; a < 8; ++a)
    for (int b = 0; b < 8; ++b)
      if (a % 2 == b % 2) R(a, b) += s_tag * s_tag;
  *info = J.transpose() * R.ldlt().solve(J);
  return true;
}

}  // namespace

SweepLowerBound sweepLowerBound(const SimulatedRun& run, const std::vector<TimeNs>& at) {
  SweepLowerBound out;
  if (run.groundtruth.size() < 2 || at.empty()) return out;
  const OdometryNoiseModel noise = run.scenario.noise.odometry.noiseModel();
  // Start: an operator's "about here" (1 m, 20 deg); the bound after the
  // first tags does not depend on it.
  Mat3 P = Eigen::Vector3d(1.0, 1.0, std::pow(20.0 * M_PI / 180.0, 2)).asDiagonal();
  std::size_t next_sighting = 0, next_at = 0;
  double sum_yaw2 = 0.0, sum_pos2 = 0.0;
  int n = 0;
  auto sample = [&](TimeNs t) {
    while (next_at < at.size() && at[next_at] <= t) {
      sum_yaw2 += P(2, 2);
      sum_pos2 += P(0, 0) + P(1, 1);
      ++n;
      ++next_at;
    }
  };
  for (std::size_t i = 1; i < run.groundtruth.size(); ++i) {
    const Pose2 a = toPose2(run.groundtruth[i - 1].pose), b = toPose2(run.groundtruth[i].pose);
    const Pose2 inc = between(a, b);  // in the robot's frame at a
    const double chord = std::hypot(inc.x, inc.y);
    const OdometryIncrementVariance v = odometryIncrementVariance(noise, chord, std::fabs(inc.yaw));
    // x_b = x_a (+) inc: d(x_b)/d(x_a) and the noise's (distance along the
    // chord, heading) entry.
    const Eigen::Vector2d step(b.x - a.x, b.y - a.y);
    Mat3 F = Mat3::Identity();
    F(0, 2) = -step.y();
    F(1, 2) = step.x();
    const double dir = chord > 1e-12 ? a.yaw + std::atan2(inc.y, inc.x) : a.yaw;
    const Eigen::Vector2d u(std::cos(dir), std::sin(dir)), u_perp(-u.y(), u.x());
    Eigen::Matrix<double, 3, 2> G = Eigen::Matrix<double, 3, 2>::Zero();
    G.block<2, 1>(0, 0) = u;
    G.block<2, 1>(0, 1) = 0.5 * chord * u_perp;
    G(2, 1) = 1.0;
    P = F * P * F.transpose() + G * Eigen::Vector2d(v.distance_m2, v.heading_rad2).asDiagonal() * G.transpose();
    // The sightings up to this truth sample, at its pose (the truth runs at
    // 100 Hz or more: a step of <= 1.5 cm).
    const TimeNs t = run.groundtruth[i].stamp_ns;
    Mat3 info = Mat3::Zero();
    for (; next_sighting < run.sightings.size() && run.sightings[next_sighting].stamp_ns <= t; ++next_sighting) {
      Mat3 I;
      if (sightingInformation(run, run.sightings[next_sighting], run.groundtruth[i].pose, &I)) info += I;
    }
    if (!info.isZero()) P = (P.inverse() + info).inverse();
    sample(t);  // the stamps up to t: after the sightings up to t
  }
  if (n == 0) return out;
  out.ok = true;
  out.yaw_rmse_deg = std::sqrt(sum_yaw2 / n) * 180.0 / M_PI;
  out.pos_rmse_m = std::sqrt(sum_pos2 / n);
  return out;
}

}  // namespace visualloc
