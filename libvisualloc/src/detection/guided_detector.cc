// GuidedDetector: regions of interest from the predicted pose, and the
// schedule of whole-frame searches (see the header).
#include "visualloc/detection/guided_detector.h"

#include <Eigen/Eigenvalues>

#include <algorithm>
#include <cmath>
#include <limits>
#include <tuple>

#include "visualloc/core/error.h"
#include "visualloc/core/tag_geometry.h"

namespace visualloc {
namespace {

bool overlap(const PixelRegion& a, const PixelRegion& b) {
  return a.x < b.x + b.w && b.x < a.x + a.w && a.y < b.y + b.h && b.y < a.y + a.h;
}

PixelRegion unite(const PixelRegion& a, const PixelRegion& b) {
  const int x0 = std::min(a.x, b.x), y0 = std::min(a.y, b.y);
  const int x1 = std::max(a.x + a.w, b.x + b.w), y1 = std::max(a.y + a.h, b.y + b.h);
  return {x0, y0, x1 - x0, y1 - y0};
}

// The pixel box [x0, x1) x [y0, y1) grown by margin_px, clipped to the image;
// false when what is left is a sliver (< 8 px, libapriltag's minimum).
bool clippedRegion(double x0, double y0, double x1, double y1, double margin_px, int width, int height,
                   PixelRegion* r) {
  if (x1 < 0 || y1 < 0 || x0 >= width || y0 >= height) return false;  // off the image
  const int rx0 = static_cast<int>(std::floor(std::max(0.0, x0 - margin_px)));
  const int ry0 = static_cast<int>(std::floor(std::max(0.0, y0 - margin_px)));
  const int rx1 = static_cast<int>(std::ceil(std::min<double>(width, x1 + margin_px)));
  const int ry1 = static_cast<int>(std::ceil(std::min<double>(height, y1 + margin_px)));
  if (rx1 - rx0 < 8 || ry1 - ry0 < 8) return false;
  *r = {rx0, ry0, rx1 - rx0, ry1 - ry0};
  return true;
}

}  // namespace

void validateGuidedOptions(const GuidedDetectionOptions& o) {
  auto check = [](bool ok, const std::string& key, const std::string& msg) {
    if (!ok) throw InputError("", 0, "guided_detection." + key, msg);
  };
  auto nonNegative = [&](double v, const char* key) {
    check(std::isfinite(v) && v >= 0.0, key, "must be finite and >= 0, got " + std::to_string(v));
  };
  nonNegative(o.full_frame_period_s, "full_frame_period_s");
  nonNegative(o.margin_fraction, "margin_fraction");
  nonNegative(o.min_margin_px, "min_margin_px");
  nonNegative(o.position_margin_m, "position_margin_m");
  nonNegative(o.n_sigma, "n_sigma");
  nonNegative(o.retry_full_frame_s, "retry_full_frame_s");
  nonNegative(o.min_tag_px, "min_tag_px");
  nonNegative(o.sweep_period_s, "sweep_period_s");
  check(std::isfinite(o.max_sigma_m) && o.max_sigma_m > 0.0, "max_sigma_m",
        "must be finite and > 0, got " + std::to_string(o.max_sigma_m));
  check(std::isfinite(o.max_range_m) && o.max_range_m > 0.0, "max_range_m",
        "must be finite and > 0, got " + std::to_string(o.max_range_m));
}

bool parseDetectionMode(const std::string& name, DetectionMode* mode) {
  if (name == "full") *mode = DetectionMode::kFull;
  else if (name == "d2") *mode = DetectionMode::kDecimate2;
  else if (name == "guided") *mode = DetectionMode::kGuided;
  else return false;
  return true;
}

const char* detectionModeName(DetectionMode m) {
  switch (m) {
    case DetectionMode::kFull: return "full";
    case DetectionMode::kDecimate2: return "d2";
    case DetectionMode::kGuided: return "guided";
  }
  return "full";
}

void mergeOverlapping(std::vector<PixelRegion>* regions) {
  std::vector<PixelRegion>& r = *regions;
  bool merged = true;
  while (merged) {  // a handful of regions per frame: the quadratic scan is cheap
    merged = false;
    for (std::size_t i = 0; i < r.size() && !merged; ++i) {
      for (std::size_t j = i + 1; j < r.size(); ++j) {
        if (overlap(r[i], r[j])) {
          r[i] = unite(r[i], r[j]);
          r.erase(r.begin() + static_cast<std::ptrdiff_t>(j));
          merged = true;
          break;
        }
      }
    }
  }
}

namespace {
// The grid cell of a coordinate [m], clamped to +-2^30 cells (5e9 m at 5 m
// cells: beyond any warehouse) so that the cast is defined for any value and
// the key's 32-bit halves round-trip.
std::int64_t cellOf(double v, double cell_m) {
  const double c = std::floor(v / cell_m);
  if (!(c == c)) return 0;  // NaN (a non-finite map position is refused by the reader)
  return static_cast<std::int64_t>(std::clamp(c, -1073741824.0, 1073741824.0));
}
}  // namespace

TagGrid::TagGrid(const TagMap& map, double cell_m) : cell_m_(cell_m) {
  if (!(std::isfinite(cell_m) && cell_m > 0.0)) throw InputError("tag grid cell must be > 0 m");
  const auto& tags = map.tags();
  for (std::size_t i = 0; i < tags.size(); ++i) {
    const Eigen::Vector3d p = tags[i].T_map_tag.translation();
    cells_[key(cellOf(p.x(), cell_m_), cellOf(p.y(), cell_m_))].push_back(i);
  }
}

void TagGrid::query(double x, double y, double radius_m, std::vector<std::size_t>* out) const {
  out->clear();
  if (!(std::isfinite(x) && std::isfinite(y) && std::isfinite(radius_m))) return;
  const std::int64_t cx0 = cellOf(x - radius_m, cell_m_), cx1 = cellOf(x + radius_m, cell_m_);
  const std::int64_t cy0 = cellOf(y - radius_m, cell_m_), cy1 = cellOf(y + radius_m, cell_m_);
  // The cell's nearest point to (x, y) must be within the radius.
  auto inRange = [&](std::int64_t cx, std::int64_t cy) {
    const double nx = std::clamp(x, static_cast<double>(cx) * cell_m_, static_cast<double>(cx + 1) * cell_m_);
    const double ny = std::clamp(y, static_cast<double>(cy) * cell_m_, static_cast<double>(cy + 1) * cell_m_);
    return std::hypot(nx - x, ny - y) <= radius_m;
  };
  const double window_cells = (static_cast<double>(cx1 - cx0) + 1.0) * (static_cast<double>(cy1 - cy0) + 1.0);
  if (window_cells > static_cast<double>(cells_.size())) {
    // A radius wider than the map (max_range_m set very large): walk the
    // occupied cells instead of the window, so the cost stays bounded.
    for (const auto& [k, indices] : cells_) {
      const std::int64_t cx = static_cast<std::int32_t>(static_cast<std::uint32_t>(k >> 32));
      const std::int64_t cy = static_cast<std::int32_t>(static_cast<std::uint32_t>(k & 0xffffffffULL));
      if (cx >= cx0 && cx <= cx1 && cy >= cy0 && cy <= cy1 && inRange(cx, cy))
        out->insert(out->end(), indices.begin(), indices.end());
    }
    return;
  }
  for (std::int64_t cx = cx0; cx <= cx1; ++cx) {
    for (std::int64_t cy = cy0; cy <= cy1; ++cy) {
      if (!inRange(cx, cy)) continue;
      const auto it = cells_.find(key(cx, cy));
      if (it != cells_.end()) out->insert(out->end(), it->second.begin(), it->second.end());
    }
  }
}

void predictTagRegions(const TagMap& map, const TagGrid* grid, const CameraModel& camera,
                       const Pose3& T_map_camera, double sigma_m, double sigma_yaw_rad,
                       const GuidedDetectionOptions& o, std::vector<std::size_t>* candidates,
                       std::vector<PixelRegion>* regions) {
  regions->clear();
  const auto& tags = map.tags();
  const Pose3 T_camera_map = T_map_camera.inverse();
  const double yaw_sigmas_rad = o.n_sigma * std::max(0.0, sigma_yaw_rad);
  // The map's vertical in the camera: the axis a heading error turns about.
  const Eigen::Vector3d up_camera = T_camera_map.linear().col(2);
  const double position_m = o.position_margin_m + o.n_sigma * std::max(0.0, sigma_m);
  if (grid) {
    const Eigen::Vector3d c = T_map_camera.translation();
    grid->query(c.x(), c.y(), o.max_range_m, candidates);
  }
  const std::size_t n = grid ? candidates->size() : tags.size();
  for (std::size_t i = 0; i < n; ++i) {
    const MapTag& tag = tags[grid ? (*candidates)[i] : i];
    const double size = tag.size_m > 0.0 ? tag.size_m : map.default_size_m;
    const Pose3 T_camera_tag = T_camera_map * tag.T_map_tag;
    const Eigen::Vector3d centre = T_camera_tag.translation();
    // Outside the lens's field (behind a pinhole camera; beyond a fisheye's
    // largest angle, which may be past 90 deg), at the camera, too far.
    Eigen::Vector2d centre_px;
    Eigen::Matrix<double, 2, 3> J;  // d(px)/d(point in the camera) at the tag centre
    if (centre.norm() < 0.1 || centre.norm() > o.max_range_m || !camera.project(centre, &centre_px, &J)) continue;
    // The face (tag +z) must point towards the camera: normal . (camera - tag) > 0.
    const Eigen::Vector3d normal = T_camera_tag.linear().col(2);
    if (normal.dot(-centre.normalized()) < 0.05) continue;
    double x0 = 1e18, y0 = 1e18, x1 = -1e18, y1 = -1e18;
    bool ok = true;
    for (int k = 0; k < kTagCorners && ok; ++k) {
      Eigen::Vector2d px;
      ok = camera.project(T_camera_tag * tagCornerInTag(k, size), &px);
      x0 = std::min(x0, px.x());
      y0 = std::min(y0, px.y());
      x1 = std::max(x1, px.x());
      y1 = std::max(y1, px.y());
    }
    if (!ok) continue;
    const double extent = std::max(x1 - x0, y1 - y0);
    if (extent < o.min_tag_px) continue;
    // Margin: the tag's own size (a tag that moved by a fraction of itself
    // stays inside), the pose's uncertainty propagated through the camera
    // model at the tag (pixels per metre of shift: the largest singular value
    // of J; pixels per radian of heading: J (up x centre)), a floor. For a
    // pinhole camera at the image centre these are fx / z and fx; at a
    // fisheye's border they are smaller (the lens compresses the periphery).
    const double px_per_m =
        std::sqrt(std::max(0.0, Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d>(J * J.transpose()).eigenvalues()(1)));
    const double px_per_rad = (J * up_camera.cross(centre)).norm();
    const double margin = std::max(
        {o.min_margin_px, o.margin_fraction * extent, px_per_m * position_m + px_per_rad * yaw_sigmas_rad});
    PixelRegion r;
    if (clippedRegion(x0, y0, x1, y1, margin, camera.width(), camera.height(), &r)) regions->push_back(r);
  }
  mergeOverlapping(regions);
}

std::vector<PixelRegion> predictTagRegions(const TagMap& map, const CameraModel& camera, const Pose3& T_map_camera,
                                           const GuidedDetectionOptions& options, double sigma_m,
                                           double sigma_yaw_rad) {
  std::vector<PixelRegion> regions;
  predictTagRegions(map, nullptr, camera, T_map_camera, sigma_m, sigma_yaw_rad, options, nullptr, &regions);
  return regions;
}

GuidedDetector::GuidedDetector(const TagMap& map, const DetectorOptions& detector,
                               const GuidedDetectionOptions& guided)
    : map_(map),
      options_((validateGuidedOptions(guided), guided)),
      grid_(map),
      detector_options_(detector),
      full_(detector) {}

void GuidedDetector::reset() {
  last_found_ = 0;
  have_full_ = false;
  have_sweep_ = false;
  retry_ = true;
}

void GuidedDetector::sortAndDedupe() {
  const auto& families = full_.options().families;
  auto rank = [&](const std::string& f) { return std::find(families.begin(), families.end(), f) - families.begin(); };
  std::sort(out_.begin(), out_.end(), [&](const TagDetection& a, const TagDetection& b) {
    return std::make_tuple(rank(a.family), a.id, a.center_px.y(), a.center_px.x()) <
           std::make_tuple(rank(b.family), b.id, b.center_px.y(), b.center_px.x());
  });
  // Regions moved onto libapriltag's tile grid may overlap by a few pixels:
  // a tag found twice (same family and id, same centre) is kept once.
  auto same = [](const TagDetection& a, const TagDetection& b) {
    return a.family == b.family && a.id == b.id && (a.center_px - b.center_px).norm() < 2.0;
  };
  out_.erase(std::unique(out_.begin(), out_.end(), same), out_.end());
}

const std::vector<TagDetection>& GuidedDetector::detect(const ImageView& image, TimeNs stamp_ns,
                                                        const CameraModel& camera, const Pose3& T_base_camera,
                                                        const std::optional<GuidedPrior>& prior,
                                                        GuidedFrameInfo* info) {
  GuidedFrameInfo local;
  GuidedFrameInfo& f = info ? *info : local;
  f = GuidedFrameInfo{};
  out_.clear();
  const double inf = std::numeric_limits<double>::infinity();
  const double since_full_s = have_full_ && stamp_ns >= last_full_ns_ ? nsToSeconds(stamp_ns - last_full_ns_) : inf;
  const char* full_why = nullptr;
  if (!options_.enabled) full_why = "disabled";
  else if (!prior) full_why = "lost";
  else if (!(prior->sigma_m <= options_.max_sigma_m)) full_why = "uncertain";
  else if (since_full_s >= options_.full_frame_period_s) full_why = "period";
  else if (retry_ && since_full_s >= options_.retry_full_frame_s) full_why = "retry";
  if (full_why) {
    full_.detectAppend(image, 0, 0, image.width, image.height, &out_);
    have_full_ = true;
    last_full_ns_ = stamp_ns;
    retry_ = false;
    last_found_ = out_.size();
    f.full_frame = true;
    f.searched_fraction = 1.0;
    f.why = full_why;
    return out_;
  }
  f.why = "guided";
  predictTagRegions(map_, &grid_, camera, prior->T_map_base * T_base_camera, prior->sigma_m, prior->sigma_yaw_rad,
                    options_, &candidates_, &regions_);
  const bool predicted = !regions_.empty();

  const double since_sweep_s =
      have_sweep_ && stamp_ns >= last_sweep_ns_ ? nsToSeconds(stamp_ns - last_sweep_ns_) : inf;
  if (options_.sweep_period_s > 0.0 && since_sweep_s >= options_.sweep_period_s) {
    // What the prediction misses, at decimate 2; each tag found outside the
    // regions gets a region of its own (searched at full resolution below).
    scratch_.clear();
    if (!sweep_) {
      DetectorOptions o = detector_options_;
      o.decimate = 2.0f;
      sweep_ = std::make_unique<TagDetector>(o);
    }
    sweep_->detectAppend(image, 0, 0, image.width, image.height, &scratch_);
    have_sweep_ = true;
    last_sweep_ns_ = stamp_ns;
    f.sweep = true;
    const std::size_t predicted_regions = regions_.size();
    for (const TagDetection& d : scratch_) {
      double x0 = 1e18, y0 = 1e18, x1 = -1e18, y1 = -1e18;
      for (const auto& p : d.corners_px) {
        x0 = std::min(x0, p.x()), y0 = std::min(y0, p.y());
        x1 = std::max(x1, p.x()), y1 = std::max(y1, p.y());
      }
      bool inside = false;
      for (std::size_t k = 0; k < predicted_regions && !inside; ++k) {
        const PixelRegion& r = regions_[k];
        inside = x0 >= r.x && y0 >= r.y && x1 < r.x + r.w && y1 < r.y + r.h;
      }
      if (inside) continue;
      const double margin = std::max(options_.min_margin_px, options_.margin_fraction * std::max(x1 - x0, y1 - y0));
      PixelRegion r;
      if (clippedRegion(x0, y0, x1, y1, margin, image.width, image.height, &r)) regions_.push_back(r);
    }
    mergeOverlapping(&regions_);
  }

  long area = 0;
  for (const PixelRegion& r : regions_) {
    full_.detectAppend(image, r.x, r.y, r.w, r.h, &out_);
    area += r.area();
  }
  sortAndDedupe();
  f.regions = static_cast<int>(regions_.size());
  f.searched_fraction = static_cast<double>(area) / (static_cast<double>(image.width) * image.height);
  // Tags were found in this camera's previous image, and none now where they
  // are predicted: the prediction may be wrong; search whole soon. (A lone
  // far or occluded tag that is predicted but never found does not count.)
  if (predicted && out_.empty() && last_found_ > 0) retry_ = true;
  last_found_ = out_.size();
  return out_;
}

}  // namespace visualloc
