#include "guided_detection.h"

#include <algorithm>
#include <cmath>

#include "visualloc/core/tag_geometry.h"

namespace visualloc_ros {
namespace {

bool overlap(const PixelRegion& a, const PixelRegion& b) {
  return a.x < b.x + b.w && b.x < a.x + a.w && a.y < b.y + b.h && b.y < a.y + a.h;
}

PixelRegion unite(const PixelRegion& a, const PixelRegion& b) {
  const int x0 = std::min(a.x, b.x), y0 = std::min(a.y, b.y);
  const int x1 = std::max(a.x + a.w, b.x + b.w), y1 = std::max(a.y + a.h, b.y + b.h);
  return {x0, y0, x1 - x0, y1 - y0};
}

}  // namespace

std::vector<PixelRegion> mergeOverlapping(std::vector<PixelRegion> regions) {
  bool merged = true;
  while (merged) {
    merged = false;
    for (std::size_t i = 0; i < regions.size() && !merged; ++i) {
      for (std::size_t j = i + 1; j < regions.size(); ++j) {
        if (overlap(regions[i], regions[j])) {
          regions[i] = unite(regions[i], regions[j]);
          regions.erase(regions.begin() + static_cast<std::ptrdiff_t>(j));
          merged = true;
          break;
        }
      }
    }
  }
  return regions;
}

std::vector<PixelRegion> predictTagRegions(const visualloc::TagMap& map, const visualloc::CameraModel& camera,
                                           const visualloc::Pose3& T_map_camera,
                                           const GuidedDetectionOptions& o) {
  const visualloc::Pose3 T_camera_map = T_map_camera.inverse();
  const double fx = camera.intrinsics().fx;
  std::vector<PixelRegion> regions;
  for (const visualloc::MapTag& tag : map.tags()) {
    const double size = tag.size_m > 0.0 ? tag.size_m : map.default_size_m;
    const visualloc::Pose3 T_camera_tag = T_camera_map * tag.T_map_tag;
    const Eigen::Vector3d centre = T_camera_tag.translation();
    if (centre.z() < 0.1 || centre.norm() > o.max_range_m) continue;  // behind the camera, too far
    // The face (tag +z) must point towards the camera: normal . (camera - tag) > 0.
    const Eigen::Vector3d normal = T_camera_tag.linear().col(2);
    if (normal.dot(-centre.normalized()) < 0.05) continue;
    double x0 = 1e18, y0 = 1e18, x1 = -1e18, y1 = -1e18;
    bool ok = true;
    for (int k = 0; k < visualloc::kTagCorners && ok; ++k) {
      Eigen::Vector2d px;
      ok = camera.project(T_camera_tag * visualloc::tagCornerInTag(k, size), &px);
      x0 = std::min(x0, px.x());
      y0 = std::min(y0, px.y());
      x1 = std::max(x1, px.x());
      y1 = std::max(y1, px.y());
    }
    if (!ok) continue;
    // Margin: the tag's own size (so a tag that moved by a fraction of itself
    // stays inside), the pose uncertainty seen at the tag's depth, a floor.
    const double extent = std::max(x1 - x0, y1 - y0);
    if (extent < o.min_tag_px) continue;
    const double margin = std::max({o.min_margin_px, o.margin_fraction * extent, fx * o.position_margin_m / centre.z()});
    const int rx0 = static_cast<int>(std::floor(std::max(0.0, x0 - margin)));
    const int ry0 = static_cast<int>(std::floor(std::max(0.0, y0 - margin)));
    const int rx1 = static_cast<int>(std::ceil(std::min<double>(camera.width(), x1 + margin)));
    const int ry1 = static_cast<int>(std::ceil(std::min<double>(camera.height(), y1 + margin)));
    if (rx1 - rx0 < 8 || ry1 - ry0 < 8) continue;  // off the image (or a sliver of it)
    if (x1 < 0 || y1 < 0 || x0 >= camera.width() || y0 >= camera.height()) continue;
    regions.push_back({rx0, ry0, rx1 - rx0, ry1 - ry0});
  }
  return mergeOverlapping(std::move(regions));
}

}  // namespace visualloc_ros
