// Which tags a camera sees: the rules shared by the simulated sightings and
// the rendered images (scenario.h, VisibilityRules).
//
// A tag is visible when, in this order: its centre is in front of the camera
// (optical z > 0, every corner too), it faces the camera (the camera is on
// the side its z axis points to), the angle between its normal and the ray
// to the camera is at most max_view_angle_deg, the camera-to-tag distance is
// at most max_range_m, every corner projects inside the image at least
// image_margin_px from the border, the shortest projected edge is at least
// min_edge_px, and no wall or column crosses the 2-D line from the camera to
// any corner (when rules.occlusion and a world are given).
#pragma once

#include "visualloc/camera/camera_model.h"
#include "visualloc/core/tag_geometry.h"
#include "visualloc/core/transform.h"
#include "visualloc/map/tag_map.h"
#include "visualloc/sim/scenario.h"
#include "visualloc/sim/world.h"

namespace visualloc {

enum class TagVisibility {
  kVisible,
  kBehindCamera,
  kBackFacing,
  kGrazing,
  kTooFar,
  kOutsideImage,
  kTooSmall,
  kOccluded,
};

const char* tagVisibilityName(TagVisibility v);

struct TagView {
  TagVisibility visibility = TagVisibility::kBehindCamera;
  TagCornersPx corners_px;      // noiseless projection (valid from kOutsideImage on)
  double distance_m = 0.0;      // camera centre to tag centre
  double view_angle_deg = 0.0;  // tag normal vs ray to the camera
  double min_edge_px = 0.0;
};

// T_map_camera: the camera's optical frame in the map. `world` may be null
// (no occlusion test).
TagView viewTag(const CameraModel& camera, const Pose3& T_map_camera, const MapTag& tag, const World* world,
                const VisibilityRules& rules);

}  // namespace visualloc
