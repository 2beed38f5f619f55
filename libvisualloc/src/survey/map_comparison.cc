#include "visualloc/survey/map_comparison.h"

#include <Eigen/Geometry>
#include <Eigen/SVD>

namespace visualloc {

std::vector<TagDisplacement> compareTagMaps(const TagMap& current, const TagMap& other) {
  std::vector<TagDisplacement> out;
  for (const MapTag& a : current.tags()) {
    TagDisplacement d;
    d.family = a.family;
    d.id = a.id;
    d.in_current = true;
    if (const MapTag* b = other.find(a.family, a.id)) {
      d.in_other = true;
      d.delta_m = b->T_map_tag.translation() - a.T_map_tag.translation();
      d.position_m = d.delta_m.norm();
      d.rotation_rad = rotationAngleBetween(a.T_map_tag.linear(), b->T_map_tag.linear());
    }
    out.push_back(d);
  }
  for (const MapTag& b : other.tags()) {
    if (current.find(b.family, b.id) != nullptr) continue;
    TagDisplacement d;
    d.family = b.family;
    d.id = b.id;
    d.in_other = true;
    out.push_back(d);
  }
  return out;
}

bool tagMoved(const TagDisplacement& d, double threshold_m, double threshold_rad) {
  if (!d.in_current || !d.in_other) return false;
  return (threshold_m > 0.0 && d.position_m > threshold_m) || (threshold_rad > 0.0 && d.rotation_rad > threshold_rad);
}

Pose3 fitRigidTransform(const std::vector<Eigen::Vector3d>& a, const std::vector<Eigen::Vector3d>& b) {
  Pose3 T = Pose3::Identity();
  const std::size_t n = std::min(a.size(), b.size());
  if (n == 0) return T;
  Eigen::Vector3d ca = Eigen::Vector3d::Zero(), cb = Eigen::Vector3d::Zero();
  for (std::size_t i = 0; i < n; ++i) {
    ca += a[i];
    cb += b[i];
  }
  ca /= static_cast<double>(n);
  cb /= static_cast<double>(n);
  if (n >= 3) {
    // Kabsch: H = sum (b - cb)(a - ca)^T = U S V^T, R = V diag(1, 1, det) U^T.
    Eigen::Matrix3d H = Eigen::Matrix3d::Zero();
    for (std::size_t i = 0; i < n; ++i) H += (b[i] - cb) * (a[i] - ca).transpose();
    const Eigen::JacobiSVD<Eigen::Matrix3d> svd(H, Eigen::ComputeFullU | Eigen::ComputeFullV);
    Eigen::Matrix3d D = Eigen::Matrix3d::Identity();
    D(2, 2) = (svd.matrixV() * svd.matrixU().transpose()).determinant() < 0 ? -1.0 : 1.0;
    if (svd.singularValues()[1] > 1e-12 * std::max(1.0, svd.singularValues()[0]))
      T.linear() = svd.matrixV() * D * svd.matrixU().transpose();
  }
  T.translation() = ca - T.linear() * cb;
  return T;
}

}  // namespace visualloc
