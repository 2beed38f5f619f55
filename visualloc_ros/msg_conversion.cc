#include "msg_conversion.h"

#include <cmath>

namespace visualloc_ros {
namespace {

bool allFinite(std::initializer_list<double> values) {
  for (double v : values) {
    if (!std::isfinite(v)) return false;
  }
  return true;
}

bool poseFromParts(double x, double y, double z, double qx, double qy, double qz, double qw,
                   visualloc::Pose3* out) {
  if (!allFinite({x, y, z, qx, qy, qz, qw})) return false;
  const double norm = std::sqrt(qx * qx + qy * qy + qz * qz + qw * qw);
  if (norm < 1e-9) return false;
  *out = visualloc::makePose(std::array<double, 3>{x, y, z}, std::array<double, 4>{qx, qy, qz, qw});
  return true;
}

}  // namespace

geometry_msgs::Pose toRosPose(const visualloc::Pose3& T) {
  geometry_msgs::Pose msg;
  const Eigen::Vector3d t = T.translation();
  msg.position.x = t.x();
  msg.position.y = t.y();
  msg.position.z = t.z();
  const std::array<double, 4> q = visualloc::quaternionToXyzw(Eigen::Quaterniond(T.rotation()).normalized());
  msg.orientation.x = q[0];
  msg.orientation.y = q[1];
  msg.orientation.z = q[2];
  msg.orientation.w = q[3];
  return msg;
}

geometry_msgs::Transform toRosTransform(const visualloc::Pose3& T) {
  const geometry_msgs::Pose p = toRosPose(T);
  geometry_msgs::Transform msg;
  msg.translation.x = p.position.x;
  msg.translation.y = p.position.y;
  msg.translation.z = p.position.z;
  msg.rotation = p.orientation;
  return msg;
}

bool fromRosPose(const geometry_msgs::Pose& m, visualloc::Pose3* out) {
  return poseFromParts(m.position.x, m.position.y, m.position.z, m.orientation.x, m.orientation.y,
                       m.orientation.z, m.orientation.w, out);
}

bool fromRosTransform(const geometry_msgs::Transform& m, visualloc::Pose3* out) {
  return poseFromParts(m.translation.x, m.translation.y, m.translation.z, m.rotation.x,
                       m.rotation.y, m.rotation.z, m.rotation.w, out);
}

boost::array<double, 36> toRosCovariance(const visualloc::Cov3& planar, double unobserved_variance) {
  const visualloc::Cov6 c = visualloc::planarToCov6(planar, unobserved_variance);
  boost::array<double, 36> out;
  for (int r = 0; r < 6; ++r) {
    for (int col = 0; col < 6; ++col) out[6 * r + col] = c(r, col);
  }
  return out;
}

visualloc::Cov3 planarFromRosCovariance(const boost::array<double, 36>& cov) {
  visualloc::Cov6 c;
  for (int r = 0; r < 6; ++r) {
    for (int col = 0; col < 6; ++col) c(r, col) = cov[6 * r + col];
  }
  return visualloc::cov6ToPlanar(c);
}

visualloc::ImageDetections toRosDetections(const visualloc::ImageReport& report) {
  visualloc::ImageDetections msg;
  msg.tags.reserve(report.tags.size());
  for (const visualloc::TagReport& t : report.tags) {
    visualloc::DetectedTag d;
    d.family = t.family;
    d.id = t.id;
    for (int k = 0; k < 4; ++k) {
      d.corners_px[2 * k] = t.corners_px[k].x();
      d.corners_px[2 * k + 1] = t.corners_px[k].y();
    }
    d.accepted = t.accepted;
    d.reason = t.reasonText();
    d.residual_rms_px = t.residual_rms_px;
    d.distance_m = t.distance_m;
    d.pose = toRosPose(t.T_camera_tag);
    msg.tags.push_back(d);
  }
  msg.measured = report.measured;
  msg.applied = report.applied;
  msg.outcome = report.outcomeText();
  return msg;
}

bool fromRosCameraInfo(const sensor_msgs::CameraInfo& info, visualloc::CameraIntrinsics* out,
                       std::string* error) {
  visualloc::CameraIntrinsics k;
  if (info.width == 0 || info.height == 0) {
    *error = "width or height is 0";
    return false;
  }
  if (info.binning_x > 1 || info.binning_y > 1) {
    *error = "binning is not supported";
    return false;
  }
  if (info.roi.width != 0 && (info.roi.width != info.width || info.roi.height != info.height)) {
    *error = "a region of interest is not supported";
    return false;
  }
  k.width_px = static_cast<int>(info.width);
  k.height_px = static_cast<int>(info.height);
  k.fx = info.K[0];
  k.cx = info.K[2];
  k.fy = info.K[4];
  k.cy = info.K[5];
  if (!allFinite({k.fx, k.fy, k.cx, k.cy}) || k.fx <= 0 || k.fy <= 0) {
    *error = "K has a non-positive or non-finite focal length or centre";
    return false;
  }
  const std::string& model = info.distortion_model;
  std::vector<double> d(info.D.begin(), info.D.end());
  if (model.empty() && d.empty()) {
    k.model = visualloc::DistortionModel::kNone;
  } else if (model == "plumb_bob") {
    // ROS drivers publish 5 coefficients; 4 means k3 = 0; 8 (rational) only
    // when the rational terms are zero.
    if (d.size() == 4) d.push_back(0.0);
    if (d.size() == 8 && d[5] == 0.0 && d[6] == 0.0 && d[7] == 0.0) d.resize(5);
    if (d.size() != 5) {
      *error = "plumb_bob needs 5 coefficients, got " + std::to_string(info.D.size());
      return false;
    }
    k.model = visualloc::DistortionModel::kPlumbBob;
  } else if (model == "equidistant" || model == "fisheye") {
    if (d.size() != 4) {
      *error = "equidistant needs 4 coefficients, got " + std::to_string(d.size());
      return false;
    }
    k.model = visualloc::DistortionModel::kEquidistant;
  } else if (model == "rational_polynomial" && d.size() == 8 && d[5] == 0.0 && d[6] == 0.0 &&
             d[7] == 0.0) {
    d.resize(5);
    k.model = visualloc::DistortionModel::kPlumbBob;
  } else {
    *error = "distortion_model '" + model + "' is not supported (plumb_bob, equidistant)";
    return false;
  }
  for (double v : d) {
    if (!std::isfinite(v)) {
      *error = "D has a non-finite coefficient";
      return false;
    }
  }
  k.coefficients = d;
  *out = k;
  return true;
}

sensor_msgs::CameraInfo toRosCameraInfo(const visualloc::CameraIntrinsics& k) {
  sensor_msgs::CameraInfo info;
  info.width = static_cast<uint32_t>(k.width_px);
  info.height = static_cast<uint32_t>(k.height_px);
  switch (k.model) {
    case visualloc::DistortionModel::kPlumbBob: info.distortion_model = "plumb_bob"; break;
    case visualloc::DistortionModel::kEquidistant: info.distortion_model = "equidistant"; break;
    case visualloc::DistortionModel::kNone:
      info.distortion_model = "plumb_bob";  // with all-zero coefficients: no distortion
      break;
  }
  info.D = k.coefficients;
  if (k.model == visualloc::DistortionModel::kNone) info.D.assign(5, 0.0);
  info.K = {k.fx, 0.0, k.cx, 0.0, k.fy, k.cy, 0.0, 0.0, 1.0};
  info.R = {1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0};
  info.P = {k.fx, 0.0, k.cx, 0.0, 0.0, k.fy, k.cy, 0.0, 0.0, 0.0, 1.0, 0.0};
  return info;
}

}  // namespace visualloc_ros
