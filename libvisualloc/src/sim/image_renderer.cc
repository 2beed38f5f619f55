#include "sim/image_renderer.h"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <map>
#include <string>

#include <apriltag/apriltag.h>
#include <apriltag/tag16h5.h>
#include <apriltag/tag25h9.h>
#include <apriltag/tag36h11.h>
#include <apriltag/tagStandard41h12.h>
#include <opencv2/imgproc.hpp>

#include "visualloc/core/error.h"
#include "visualloc/sim/visibility.h"

namespace visualloc {
namespace {

using sim_internal::gaussian;
using sim_internal::Rng;
using sim_internal::uniform;
using sim_internal::uniform01;

constexpr double kQuietZoneCells = 1.5;  // white paper beyond the bitmap's own white ring
constexpr int kBackgroundVariants = 4;
constexpr int kNoisePad = 64;

// A tag's bitmap in cell units: value(col, row), 0 = black, 1 = white.
struct TagBitmap {
  int total = 0;          // cells across the bitmap
  double half_black = 0;  // half the black-border square, cells
  std::vector<std::uint8_t> white;
  // Sample class at cell coordinates (u right, v down, origin at the
  // bitmap's top-left): cell index >= 0 inside, -1 quiet zone, -2 off paper.
  int cellId(double u, double v) const {
    if (u >= 0 && v >= 0 && u < total && v < total) return static_cast<int>(v) * total + static_cast<int>(u);
    if (u >= -kQuietZoneCells && v >= -kQuietZoneCells && u < total + kQuietZoneCells && v < total + kQuietZoneCells)
      return -1;
    return -2;
  }
};

// Pixel-corner positions -> cell coordinates of a tag (through the tag plane
// for real tags, through a homography for flat spurious patterns).
struct CellCoords {
  double u = 0, v = 0;
  bool ok = false;
};

}  // namespace

struct CameraImageRenderer::Impl {
  CameraModel camera;
  int W = 0, H = 0;
  std::vector<Eigen::Vector3d> corner_rays;  // (W+1)*(H+1) unit rays (optical frame) at pixel corners; NaN: none
  std::vector<cv::Mat> backgrounds;          // CV_8U texture, unlit
  std::vector<cv::Mat> lighting;             // CV_32F shape in about [-1, 1]
  cv::Mat noise;                             // CV_32F standard normal, padded
  std::map<std::string, apriltag_family_t*> families;

  ~Impl() {
    for (auto& [name, f] : families) {
      if (name == "tag36h11") tag36h11_destroy(f);
      if (name == "tag25h9") tag25h9_destroy(f);
      if (name == "tag16h5") tag16h5_destroy(f);
      if (name == "tagStandard41h12") tagStandard41h12_destroy(f);
    }
  }

  TagBitmap bitmap(const std::string& family, int id) const {
    const auto it = families.find(family);
    if (it == families.end()) throw InputError("the renderer cannot draw tag family '" + family + "'");
    apriltag_family_t* fam = it->second;
    if (id < 0 || static_cast<std::uint32_t>(id) >= fam->ncodes)
      throw InputError("tag id " + std::to_string(id) + " is not in family " + family);
    image_u8_t* im = apriltag_to_image(fam, id);
    TagBitmap b;
    b.total = im->width;
    b.half_black = 0.5 * fam->width_at_border;
    b.white.resize(static_cast<std::size_t>(b.total * b.total));
    for (int r = 0; r < b.total; ++r)
      for (int c = 0; c < b.total; ++c) b.white[r * b.total + c] = im->buf[r * im->stride + c] > 127 ? 1 : 0;
    // Debian's libapriltag does not export image_u8_destroy; this is what it
    // does (image_u8_create_stride callocs the struct and the buffer).
    free(im->buf);
    free(im);
    return b;
  }

  // Draws one tag into `img` (CV_8U): cells(px_corner_i, px_corner_j) gives
  // the cell coordinates at the corner (i - 0.5, j - 0.5) of pixel (i, j).
  template <typename CellsAt>
  void drawTag(cv::Mat& img, const cv::Rect& roi, const TagBitmap& bm, CellsAt cellsAt, double black, double white,
               int ss, const Eigen::Vector2d& blur_px) const {
    const int w = roi.width, h = roi.height;
    std::vector<CellCoords> grid(static_cast<std::size_t>((w + 1) * (h + 1)));
    for (int j = 0; j <= h; ++j)
      for (int i = 0; i <= w; ++i) grid[j * (w + 1) + i] = cellsAt(roi.x + i, roi.y + j);
    cv::Mat patch;
    img(roi).convertTo(patch, CV_32F);
    auto value = [&](int id, float bg) -> float {
      if (id == -2) return bg;
      if (id == -1) return static_cast<float>(white);
      return static_cast<float>(bm.white[static_cast<std::size_t>(id)] ? white : black);
    };
    for (int j = 0; j < h; ++j) {
      float* row = patch.ptr<float>(j);
      for (int i = 0; i < w; ++i) {
        const CellCoords& c00 = grid[j * (w + 1) + i];
        const CellCoords& c10 = grid[j * (w + 1) + i + 1];
        const CellCoords& c01 = grid[(j + 1) * (w + 1) + i];
        const CellCoords& c11 = grid[(j + 1) * (w + 1) + i + 1];
        if (!(c00.ok && c10.ok && c01.ok && c11.ok)) continue;  // the ray misses the plane: background
        const int id = bm.cellId(c00.u, c00.v);
        if (id == bm.cellId(c10.u, c10.v) && id == bm.cellId(c01.u, c01.v) && id == bm.cellId(c11.u, c11.v) &&
            id != -2) {
          row[i] = value(id, row[i]);
          continue;
        }
        if (id == -2 && bm.cellId(c10.u, c10.v) == -2 && bm.cellId(c01.u, c01.v) == -2 &&
            bm.cellId(c11.u, c11.v) == -2)
          continue;
        double sum = 0.0;
        for (int b = 0; b < ss; ++b) {
          const double fy = (b + 0.5) / ss;
          for (int a = 0; a < ss; ++a) {
            const double fx = (a + 0.5) / ss;
            const double u = (1 - fy) * ((1 - fx) * c00.u + fx * c10.u) + fy * ((1 - fx) * c01.u + fx * c11.u);
            const double v = (1 - fy) * ((1 - fx) * c00.v + fx * c10.v) + fy * ((1 - fx) * c01.v + fx * c11.v);
            sum += value(bm.cellId(u, v), row[i]);
          }
        }
        row[i] = static_cast<float>(sum / (ss * ss));
      }
    }
    const double blur = blur_px.norm();
    if (blur > 0.25) {
      const int r = static_cast<int>(std::ceil(0.5 * blur)) + 1;
      cv::Mat k = cv::Mat::zeros(2 * r + 1, 2 * r + 1, CV_32F);
      const int n = 32;
      for (int s = 0; s < n; ++s) {  // splat points along the motion, bilinear
        const Eigen::Vector2d p = blur_px * ((s + 0.5) / n - 0.5) + Eigen::Vector2d(r, r);
        const int x0 = static_cast<int>(std::floor(p.x())), y0 = static_cast<int>(std::floor(p.y()));
        const double fx = p.x() - x0, fy = p.y() - y0;
        k.at<float>(y0, x0) += static_cast<float>((1 - fx) * (1 - fy));
        k.at<float>(y0, x0 + 1) += static_cast<float>(fx * (1 - fy));
        k.at<float>(y0 + 1, x0) += static_cast<float>((1 - fx) * fy);
        k.at<float>(y0 + 1, x0 + 1) += static_cast<float>(fx * fy);
      }
      k /= cv::sum(k)[0];
      cv::filter2D(patch, patch, -1, k, cv::Point(-1, -1), 0, cv::BORDER_REPLICATE);
    }
    patch.convertTo(img(roi), CV_8U);
  }
};

CameraImageRenderer::CameraImageRenderer(const CameraModel& camera, std::uint64_t seed) : impl_(new Impl) {
  Impl& m = *impl_;
  m.camera = camera;
  m.W = camera.width();
  m.H = camera.height();
  std::vector<Eigen::Vector2d> px;
  px.reserve(static_cast<std::size_t>((m.W + 1) * (m.H + 1)));
  for (int j = 0; j <= m.H; ++j)
    for (int i = 0; i <= m.W; ++i) px.emplace_back(i - 0.5, j - 0.5);
  m.corner_rays = camera.raysThroughPixels(px);  // valid beyond 90 deg for fisheyes
  m.families["tag36h11"] = tag36h11_create();
  m.families["tag25h9"] = tag25h9_create();
  m.families["tag16h5"] = tag16h5_create();
  m.families["tagStandard41h12"] = tagStandard41h12_create();

  Rng rng(seed);
  auto fillGaussian = [&](cv::Mat& mat, double sigma) {
    for (int y = 0; y < mat.rows; ++y)
      for (int x = 0; x < mat.cols; ++x) mat.at<float>(y, x) = static_cast<float>(sigma * gaussian(rng));
  };
  for (int v = 0; v < kBackgroundVariants; ++v) {
    cv::Mat bg(m.H, m.W, CV_32F);
    const int horizon = static_cast<int>(m.H * uniform(rng, 0.8, 0.92));  // walls fill most of the view
    for (int y = 0; y < m.H; ++y)  // walls above the horizon, a darker floor below
      bg.row(y).setTo(y < horizon ? uniform(rng, 122, 128) : 92.0 - 10.0 * (y - horizon) / m.H);
    // Rack uprights and shelves on the walls.
    for (int x = static_cast<int>(uniform(rng, 0, 60)); x < m.W; x += static_cast<int>(uniform(rng, 50, 140))) {
      const int wbar = static_cast<int>(uniform(rng, 5, 14));
      cv::rectangle(bg, cv::Rect(x, 0, wbar, horizon), cv::Scalar(uniform(rng, 60, 95)), cv::FILLED);
    }
    for (int y = static_cast<int>(uniform(rng, 10, 40)); y < horizon; y += static_cast<int>(uniform(rng, 45, 90))) {
      // (the grey first, then the height: the order of sim/random.h's gaussian2)
      const double grey = uniform(rng, 140, 170);
      const int height = static_cast<int>(uniform(rng, 3, 7));
      cv::rectangle(bg, cv::Rect(0, y, m.W, height), cv::Scalar(grey), cv::FILLED);
    }
    cv::Mat blobs(12, 16, CV_32F), fine(m.H, m.W, CV_32F);
    for (int y = 0; y < blobs.rows; ++y)
      for (int x = 0; x < blobs.cols; ++x) blobs.at<float>(y, x) = static_cast<float>(uniform(rng, -18, 18));
    cv::resize(blobs, blobs, bg.size(), 0, 0, cv::INTER_CUBIC);
    fillGaussian(fine, 5.0);
    cv::GaussianBlur(fine, fine, cv::Size(0, 0), 0.8);
    bg += blobs + fine;
    cv::Mat bg8;
    bg.convertTo(bg8, CV_8U);
    m.backgrounds.push_back(bg8);
    // Lighting shape: a gradient and a vignette.
    cv::Mat light(m.H, m.W, CV_32F);
    const double gx = uniform(rng, -1, 1), gy = uniform(rng, -1, 1);
    const double cx = uniform(rng, 0.3, 0.7) * m.W, cy = uniform(rng, 0.3, 0.7) * m.H;
    for (int y = 0; y < m.H; ++y)
      for (int x = 0; x < m.W; ++x) {
        const double r2 = std::pow((x - cx) / (0.5 * m.W), 2) + std::pow((y - cy) / (0.5 * m.H), 2);
        light.at<float>(y, x) =
            static_cast<float>(gx * (x / double(m.W) - 0.5) + gy * (y / double(m.H) - 0.5) - 0.35 * r2 + 0.2);
      }
    m.lighting.push_back(light);
  }
  m.noise.create(m.H + kNoisePad, m.W + kNoisePad, CV_32F);
  fillGaussian(m.noise, 1.0);
}

CameraImageRenderer::~CameraImageRenderer() = default;

cv::Mat CameraImageRenderer::render(const Pose3& T_map_camera, const TagMap& tags, const RenderOptions& o,
                                    Rng& rng) const {
  const Impl& m = *impl_;
  const int variant = static_cast<int>(rng() % kBackgroundVariants);
  cv::Mat img = m.backgrounds[static_cast<std::size_t>(variant)].clone();
  const int ss = std::max(1, o.supersampling);

  struct Drawn {
    const MapTag* tag;
    double distance;
  };
  std::vector<Drawn> drawn;
  for (const MapTag& t : tags.tags()) {
    const TagView v = viewTag(m.camera, T_map_camera, t, o.world, o.visibility);
    if (v.visibility == TagVisibility::kVisible) drawn.push_back({&t, v.distance_m});
  }
  std::sort(drawn.begin(), drawn.end(), [](const Drawn& a, const Drawn& b) { return a.distance > b.distance; });
  const Pose3 T_camera_map = T_map_camera.inverse();
  for (const Drawn& d : drawn) {
    const MapTag& tag = *d.tag;
    const TagBitmap bm = m.bitmap(tag.family, tag.id);
    const double cell = tag.size_m / (2.0 * bm.half_black);
    const double half_total = 0.5 * bm.total;
    const Pose3 T_ct = T_camera_map * tag.T_map_tag;
    const Eigen::Matrix3d R = T_ct.linear();
    const Eigen::Vector3d t = T_ct.translation(), nz = R.col(2);
    // Region: the projected paper outline (edges sampled, distortion bends them).
    const double half_paper = (half_total + kQuietZoneCells) * cell;
    Eigen::Vector2d lo(1e9, 1e9), hi(-1e9, -1e9);
    bool ok = true;
    for (int e = 0; e < 16 && ok; ++e) {
      const double s = -1.0 + 2.0 * (e % 4) / 4.0;
      const int side = e / 4;
      const Eigen::Vector3d p_tag = side == 0 ? Eigen::Vector3d(s, -1, 0) : side == 1 ? Eigen::Vector3d(1, s, 0)
                                    : side == 2 ? Eigen::Vector3d(-s, 1, 0) : Eigen::Vector3d(-1, -s, 0);
      Eigen::Vector2d px;
      ok = m.camera.project(T_ct * (p_tag * half_paper), &px);
      lo = lo.cwiseMin(px);
      hi = hi.cwiseMax(px);
    }
    if (!ok) continue;
    Eigen::Vector2d blur = Eigen::Vector2d::Zero();
    if (o.T_map_camera_open && o.T_map_camera_close) {
      Eigen::Vector2d a, b;
      const Pose3 T_open = o.T_map_camera_open->inverse() * tag.T_map_tag;
      const Pose3 T_close = o.T_map_camera_close->inverse() * tag.T_map_tag;
      if (m.camera.project(T_open.translation(), &a) && m.camera.project(T_close.translation(), &b)) blur = b - a;
    }
    const int pad = 2 + static_cast<int>(std::ceil(0.5 * blur.norm()));
    const cv::Point roi_lo(static_cast<int>(std::floor(lo.x())) - pad, static_cast<int>(std::floor(lo.y())) - pad);
    const cv::Point roi_hi(static_cast<int>(std::ceil(hi.x())) + pad + 1, static_cast<int>(std::ceil(hi.y())) + pad + 1);
    const cv::Rect roi = cv::Rect(roi_lo, roi_hi) & cv::Rect(0, 0, m.W, m.H);
    if (roi.width <= 0 || roi.height <= 0) continue;
    const double nzt = nz.dot(t);
    auto cellsAt = [&](int i, int j) {
      const Eigen::Vector3d& ray = m.corner_rays[static_cast<std::size_t>(j * (m.W + 1) + i)];
      CellCoords c;
      if (!ray.allFinite()) return c;  // beyond the lens's field: background
      const double denom = nz.dot(ray);
      if (denom > -1e-9) return c;
      const double lambda = nzt / denom;
      if (lambda <= 0) return c;
      const Eigen::Vector3d local = R.transpose() * (lambda * ray - t);
      c.u = local.x() / cell + half_total;
      c.v = half_total - local.y() / cell;
      c.ok = true;
      return c;
    };
    const double white = uniform(rng, 195, 225), black = uniform(rng, 18, 35);
    m.drawTag(img, roi, bm, cellsAt, black, white, ss, blur);
    if (uniform01(rng) < o.occlusion_probability) {  // a bar (a pole, a box edge) covers part of the tag
      const double f = uniform(rng, 0.25, 0.5);
      const int side = static_cast<int>(rng() % 4);
      cv::Rect bar = roi;
      if (side == 0) bar.width = static_cast<int>(roi.width * f);
      if (side == 1) bar.x += roi.width - static_cast<int>(roi.width * f);
      if (side == 2) bar.height = static_cast<int>(roi.height * f);
      if (side == 3) bar.y += roi.height - static_cast<int>(roi.height * f);
      cv::rectangle(img, bar & cv::Rect(0, 0, m.W, m.H), cv::Scalar(uniform(rng, 40, 170)), cv::FILLED);
    }
  }
  for (const Sighting& sp : o.spurious) {  // flat patterns: cell coords through a homography
    const TagBitmap bm = m.bitmap(sp.family, sp.tag_id);
    const double half_total = 0.5 * bm.total;
    std::vector<cv::Point2f> src, dst;
    const double X[4] = {-1, 1, 1, -1}, Y[4] = {-1, -1, 1, 1};
    for (int k = 0; k < 4; ++k) {
      src.emplace_back(static_cast<float>(sp.corners_px[k].x()), static_cast<float>(sp.corners_px[k].y()));
      dst.emplace_back(static_cast<float>(half_total + X[k] * bm.half_black),
                       static_cast<float>(half_total - Y[k] * bm.half_black));
    }
    const cv::Matx33d Hm = cv::getPerspectiveTransform(src, dst);
    cv::Rect roi = cv::boundingRect(src);
    const int grow = roi.width / 2 + 4;
    roi = cv::Rect(roi.x - grow, roi.y - grow, roi.width + 2 * grow, roi.height + 2 * grow) & cv::Rect(0, 0, m.W, m.H);
    auto cellsAt = [&](int i, int j) {
      const cv::Vec3d q = Hm * cv::Vec3d(i - 0.5, j - 0.5, 1.0);
      CellCoords c;
      c.ok = std::fabs(q[2]) > 1e-12;
      if (c.ok) {
        c.u = q[0] / q[2];
        c.v = q[1] / q[2];
      }
      return c;
    };
    const double white = uniform(rng, 195, 225);  // (white first: the order of sim/random.h's gaussian2)
    const double black = uniform(rng, 18, 35);
    m.drawTag(img, roi, bm, cellsAt, black, white, ss, Eigen::Vector2d::Zero());
  }
  // Lighting and sensor noise over the whole image.
  const float lv = static_cast<float>(o.lighting_variation);
  const float frame_gain = static_cast<float>(1.0 + o.lighting_variation * uniform(rng, -0.4, 0.4));
  const float sigma = static_cast<float>(o.sensor_noise_grey);
  const int ox = static_cast<int>(rng() % kNoisePad), oy = static_cast<int>(rng() % kNoisePad);
  const cv::Mat& light = m.lighting[static_cast<std::size_t>(variant)];
  for (int y = 0; y < m.H; ++y) {
    std::uint8_t* row = img.ptr<std::uint8_t>(y);
    const float* l = light.ptr<float>(y);
    const float* nz = m.noise.ptr<float>(y + oy) + ox;
    for (int x = 0; x < m.W; ++x) {
      const float v = row[x] * frame_gain * (1.0f + lv * l[x]) + sigma * nz[x];
      row[x] = static_cast<std::uint8_t>(std::clamp(v + 0.5f, 0.0f, 255.0f));
    }
  }
  return img;
}

int tagFamilyCodeCount(const std::string& family) {
  auto count = [](apriltag_family_t* f, void (*destroy)(apriltag_family_t*)) {
    const int n = static_cast<int>(f->ncodes);
    destroy(f);
    return n;
  };
  if (family == "tag36h11") return count(tag36h11_create(), tag36h11_destroy);
  if (family == "tag25h9") return count(tag25h9_create(), tag25h9_destroy);
  if (family == "tag16h5") return count(tag16h5_create(), tag16h5_destroy);
  if (family == "tagStandard41h12") return count(tagStandard41h12_create(), tagStandard41h12_destroy);
  return 0;
}

RenderOptions renderOptionsFromScenario(const Scenario& s) {
  RenderOptions o;
  o.visibility = s.visibility;
  o.sensor_noise_grey = s.rendering.sensor_noise_grey;
  o.lighting_variation = s.rendering.lighting_variation;
  o.occlusion_probability = s.rendering.occlusion_probability;
  o.supersampling = s.rendering.supersampling;
  return o;
}

cv::Mat renderCameraImage(const CameraModel& camera, const Pose3& T_map_camera, const TagMap& tags,
                          const RenderOptions& options, Rng& rng) {
  const CameraImageRenderer renderer(camera, options.background_seed);
  return renderer.render(T_map_camera, tags, options, rng);
}

}  // namespace visualloc
