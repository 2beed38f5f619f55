// Per-tag pose: the four corners' rays through the camera model, turned into
// a virtual camera looking along their mean (so that a tag near the border of
// a wide-angle image, or beyond 90 deg off a fisheye's axis, is solved from
// well-conditioned normalized coordinates: X/Z does not exist there, and near
// it the corners' X/Z stretch without bound), the planar square solved there
// with OpenCV's IPPE_SQUARE (identity camera matrix, no distortion), turned
// back, and each candidate scored through the full camera model in pixels.
//
// Corner order and frames. OpenCV's IPPE_SQUARE wants its object points in
// this order (calib3d docs, SOLVEPNP_IPPE_SQUARE), in a frame we call F:
//   i=0 (-s/2, +s/2, 0)  i=1 (+s/2, +s/2, 0)  i=2 (+s/2, -s/2, 0)  i=3 (-s/2, -s/2, 0)
// Ours (core/tag_geometry.h), tag frame (x right, y up, z out of the face):
//   k=0 (-s/2, -s/2, 0)  k=1 (+s/2, -s/2, 0)  k=2 (+s/2, +s/2, 0)  k=3 (-s/2, +s/2, 0)
// With F = the tag frame turned half a turn about x (x right, y down, z into
// the tag: libapriltag's and OpenCV's usual marker frame), p_F = diag(1,-1,-1)
// p_tag, OpenCV's point i IS our corner k = i, and T_camera_tag =
// T_camera_F * T_F_tag.
//
// Why F and a second solve. OpenCV (4.2 .. 4.x) turns IPPE's rotation matrix
// into a Rodrigues vector by dividing by sin(angle): for a rotation of exactly
// 180 deg the vector is garbage (and inaccurate near it). In our tag frame a
// level camera facing a vertical tag is exactly such a rotation (the common
// case in a warehouse); in F it is a small one. The remaining bad set in F (a
// half turn about an axis within 45 deg of the optical axis: e.g. a camera
// mounted upside down facing a tag) is covered by a second solve with the
// correspondence shifted by one corner (frame G, p_G = Rz(+90 deg) p_F), which
// moves those rotations at least 60 deg away from 180 deg. Of the two solves
// the one whose two candidates explain the corners better (sum of RMS) wins;
// away from the bad sets both agree to rounding.
#include "visualloc/pose/tag_pose.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include <Eigen/Geometry>
#include <opencv2/calib3d.hpp>
#include <opencv2/core/eigen.hpp>

#include "visualloc/core/error.h"

namespace visualloc {
namespace {


void checkTagSize(double tag_size_m) {
  if (!(std::isfinite(tag_size_m) && tag_size_m > 0.0))
    throw InputError("", 0, "tag_size", "tag size must be finite and > 0, got " + std::to_string(tag_size_m));
}

// True if the quadrilateral a-b-c-d is strictly convex with a non-negligible
// area (relative to its size): no three corners collinear, no repeated corner.
bool isProperQuad(const std::array<Eigen::Vector2d, 4>& q) {
  double perimeter = 0.0;
  for (int i = 0; i < 4; ++i) perimeter += (q[(i + 1) % 4] - q[i]).norm();
  if (!(perimeter > 0.0) || !std::isfinite(perimeter)) return false;
  const double eps = 1e-6 * perimeter * perimeter;
  int sign = 0;
  for (int i = 0; i < 4; ++i) {
    const Eigen::Vector2d e1 = q[(i + 1) % 4] - q[i], e2 = q[(i + 2) % 4] - q[(i + 1) % 4];
    const double cross = e1.x() * e2.y() - e1.y() * e2.x();
    if (std::abs(cross) < eps) return false;
    const int s = cross > 0 ? 1 : -1;
    if (sign != 0 && s != sign) return false;
    sign = s;
  }
  return true;
}

// T_camera_tag from one IPPE_SQUARE solve. shift = 0: OpenCV's point i is
// our corner i (frame F); shift = 1: our corner (i + 1) % 4 (frame G).
// `normalized`: in the virtual camera V; R_camera_virtual turns V into the camera.
std::vector<TagPoseCandidate> solveIppe(const CameraModel& camera, const TagCornersPx& corners_px,
                                        const std::array<Eigen::Vector2d, 4>& normalized,
                                        const Eigen::Matrix3d& R_camera_virtual, double tag_size_m, int shift) {
  const double h = 0.5 * tag_size_m;
  const std::vector<cv::Point3d> object = {{-h, h, 0}, {h, h, 0}, {h, -h, 0}, {-h, -h, 0}};
  std::vector<cv::Point2d> image(4);
  for (int i = 0; i < 4; ++i) {
    const Eigen::Vector2d& n = normalized[(i + shift) % 4];
    image[i] = cv::Point2d(n.x(), n.y());
  }
  // T_solved_tag: F = tag turned by pi about x; G = F turned by +90 deg about z.
  Eigen::Matrix3d R_F_tag = Eigen::Vector3d(1.0, -1.0, -1.0).asDiagonal();
  const Eigen::Matrix3d R_solved_tag =
      shift == 0 ? R_F_tag : Eigen::AngleAxisd(M_PI / 2, Eigen::Vector3d::UnitZ()).toRotationMatrix() * R_F_tag;

  std::vector<cv::Mat> rvecs, tvecs;
  try {
    cv::solvePnPGeneric(object, image, cv::Matx33d::eye(), cv::noArray(), rvecs, tvecs, false,
                        cv::SOLVEPNP_IPPE_SQUARE);
  } catch (const cv::Exception&) {
    return {};  // OpenCV rejects the configuration: no pose
  }
  std::vector<TagPoseCandidate> out;
  for (std::size_t i = 0; i < rvecs.size() && i < tvecs.size(); ++i) {
    cv::Mat rv, tv;
    rvecs[i].convertTo(rv, CV_64F);
    tvecs[i].convertTo(tv, CV_64F);
    if (!cv::checkRange(rv) || !cv::checkRange(tv)) continue;
    cv::Matx33d R_cv;
    cv::Rodrigues(rv, R_cv);
    Eigen::Matrix3d R_camera_solved;
    cv::cv2eigen(R_cv, R_camera_solved);
    TagPoseCandidate c;
    c.T_camera_tag = Pose3::Identity();
    c.T_camera_tag.linear() = R_camera_virtual * R_camera_solved * R_solved_tag;
    c.T_camera_tag.translation() =
        R_camera_virtual * Eigen::Vector3d(tv.at<double>(0), tv.at<double>(1), tv.at<double>(2));
    c.reprojection_rms_px = tagReprojectionRms(camera, c.T_camera_tag, corners_px, tag_size_m);
    if (!std::isfinite(c.reprojection_rms_px)) continue;  // a corner behind the camera
    out.push_back(c);
  }
  return out;
}

}  // namespace

double tagReprojectionRms(const CameraModel& camera, const Pose3& T_camera_tag, const TagCornersPx& corners_px,
                          double tag_size_m) {
  checkTagSize(tag_size_m);
  double sum_sq = 0.0;
  for (int k = 0; k < kTagCorners; ++k) {
    Eigen::Vector2d px;
    if (!camera.project(T_camera_tag * tagCornerInTag(k, tag_size_m), &px))
      return std::numeric_limits<double>::infinity();
    sum_sq += (px - corners_px[k]).squaredNorm();
  }
  return std::sqrt(sum_sq / kTagCorners);
}

std::vector<TagPoseCandidate> solveTagPoseCandidates(const CameraModel& camera, const TagCornersPx& corners_px,
                                                     double tag_size_m) {
  checkTagSize(tag_size_m);
  for (const auto& c : corners_px)
    if (!c.allFinite()) return {};
  if (!isProperQuad(corners_px)) return {};

  const std::vector<Eigen::Vector3d> rays =
      camera.raysThroughPixels(std::vector<Eigen::Vector2d>(corners_px.begin(), corners_px.end()));
  Eigen::Vector3d axis = Eigen::Vector3d::Zero();
  for (const auto& r : rays) {
    if (!r.allFinite()) return {};  // beyond the lens's field
    axis += r;
  }
  if (!(axis.norm() > 1e-9)) return {};
  // The virtual camera is turned only where X/Z degrades: a corner more than
  // 50 deg off the axis (elsewhere the camera itself, so that the solve is
  // the plain one: OpenCV's IPPE returns NaN for a noise-free square centred
  // exactly on the axis, which a camera aimed at the tag would make).
  double min_z = 1.0;
  for (const auto& r : rays) min_z = std::min(min_z, r.z());
  const Eigen::Matrix3d R_virtual_camera =
      min_z < std::cos(50.0 * M_PI / 180.0)
          ? Eigen::Quaterniond::FromTwoVectors(axis.normalized(), Eigen::Vector3d::UnitZ()).toRotationMatrix()
          : Eigen::Matrix3d::Identity();
  std::array<Eigen::Vector2d, 4> n_ours;
  for (int k = 0; k < 4; ++k) {
    const Eigen::Vector3d v = R_virtual_camera * rays[k];
    if (!(v.z() > 1e-6)) return {};  // a tag spanning 180 deg: not a tag
    n_ours[k] = v.head<2>() / v.z();
  }
  if (!isProperQuad(n_ours)) return {};

  // Score of a solve: fewer lost candidates first, then the sum of their RMS.
  std::vector<TagPoseCandidate> best;
  std::pair<std::size_t, double> best_score{3, 0.0};
  for (int shift = 0; shift < 2; ++shift) {
    std::vector<TagPoseCandidate> c =
        solveIppe(camera, corners_px, n_ours, R_virtual_camera.transpose(), tag_size_m, shift);
    std::pair<std::size_t, double> score{2 - std::min<std::size_t>(2, c.size()), 0.0};
    for (const auto& x : c) score.second += x.reprojection_rms_px;
    if (score < best_score) {
      best_score = score;
      best = std::move(c);
    }
  }
  std::vector<TagPoseCandidate>& out = best;
  std::sort(out.begin(), out.end(), [](const TagPoseCandidate& a, const TagPoseCandidate& b) {
    return a.reprojection_rms_px < b.reprojection_rms_px;
  });
  return out;
}

}  // namespace visualloc
