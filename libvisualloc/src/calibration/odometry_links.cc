#include "calibration/odometry_links.h"

#include <algorithm>
#include <cmath>

#include <Eigen/Cholesky>

#include "calibration/frame_initialization.h"

namespace visualloc::calib {

namespace {

double sq(double v) { return v * v; }

// Adjoint of the planar transform p (x, y, yaw): maps an error (x, y, yaw)
// in p's child frame to its parent, p Exp(e) p^-1 = Exp(Ad(p) e).
Eigen::Matrix3d adjoint(const Pose2& p) {
  const double c = std::cos(p.yaw), s = std::sin(p.yaw);
  Eigen::Matrix3d A;
  A << c, -s, p.y,
       s, c, -p.x,
       0, 0, 1;
  return A;
}

}  // namespace

std::array<Eigen::Matrix3d, kOdomTerms> odometryCovarianceTerms(const std::vector<Pose3>& steps,
                                                               const CalibrationOptions& o) {
  std::array<Eigen::Matrix3d, kOdomTerms> terms;
  for (Eigen::Matrix3d& t : terms) t.setZero();
  terms[kTermFloor] = Eigen::Vector3d(sq(o.odom_min_sigma_m), sq(o.odom_min_lateral_sigma_m),
                                      sq(o.odom_min_sigma_rad)).asDiagonal();
  // T = T_1 Exp(n_1) T_2 Exp(n_2) ... T_n Exp(n_n)
  //   = T Exp(sum_m Ad(tail_m^-1) n_m),  tail_m = T_(m+1) ... T_n.
  Pose2 tail{0.0, 0.0, 0.0};
  for (std::size_t m = steps.size(); m-- > 0;) {
    const Pose2 step = toPose2(steps[m]);
    const double dist = std::hypot(step.x, step.y), turn = std::fabs(step.yaw);
    // The step's noise along its chord (forward, sideways) and in yaw, in
    // the frame of its end (the chord is within half its small turn of x).
    const Eigen::Matrix3d A = adjoint(inverse(tail));
    auto add = [&](int term, int axis, double variance) {
      terms[term] += variance * A.col(axis) * A.col(axis).transpose();
    };
    add(kTermDistPerM, 0, sq(o.odom_sigma_per_sqrt_m) * dist);
    add(kTermDistPerRad, 0, sq(o.odom_sigma_m_per_sqrt_rad) * turn);
    add(kTermLateralPerM, 1, sq(o.odom_lateral_sigma_per_sqrt_m) * dist);
    add(kTermHeadingPerRad, 2, sq(o.odom_sigma_rad_per_sqrt_rad) * turn);
    add(kTermHeadingPerM, 2, sq(o.odom_sigma_rad_per_sqrt_m) * dist);
    tail = compose(step, tail);
  }
  return terms;
}

Eigen::Matrix3d odometryCovariance(const std::vector<Pose3>& steps, const CalibrationOptions& o) {
  Eigen::Matrix3d cov = Eigen::Matrix3d::Zero();
  for (const Eigen::Matrix3d& t : odometryCovarianceTerms(steps, o)) cov += t;
  return cov;
}

std::vector<OdometryLink> buildOdometryLinks(const std::vector<Frame>& frames,
                                             const std::vector<StampedPose>& odometry,
                                             const CalibrationOptions& options) {
  std::vector<OdometryLink> links;
  if (odometry.empty()) return links;
  const TimeNs max_gap_ns = secondsToNs(options.max_odometry_gap_s);
  std::optional<Pose3> previous;
  int previous_frame = -1;
  for (std::size_t f = 0; f < frames.size(); ++f) {
    const std::optional<Pose3> T_odom_base = interpolateOdometry(odometry, frames[f].stamp_ns, max_gap_ns);
    if (!T_odom_base) {
      previous.reset();  // the chain breaks at a gap
      continue;
    }
    if (previous) {
      // The odometry's own steps from t0 to t1, ends interpolated; no gap.
      const TimeNs t0 = frames[previous_frame].stamp_ns, t1 = frames[f].stamp_ns;
      auto it = std::upper_bound(odometry.begin(), odometry.end(), t0,
                                 [](TimeNs t, const StampedPose& p) { return t < p.stamp_ns; });
      OdometryLink l;
      bool gap = false;
      TimeNs last = t0;
      Pose3 last_pose = *previous;
      for (; it != odometry.end() && it->stamp_ns < t1; ++it) {
        gap = gap || it->stamp_ns - last > max_gap_ns;
        l.steps.push_back(last_pose.inverse() * it->pose);
        last = it->stamp_ns;
        last_pose = it->pose;
      }
      gap = gap || t1 - last > max_gap_ns;
      l.steps.push_back(last_pose.inverse() * *T_odom_base);
      if (!gap) {
        l.frame_i = previous_frame;
        l.frame_j = static_cast<int>(f);
        l.increment = previous->inverse() * *T_odom_base;
        const double dist = l.increment.translation().norm();
        const double angle = Eigen::AngleAxisd(l.increment.linear()).angle();
        const Eigen::Matrix3d info = odometryCovariance(l.steps, options).inverse();
        l.sqrt_info = info.llt().matrixU();  // U^T U = info
        l.sigma_z_m = std::sqrt(sq(options.odom_min_lateral_sigma_m) + sq(options.odom_lateral_sigma_per_sqrt_m) * dist);
        l.sigma_tilt_rad = std::sqrt(sq(options.odom_min_sigma_rad) + sq(options.odom_sigma_rad_per_sqrt_rad) * angle +
                                     sq(options.odom_sigma_rad_per_sqrt_m) * dist);
        links.push_back(std::move(l));
      }
    }
    previous = T_odom_base;
    previous_frame = static_cast<int>(f);
  }
  return links;
}

}  // namespace visualloc::calib
