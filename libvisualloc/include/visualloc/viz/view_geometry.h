// Geometry for the 3-D views (rviz plugin, plots): what a camera can see, where
// a tag hangs and the line from a camera to a tag it sees. Computed here, in
// the ROS-free core, so that it is unit-tested; the displays only draw it.
//
// Frames follow doc/formats.md: a camera's optical frame is z forward, x right,
// y down; a tag frame has z out of its face (core/tag_geometry.h). Lengths in
// metres, pixels in the OpenCV convention (centre of pixel (0,0) at (0,0)).
#pragma once

#include <array>
#include <utility>
#include <vector>

#include <Eigen/Core>

#include "visualloc/camera/camera_model.h"
#include "visualloc/core/tag_geometry.h"
#include "visualloc/core/transform.h"
#include "visualloc/map/tag_map.h"

namespace visualloc {

// A line segment [m]: from `first` to `second`.
using Segment3 = std::pair<Eigen::Vector3d, Eigen::Vector3d>;

// The view pyramid of a camera: its optical centre and the far rim, the points
// at distance length_m along the rays through the border of the image.
//
// The image border is the outer edge of the border pixels, i.e. x in
// [-0.5, width-0.5], y in [-0.5, height-0.5]. The rim has 8 points, clockwise
// as seen in the image (y down): top-left corner, top-edge middle, top-right,
// right-edge middle, bottom-right, bottom-edge middle, bottom-left, left-edge
// middle. The middles show the bulge of a distorted (e.g. fisheye) view.
// Every rim point is at distance length_m from the apex (a spherical cap, not a
// plane at depth length_m: this stays correct for fields of view >= 180 deg).
struct ViewFrustum {
  static constexpr int kRimPoints = 8;
  // Rim indices of the four image corners (top-left, top-right, bottom-right, bottom-left).
  static constexpr std::array<int, 4> kCornerIndices = {0, 2, 4, 6};

  Eigen::Vector3d apex = Eigen::Vector3d::Zero();
  std::array<Eigen::Vector3d, kRimPoints> rim;
};

// The frustum in the camera's optical frame. Uses CameraModel::rayThroughPixel,
// so the field of view is the one of the model, distortion included.
// Throws InputError when length_m is not finite and > 0.
ViewFrustum cameraFrustum(const CameraModel& model, double length_m);

// The frustum moved into another frame: T_frame_camera * frustum.
ViewFrustum transformFrustum(const Pose3& T_frame_camera, const ViewFrustum& frustum_camera);

// The lines that draw a frustum: apex to each of the 4 image corners, then the
// 8 rim segments (rim[i] to rim[(i+1) % 8]). 12 segments, in that order.
std::vector<Segment3> frustumEdges(const ViewFrustum& frustum);

// The side faces as triangles (apex, rim[i], rim[(i+1) % 8]), 8 of them, for a
// translucent fill. Wound counter-clockwise seen from outside the pyramid.
std::vector<std::array<Eigen::Vector3d, 3>> frustumFaces(const ViewFrustum& frustum);

// A tag of the map in the map frame: its outline and its axes.
struct TagOutline {
  // The black-border square, corner k of core/tag_geometry.h (k = 0..3), map frame [m].
  std::array<Eigen::Vector3d, 4> corners;
  Eigen::Vector3d centre = Eigen::Vector3d::Zero();
  // Unit vectors of the tag frame's x (right), y (up), z (out of the face) in the map.
  Eigen::Vector3d x_axis = Eigen::Vector3d::UnitX();
  Eigen::Vector3d y_axis = Eigen::Vector3d::UnitY();
  Eigen::Vector3d z_axis = Eigen::Vector3d::UnitZ();
};

// The outline of `tag` (size_m, T_map_tag). Throws InputError when size_m is
// not finite and > 0.
TagOutline tagOutlineInMap(const MapTag& tag);

// The three axis segments of a tag, centre to centre + axis_length_m * axis,
// in the order x, y, z. Throws InputError when axis_length_m is not finite and > 0.
std::array<Segment3, 3> tagAxes(const TagOutline& outline, double axis_length_m);

// The segment from a camera's optical centre to the centre of a tag it sees,
// both expressed in `frame`: T_frame_camera.translation() to
// T_frame_camera * T_camera_tag.translation().
Segment3 rayFromCameraToTag(const Pose3& T_frame_camera, const Pose3& T_camera_tag);

// Unit direction, in the optical frame, of the ray through the centre of a tag
// seen at the given raw pixel corners: the diagonals' intersection after
// undistortion (a perspective map keeps intersections, so this is the image of
// the true centre, unlike the mean of the corners). For drawing a ray to a tag
// whose pose was not solved. Throws InputError when the undistorted diagonals
// are parallel or their intersection is not inside both diagonals (corners not
// a convex quadrilateral in the corner order).
Eigen::Vector3d tagCentreDirection(const CameraModel& model, const TagCornersPx& corners_px);

}  // namespace visualloc
