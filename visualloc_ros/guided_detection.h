// Guided tag search: where the localizer expects the mapped tags in the next
// image, so that the detector runs on small regions instead of the whole
// frame. libapriltag's cost is about proportional to the pixels searched
// (640x480 full frame: ~30 ms of one core on the test machine; a few tag-sized
// regions: a few ms), and that is what keeps two 15 Hz cameras within half a
// core.
//
// Each mapped tag in front of the camera, facing it, is projected through the
// camera model from the predicted T_map_camera; its corners' bounding box,
// grown by a margin (the pose's uncertainty, the robot's motion since the
// prediction, the tag's own size), is a region; overlapping regions merge.
// The whole frame is still searched periodically and whenever the prediction
// is not trusted (lost, uncertain, the predicted tags not found), so that
// tags that are not where the map or the estimate says are found too
// (unmapped ids, moved tags, a wrong pose). ROS-free (core types only).
#pragma once

#include <vector>

#include "visualloc/camera/camera_model.h"
#include "visualloc/core/transform.h"
#include "visualloc/map/tag_map.h"

namespace visualloc_ros {

struct GuidedDetectionOptions {
  bool enabled = true;
  double full_frame_period_s = 1.0;  // the whole frame at least this often (per camera)
  double margin_fraction = 0.5;      // region margin, as a fraction of the tag's projected size...
  double min_margin_px = 24.0;       // ...and at least this
  double position_margin_m = 0.15;   // pose uncertainty + motion covered by the margin [m]
  double max_sigma_m = 0.3;          // a less certain pose (1 sigma) searches the whole frame
  double retry_full_frame_s = 0.25;  // expected tags not found: whole frame, but not more often than this
  double min_tag_px = 12.0;          // tags projecting smaller than this cannot be decoded: not searched
  double max_range_m = 15.0;         // nor those farther (the measurement does not use them)
};

struct PixelRegion {
  int x = 0, y = 0, w = 0, h = 0;  // integer pixel indices [x, x + w) x [y, y + h)
  int area() const { return w * h; }
};

// The regions where the mapped tags should appear in a camera at
// T_map_camera, clipped to the image, merged where they overlap. Tags behind
// the camera, seen edge-on or from behind, farther than max_range_m, smaller
// than min_tag_px or projecting outside the image give none. Occlusion (racks,
// columns) is not known here: an occluded tag's region is searched in vain.
std::vector<PixelRegion> predictTagRegions(const visualloc::TagMap& map, const visualloc::CameraModel& camera,
                                           const visualloc::Pose3& T_map_camera,
                                           const GuidedDetectionOptions& options);

// Merges overlapping regions until none overlap.
std::vector<PixelRegion> mergeOverlapping(std::vector<PixelRegion> regions);

}  // namespace visualloc_ros
