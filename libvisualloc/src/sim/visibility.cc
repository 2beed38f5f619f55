#include "visualloc/sim/visibility.h"

#include <algorithm>
#include <cmath>

namespace visualloc {

const char* tagVisibilityName(TagVisibility v) {
  switch (v) {
    case TagVisibility::kVisible: return "visible";
    case TagVisibility::kBehindCamera: return "behind_camera";
    case TagVisibility::kBackFacing: return "back_facing";
    case TagVisibility::kGrazing: return "grazing";
    case TagVisibility::kTooFar: return "too_far";
    case TagVisibility::kOutsideImage: return "outside_image";
    case TagVisibility::kTooSmall: return "too_small";
    case TagVisibility::kOccluded: return "occluded";
  }
  return "unknown";
}

TagView viewTag(const CameraModel& camera, const Pose3& T_map_camera, const MapTag& tag, const World* world,
                const VisibilityRules& rules) {
  TagView view;
  const Pose3 T_camera_tag = T_map_camera.inverse() * tag.T_map_tag;
  const auto corners = tagCornersInTag(tag.size_m);
  const Eigen::Vector3d centre_cam = T_camera_tag.translation();
  // Outside the lens's field (pinhole: behind the camera; fisheye: beyond
  // its largest angle off the axis, 5 deg kept as a margin).
  auto seen = [&](const Eigen::Vector3d& p) {
    if (camera.intrinsics().model != DistortionModel::kEquidistant) return p.z() > 1e-3;
    return camera.canProject(p) && std::atan2(p.head<2>().norm(), p.z()) < camera.maxThetaRad() - 5.0 * M_PI / 180.0;
  };
  for (const auto& c : corners)
    if (!seen(T_camera_tag * c)) return view;  // kBehindCamera
  if (!seen(centre_cam)) return view;

  // Ray from the tag to the camera, in the map.
  const Eigen::Vector3d to_camera = T_map_camera.translation() - tag.T_map_tag.translation();
  view.distance_m = to_camera.norm();
  const Eigen::Vector3d normal = tag.T_map_tag.linear().col(2);
  const double cos_angle = normal.dot(to_camera) / std::max(view.distance_m, 1e-12);
  view.view_angle_deg = std::acos(std::clamp(cos_angle, -1.0, 1.0)) * 180.0 / M_PI;
  if (cos_angle <= 0.0) {
    view.visibility = TagVisibility::kBackFacing;
    return view;
  }
  if (view.view_angle_deg > rules.max_view_angle_deg) {
    view.visibility = TagVisibility::kGrazing;
    return view;
  }
  if (view.distance_m > rules.max_range_m) {
    view.visibility = TagVisibility::kTooFar;
    return view;
  }
  bool inside = true;
  for (int k = 0; k < kTagCorners; ++k) {
    camera.project(T_camera_tag * corners[k], &view.corners_px[k]);
    inside = inside && camera.inImage(view.corners_px[k], rules.image_margin_px);
  }
  view.min_edge_px = 1e300;
  for (int k = 0; k < kTagCorners; ++k)
    view.min_edge_px = std::min(view.min_edge_px, (view.corners_px[(k + 1) % 4] - view.corners_px[k]).norm());
  if (!inside) {
    view.visibility = TagVisibility::kOutsideImage;
    return view;
  }
  if (view.min_edge_px < rules.min_edge_px) {
    view.visibility = TagVisibility::kTooSmall;
    return view;
  }
  if (rules.occlusion && world != nullptr) {
    const Eigen::Vector2d eye = T_map_camera.translation().head<2>();
    for (const auto& c : corners)
      if (world->blocked(eye, (tag.T_map_tag * c).head<2>())) {
        view.visibility = TagVisibility::kOccluded;
        return view;
      }
  }
  view.visibility = TagVisibility::kVisible;
  return view;
}

}  // namespace visualloc
