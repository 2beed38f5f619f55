#include "detection/synthetic_tag_image.h"

#include <cmath>
#include <cstdlib>
#include <limits>
#include <memory>
#include <random>

#include <apriltag/apriltag.h>

#include "detection/apriltag_families.h"
#include "visualloc/core/error.h"

namespace visualloc::synthetic {
namespace {

// One tag prepared for ray casting, in its own frame.
struct PreparedTag {
  Eigen::Matrix3d R_tag_camera;
  Eigen::Vector3d camera_in_tag;  // the optical centre in the tag frame [m]
  double cell_m = 0.0;            // edge of one bitmap cell [m]
  double half_bitmap_m = 0.0;     // half the bitmap's edge [m]
  double half_quiet_m = 0.0;      // half the edge of bitmap + quiet zone [m]
  int total_width = 0;
  std::vector<std::uint8_t> bitmap;  // total_width^2, row 0 at the top (tag +y)
};

// Debian's libapriltag 3.3 does not export image_u8_destroy; this is its
// body (common/image_u8.c: the struct and its buffer are malloc'ed apart).
void freeApriltagImage(image_u8_t* im) {
  if (!im) return;
  std::free(im->buf);
  std::free(im);
}

PreparedTag prepare(const SyntheticTag& tag, const RenderOptions& o) {
  auto fam = apriltag_families::create(tag.family);
  if (!fam) throw InputError("", 0, "family", "unknown tag family '" + tag.family + "'");
  if (tag.id < 0 || static_cast<std::uint32_t>(tag.id) >= fam->ncodes)
    throw InputError("", 0, "id",
                     "tag id " + std::to_string(tag.id) + " is not in " + tag.family + " (0.." +
                         std::to_string(fam->ncodes - 1) + ")");
  if (!(tag.size_m > 0.0)) throw InputError("", 0, "size_m", "tag size must be > 0");
  std::unique_ptr<image_u8_t, void (*)(image_u8_t*)> im(apriltag_to_image(fam.get(), tag.id),
                                                       freeApriltagImage);
  PreparedTag p;
  p.total_width = fam->total_width;
  p.cell_m = tag.size_m / fam->width_at_border;
  p.half_bitmap_m = 0.5 * p.total_width * p.cell_m;
  p.half_quiet_m = p.half_bitmap_m + o.quiet_zone_cells * p.cell_m;
  p.bitmap.resize(static_cast<std::size_t>(p.total_width * p.total_width));
  for (int r = 0; r < p.total_width; ++r)
    for (int c = 0; c < p.total_width; ++c) p.bitmap[r * p.total_width + c] = im->buf[r * im->stride + c];
  const Eigen::Matrix3d R = tag.T_camera_tag.linear();
  p.R_tag_camera = R.transpose();
  p.camera_in_tag = -(R.transpose() * tag.T_camera_tag.translation());
  return p;
}

}  // namespace

void familyGeometry(const std::string& family, int* width_at_border, int* total_width) {
  auto fam = apriltag_families::create(family);
  if (!fam) throw InputError("", 0, "family", "unknown tag family '" + family + "'");
  *width_at_border = fam->width_at_border;
  *total_width = fam->total_width;
}

cv::Mat renderTags(const CameraModel& camera, const std::vector<SyntheticTag>& tags,
                   const RenderOptions& o) {
  if (o.supersample < 1 || o.supersample > 16)
    throw InputError("", 0, "supersample", "must be in 1..16");
  if (o.background < 0 || o.background > 255) throw InputError("", 0, "background", "must be in 0..255");
  if (!(o.quiet_zone_cells >= 0.0) || !(o.noise_sigma >= 0.0))
    throw InputError("", 0, "options", "quiet zone and noise must be >= 0");
  std::vector<PreparedTag> prepared;
  for (const auto& t : tags) prepared.push_back(prepare(t, o));

  const int W = camera.width(), H = camera.height(), n = o.supersample;
  // The undistortion map at the pixel corners (u - 0.5, v - 0.5), u = 0..W,
  // v = 0..H, inverted through the camera model once; sub-samples inside a
  // pixel interpolate it bilinearly (the distortion varies over hundreds of
  // pixels: the interpolation error is far below 1e-3 px). A corner where the
  // model cannot be inverted (beyond a fisheye's 90 deg, or where a radial
  // polynomial folds back) marks its pixels as background.
  std::vector<Eigen::Vector2d> grid_px;
  grid_px.reserve(static_cast<std::size_t>(W + 1) * (H + 1));
  for (int v = 0; v <= H; ++v)
    for (int u = 0; u <= W; ++u) grid_px.emplace_back(u - 0.5, v - 0.5);
  const std::vector<Eigen::Vector2d> grid_n = camera.undistortToNormalized(grid_px);
  std::vector<char> grid_ok(grid_n.size());
  for (std::size_t i = 0; i < grid_n.size(); ++i) {
    Eigen::Vector2d back;
    const Eigen::Vector3d ray(grid_n[i].x(), grid_n[i].y(), 1.0);
    grid_ok[i] = ray.allFinite() && camera.project(ray, &back) && (back - grid_px[i]).norm() < 1e-3;
  }
  auto at = [&](int u, int v) { return static_cast<std::size_t>(v) * (W + 1) + u; };

  // Sub-sample positions inside a pixel, as fractions of its width from its corner.
  std::vector<double> frac(static_cast<std::size_t>(n));
  for (int s = 0; s < n; ++s) frac[s] = (s + 0.5) / n;

  cv::Mat out(H, W, CV_8UC1);
  for (int v = 0; v < H; ++v) {
    for (int u = 0; u < W; ++u) {
      const std::size_t i00 = at(u, v), i10 = at(u + 1, v), i01 = at(u, v + 1), i11 = at(u + 1, v + 1);
      if (!(grid_ok[i00] && grid_ok[i10] && grid_ok[i01] && grid_ok[i11])) {
        out.at<std::uint8_t>(v, u) = static_cast<std::uint8_t>(o.background);
        continue;
      }
      double sum = 0.0;
      for (double fy : frac) {
        for (double fx : frac) {
          const Eigen::Vector2d xn = (1 - fy) * ((1 - fx) * grid_n[i00] + fx * grid_n[i10]) +
                                     fy * ((1 - fx) * grid_n[i01] + fx * grid_n[i11]);
          const Eigen::Vector3d ray_cam(xn.x(), xn.y(), 1.0);
          double value = o.background;
          double best_depth = std::numeric_limits<double>::infinity();
          for (const auto& t : prepared) {
            const Eigen::Vector3d d = t.R_tag_camera * ray_cam;
            const Eigen::Vector3d& c = t.camera_in_tag;
            // Front face only: the camera on the +z side, the ray going towards -z.
            if (!(c.z() > 0.0) || !(d.z() < 0.0)) continue;
            const double lambda = -c.z() / d.z();  // = depth along the optical axis
            if (lambda >= best_depth) continue;
            const double X = c.x() + lambda * d.x(), Y = c.y() + lambda * d.y();
            if (std::abs(X) >= t.half_quiet_m || std::abs(Y) >= t.half_quiet_m) continue;
            best_depth = lambda;
            if (std::abs(X) >= t.half_bitmap_m || std::abs(Y) >= t.half_bitmap_m) {
              value = 255.0;  // quiet zone
              continue;
            }
            const int col = std::min(t.total_width - 1, static_cast<int>((X + t.half_bitmap_m) / t.cell_m));
            const int row = std::min(t.total_width - 1, static_cast<int>((t.half_bitmap_m - Y) / t.cell_m));
            value = t.bitmap[row * t.total_width + col];
          }
          sum += value;
        }
      }
      out.at<std::uint8_t>(v, u) = cv::saturate_cast<std::uint8_t>(sum / (n * n));
    }
  }
  if (o.noise_sigma > 0.0) {
    std::mt19937 rng(o.seed);
    std::normal_distribution<double> noise(0.0, o.noise_sigma);
    for (int v = 0; v < H; ++v)
      for (int u = 0; u < W; ++u) {
        auto& p = out.at<std::uint8_t>(v, u);
        p = cv::saturate_cast<std::uint8_t>(p + noise(rng));
      }
  }
  return out;
}

}  // namespace visualloc::synthetic
