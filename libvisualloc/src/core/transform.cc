#include "visualloc/core/transform.h"

#include <cmath>

namespace visualloc {

Eigen::Quaterniond quaternionFromXyzw(const std::array<double, 4>& xyzw) {
  return Eigen::Quaterniond(xyzw[3], xyzw[0], xyzw[1], xyzw[2]);  // Eigen: (w, x, y, z)
}

std::array<double, 4> quaternionToXyzw(const Eigen::Quaterniond& q) {
  return {q.x(), q.y(), q.z(), q.w()};
}

Pose3 makePose(const Eigen::Vector3d& t, const Eigen::Quaterniond& q) {
  Pose3 T = Pose3::Identity();
  T.linear() = q.normalized().toRotationMatrix();
  T.translation() = t;
  return T;
}

Pose3 makePose(const std::array<double, 3>& t, const std::array<double, 4>& q_xyzw) {
  return makePose(Eigen::Vector3d(t[0], t[1], t[2]), quaternionFromXyzw(q_xyzw));
}

double wrapAngle(double a) {
  a = std::remainder(a, 2.0 * M_PI);  // [-pi, pi]
  if (a <= -M_PI) a += 2.0 * M_PI;
  return a;
}

double yawOf(const Eigen::Matrix3d& R) { return std::atan2(R(1, 0), R(0, 0)); }

Pose3 toPose3(const Pose2& p) {
  Pose3 T = Pose3::Identity();
  T.linear() = Eigen::AngleAxisd(p.yaw, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  T.translation() = Eigen::Vector3d(p.x, p.y, 0.0);
  return T;
}

Pose2 toPose2(const Pose3& T) {
  return Pose2{T.translation().x(), T.translation().y(), yawOf(T.linear())};
}

Pose2 compose(const Pose2& a, const Pose2& b) {
  const double c = std::cos(a.yaw), s = std::sin(a.yaw);
  return Pose2{a.x + c * b.x - s * b.y, a.y + s * b.x + c * b.y, wrapAngle(a.yaw + b.yaw)};
}

Pose2 inverse(const Pose2& a) {
  const double c = std::cos(a.yaw), s = std::sin(a.yaw);
  return Pose2{-c * a.x - s * a.y, s * a.x - c * a.y, wrapAngle(-a.yaw)};
}

Pose2 between(const Pose2& a, const Pose2& b) { return compose(inverse(a), b); }

double rotationAngleBetween(const Eigen::Matrix3d& R_a, const Eigen::Matrix3d& R_b) {
  return Eigen::AngleAxisd(R_a.transpose() * R_b).angle();
}

Pose3 interpolate(const Pose3& a, const Pose3& b, double s) {
  const Eigen::Quaterniond qa(a.linear()), qb(b.linear());
  return makePose(Eigen::Vector3d((1.0 - s) * a.translation() + s * b.translation()), qa.slerp(s, qb));
}

}  // namespace visualloc
