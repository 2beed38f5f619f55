#include "visualloc/viz/view_geometry.h"

#include <cmath>
#include <string>

#include <Eigen/Dense>

#include "visualloc/core/error.h"

namespace visualloc {
namespace {

void requirePositive(double value, const char* what) {
  if (!std::isfinite(value) || value <= 0.0) {
    throw InputError(std::string(what) + " must be finite and > 0 m, got " + std::to_string(value));
  }
}

}  // namespace

ViewFrustum cameraFrustum(const CameraModel& model, double length_m) {
  requirePositive(length_m, "frustum length");
  // The outer edges of the border pixels (pixel centres are at integers).
  const double x0 = -0.5, x1 = model.width() - 0.5, xm = 0.5 * (x0 + x1);
  const double y0 = -0.5, y1 = model.height() - 0.5, ym = 0.5 * (y0 + y1);
  const std::array<Eigen::Vector2d, ViewFrustum::kRimPoints> border_px = {
      Eigen::Vector2d(x0, y0), Eigen::Vector2d(xm, y0), Eigen::Vector2d(x1, y0), Eigen::Vector2d(x1, ym),
      Eigen::Vector2d(x1, y1), Eigen::Vector2d(xm, y1), Eigen::Vector2d(x0, y1), Eigen::Vector2d(x0, ym)};
  ViewFrustum f;
  for (int i = 0; i < ViewFrustum::kRimPoints; ++i) {
    f.rim[i] = length_m * model.rayThroughPixel(border_px[i]);
  }
  return f;
}

ViewFrustum transformFrustum(const Pose3& T_frame_camera, const ViewFrustum& frustum_camera) {
  ViewFrustum f;
  f.apex = T_frame_camera * frustum_camera.apex;
  for (int i = 0; i < ViewFrustum::kRimPoints; ++i) f.rim[i] = T_frame_camera * frustum_camera.rim[i];
  return f;
}

std::vector<Segment3> frustumEdges(const ViewFrustum& frustum) {
  std::vector<Segment3> edges;
  edges.reserve(4 + ViewFrustum::kRimPoints);
  for (int i : ViewFrustum::kCornerIndices) edges.emplace_back(frustum.apex, frustum.rim[i]);
  for (int i = 0; i < ViewFrustum::kRimPoints; ++i) {
    edges.emplace_back(frustum.rim[i], frustum.rim[(i + 1) % ViewFrustum::kRimPoints]);
  }
  return edges;
}

std::vector<std::array<Eigen::Vector3d, 3>> frustumFaces(const ViewFrustum& frustum) {
  // The rim runs clockwise in the image (x right, y down), i.e. clockwise seen
  // from the apex looking out; seen from outside a side face, the order
  // apex -> rim[i+1] -> rim[i] is counter-clockwise.
  std::vector<std::array<Eigen::Vector3d, 3>> faces;
  faces.reserve(ViewFrustum::kRimPoints);
  for (int i = 0; i < ViewFrustum::kRimPoints; ++i) {
    faces.push_back({frustum.apex, frustum.rim[(i + 1) % ViewFrustum::kRimPoints], frustum.rim[i]});
  }
  return faces;
}

TagOutline tagOutlineInMap(const MapTag& tag) {
  requirePositive(tag.size_m, ("size of tag " + std::to_string(tag.id)).c_str());
  TagOutline o;
  const std::array<Eigen::Vector3d, 4> corners_tag = tagCornersInTag(tag.size_m);
  for (int k = 0; k < kTagCorners; ++k) o.corners[k] = tag.T_map_tag * corners_tag[k];
  o.centre = tag.T_map_tag.translation();
  const Eigen::Matrix3d R = tag.T_map_tag.rotation();
  o.x_axis = R.col(0);
  o.y_axis = R.col(1);
  o.z_axis = R.col(2);
  return o;
}

std::array<Segment3, 3> tagAxes(const TagOutline& outline, double axis_length_m) {
  requirePositive(axis_length_m, "axis length");
  return {Segment3(outline.centre, outline.centre + axis_length_m * outline.x_axis),
          Segment3(outline.centre, outline.centre + axis_length_m * outline.y_axis),
          Segment3(outline.centre, outline.centre + axis_length_m * outline.z_axis)};
}

Segment3 rayFromCameraToTag(const Pose3& T_frame_camera, const Pose3& T_camera_tag) {
  return Segment3(T_frame_camera.translation(), T_frame_camera * T_camera_tag.translation());
}

Eigen::Vector3d tagCentreDirection(const CameraModel& model, const TagCornersPx& corners_px) {
  const std::vector<Eigen::Vector2d> n =
      model.undistortToNormalized(std::vector<Eigen::Vector2d>(corners_px.begin(), corners_px.end()));
  // Diagonals n0 + s (n2 - n0) and n1 + t (n3 - n1); solve for s, t.
  const Eigen::Vector2d d02 = n[2] - n[0], d13 = n[3] - n[1];
  Eigen::Matrix2d A;
  A << d02, -d13;
  const double scale = d02.norm() * d13.norm();
  if (!(scale > 0.0) || std::abs(A.determinant()) < 1e-12 * scale) {
    throw InputError("tag corners: the diagonals are degenerate or parallel");
  }
  const Eigen::Vector2d st = A.inverse() * (n[1] - n[0]);
  if (!(st.x() > 0.0 && st.x() < 1.0 && st.y() > 0.0 && st.y() < 1.0)) {
    throw InputError("tag corners: not a convex quadrilateral in the corner order");
  }
  const Eigen::Vector2d c = n[0] + st.x() * d02;
  return Eigen::Vector3d(c.x(), c.y(), 1.0).normalized();
}

}  // namespace visualloc
