// Guided detection: search the image at full resolution only where the
// mapped tags should appear, and the whole frame on a schedule.
//
// libapriltag's cost is about proportional to the pixels it segments (one
// 640x480 frame at decimate 1: ~18 ms of one core here; decimate 2: ~5 ms but
// most tags beyond 4 m are lost). From the predicted T_map_base (with its
// covariance), the rig and the map, every mapped tag in front of a camera,
// facing it, within range and large enough to decode is projected through
// the camera model; its corners' bounding box grown by a margin is a region
// of interest (margin: the larger of min_margin_px, margin_fraction of the
// tag's projected size, and the pose's uncertainty seen at the tag's depth:
// fx * (position_margin_m + n_sigma * sigma_xy) / depth + fx * n_sigma *
// sigma_yaw). Overlapping regions merge; the detector runs on each at full
// resolution (TagDetector's ROI path keeps libapriltag's tile grid, so a tag
// inside a region gets the corners of a whole-frame detection).
//
// The whole frame is still searched at full resolution (what the prediction
// misses: unmapped ids and false decodes to reject, moved tags, a wrong pose):
//   - when there is no prior (lost) or it is less certain than max_sigma_m;
//   - at least every full_frame_period_s (per camera);
//   - when tags were found in the camera's previous image and none now in the
//     predicted regions, again after retry_full_frame_s.
// Optionally (sweep_period_s > 0) a whole-frame pass at decimate 2 runs in
// between; a tag it finds outside the regions is then detected again at full
// resolution in a region around it (so its corners are full-resolution ones).
//
// Map size: the tags are bucketed on a grid of the map's x-y plane
// (TagGrid); a prediction only looks at the cells within max_range_m of the
// camera, so its cost does not grow with tags out of range.
//
// Not thread-safe: one GuidedDetector per camera (per thread). No allocation
// per frame in this class once its buffers have grown (libapriltag itself
// allocates inside each call).
#pragma once

#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <unordered_map>
#include <vector>

#include "visualloc/camera/camera_model.h"
#include "visualloc/core/image_view.h"
#include "visualloc/core/time.h"
#include "visualloc/core/transform.h"
#include "visualloc/detection/tag_detector.h"
#include "visualloc/map/tag_map.h"

namespace visualloc {

// How a localizer detects tags in an image.
enum class DetectionMode {
  kFull,       // the whole frame at DetectorOptions::decimate (1 by default)
  kDecimate2,  // the whole frame at decimate 2 (cheaper, loses far tags)
  kGuided,     // regions around the predicted tags at full resolution (this file)
};
// "full" | "d2" | "guided"; false on an unknown name.
bool parseDetectionMode(const std::string& name, DetectionMode* mode);
const char* detectionModeName(DetectionMode m);

struct GuidedDetectionOptions {
  bool enabled = true;               // false: every frame whole (DetectionMode::kFull)
  double full_frame_period_s = 1.0;  // the whole frame at least this often, per camera [s]
  double margin_fraction = 0.5;      // region margin, fraction of the tag's projected size...
  double min_margin_px = 24.0;       // ...and at least this [px]...
  double position_margin_m = 0.15;   // ...and this much pose error / motion at the tag's depth [m]
  double n_sigma = 3.0;              // plus this many sigmas of the prior (position and yaw)
  double max_sigma_m = 0.3;          // a less certain prior (1 sigma, position) searches whole frames [m]
  double retry_full_frame_s = 0.25;  // the predicted tags missing: whole frame, at most this often [s]
  double min_tag_px = 12.0;          // tags projecting smaller cannot be decoded: not searched [px]
  double max_range_m = 15.0;         // nor those farther (the measurement does not use them) [m]
  double sweep_period_s = 0.0;       // > 0: a decimate-2 whole-frame pass at least this often [s]
};
// Valid: every period, margin and size >= 0, max_sigma_m > 0, max_range_m > 0.
// Throws InputError naming the key (guided_detection.<key>) otherwise.
void validateGuidedOptions(const GuidedDetectionOptions& options);

// The prior a guided search starts from: the robot's pose at the image stamp
// in the map, and its 1-sigma uncertainty.
struct GuidedPrior {
  Pose3 T_map_base = Pose3::Identity();
  double sigma_m = 0.0;        // position, sqrt(var x + var y) [m]
  double sigma_yaw_rad = 0.0;  // heading [rad]
};

struct PixelRegion {
  int x = 0, y = 0, w = 0, h = 0;  // integer pixel indices [x, x + w) x [y, y + h)
  int area() const { return w * h; }
};

// Merges overlapping regions (in place) until none overlap.
void mergeOverlapping(std::vector<PixelRegion>* regions);

// A spatial index of the map's tags: buckets of cell_m x cell_m on the map's
// x-y plane (the robot is planar; tag heights do not matter for range).
class TagGrid {
 public:
  explicit TagGrid(const TagMap& map, double cell_m = 5.0);
  // Clears *out and fills it with the indices into map.tags() of every tag in
  // the cells that meet the disc of radius_m around (x, y) [m, map frame]: a
  // superset of the tags within radius_m, in increasing index order per cell.
  void query(double x, double y, double radius_m, std::vector<std::size_t>* out) const;
  std::size_t cellCount() const { return cells_.size(); }

 private:
  // Cell (cx, cy) -> one 64-bit key; shifted as unsigned (a negative cell
  // index shifted left is undefined behaviour, found by UBSan).
  static std::uint64_t key(std::int64_t cx, std::int64_t cy) {
    return (static_cast<std::uint64_t>(cx) << 32) ^ (static_cast<std::uint64_t>(cy) & 0xffffffffULL);
  }
  double cell_m_;
  std::unordered_map<std::uint64_t, std::vector<std::size_t>> cells_;
};

// The regions where the mapped tags should appear in `camera` at
// T_map_camera, with the prior's uncertainty (sigma_m, sigma_yaw_rad), clipped
// to the image, merged where they overlap; written to *regions (cleared
// first). `grid` (of `map`) restricts the tags looked at; null: every tag.
// Tags behind the camera, seen edge-on or from behind, farther than
// max_range_m, smaller than min_tag_px or outside the image give none.
// Occlusion (racks, columns) is not known here: an occluded tag's region is
// searched in vain. `candidates` is scratch space (may be null with no grid).
void predictTagRegions(const TagMap& map, const TagGrid* grid, const CameraModel& camera,
                       const Pose3& T_map_camera, double sigma_m, double sigma_yaw_rad,
                       const GuidedDetectionOptions& options, std::vector<std::size_t>* candidates,
                       std::vector<PixelRegion>* regions);
// The same over every tag, returned (tests, tools).
std::vector<PixelRegion> predictTagRegions(const TagMap& map, const CameraModel& camera, const Pose3& T_map_camera,
                                           const GuidedDetectionOptions& options, double sigma_m = 0.0,
                                           double sigma_yaw_rad = 0.0);

// What one GuidedDetector::detect call searched.
struct GuidedFrameInfo {
  bool full_frame = false;         // the whole frame at full resolution
  bool sweep = false;              // a decimate-2 pass over the whole frame
  int regions = 0;                 // full-resolution regions searched
  double searched_fraction = 0.0;  // their pixels / the image's (1 for a whole frame)
  const char* why = "";            // "disabled", "lost", "uncertain", "period", "retry", "guided"
};

class GuidedDetector {
 public:
  // `map` must outlive the detector. Throws InputError on bad detector or
  // guided options.
  GuidedDetector(const TagMap& map, const DetectorOptions& detector, const GuidedDetectionOptions& guided);

  // Detects tags in `image` of `camera` (mounted at T_base_camera), taken at
  // stamp_ns, from `prior` (nullopt: lost). Returns the detections (sorted as
  // TagDetector's), valid until the next call. Throws InputError on a bad
  // image (as TagDetector).
  const std::vector<TagDetection>& detect(const ImageView& image, TimeNs stamp_ns, const CameraModel& camera,
                                          const Pose3& T_base_camera, const std::optional<GuidedPrior>& prior,
                                          GuidedFrameInfo* info = nullptr);

  // The next image is searched whole (after a relocalization, a reset).
  void reset();

  const GuidedDetectionOptions& options() const { return options_; }

 private:
  void detectRegion(const ImageView& image, const PixelRegion& r);
  void sortAndDedupe();

  const TagMap& map_;
  GuidedDetectionOptions options_;
  TagGrid grid_;
  DetectorOptions detector_options_;
  TagDetector full_;                     // full resolution
  std::unique_ptr<TagDetector> sweep_;   // decimate 2, made on first use
  TimeNs last_full_ns_ = 0;
  TimeNs last_sweep_ns_ = 0;
  bool have_full_ = false, have_sweep_ = false;
  bool retry_ = true;   // the predicted tags were missing (see detect)
  std::size_t last_found_ = 0;  // tags found in the previous image
  // Buffers kept between frames (no allocation once grown).
  std::vector<std::size_t> candidates_;
  std::vector<PixelRegion> regions_;
  std::vector<TagDetection> found_, scratch_, out_;
};

}  // namespace visualloc
