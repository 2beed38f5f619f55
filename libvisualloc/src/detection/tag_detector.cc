// TagDetector: RAII over libapriltag 3.3 (detector, families, detections).
//
// The one place where libapriltag's pixel convention (centre of pixel (0,0) at
// (0.5,0.5)) is converted to ours (centre at (0,0)): kApriltagToOurs below.
#include "visualloc/detection/tag_detector.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <tuple>

#include <apriltag/apriltag.h>
#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#include "detection/apriltag_families.h"
#include "visualloc/core/error.h"

namespace visualloc {
namespace {

// libapriltag p[k], c -> our pixels (doc/formats.md, "Pixel coordinates").
constexpr double kApriltagToOurs = -0.5;

using apriltag_families::FamilyEntry;
using apriltag_families::findFamily;

void validate(const DetectorOptions& o) {
  auto bad = [](const std::string& key, const std::string& msg) {
    throw InputError("", 0, "detector." + key, msg);
  };
  if (o.families.empty()) bad("families", "at least one tag family is needed");
  for (std::size_t i = 0; i < o.families.size(); ++i) {
    if (!findFamily(o.families[i])) {
      std::string known;
      for (const auto& f : supportedTagFamilies()) known += (known.empty() ? "" : ", ") + f;
      bad("families", "unknown tag family '" + o.families[i] + "' (supported: " + known + ")");
    }
    for (std::size_t j = 0; j < i; ++j)
      if (o.families[j] == o.families[i]) bad("families", "family '" + o.families[i] + "' given twice");
  }
  if (!(std::isfinite(o.decimate) && o.decimate >= 1.0f))
    bad("decimate", "must be >= 1, got " + std::to_string(o.decimate));
  if (!std::isfinite(o.blur_sigma)) bad("blur_sigma", "must be finite");
  if (o.threads < 1 || o.threads > 64) bad("threads", "must be in 1..64, got " + std::to_string(o.threads));
  if (!(std::isfinite(o.sharpening) && o.sharpening >= 0.0))
    bad("sharpening", "must be finite and >= 0, got " + std::to_string(o.sharpening));
  if (!(std::isfinite(o.min_decision_margin) && o.min_decision_margin >= 0.0))
    bad("min_decision_margin", "must be finite and >= 0, got " + std::to_string(o.min_decision_margin));
  if (o.max_hamming < 0 || o.max_hamming > 2)
    bad("max_hamming", "must be in 0..2, got " + std::to_string(o.max_hamming));
}

void checkImage(const ImageView& im) {
  if (im.data == nullptr || im.width <= 0 || im.height <= 0)
    throw InputError("", 0, "image", "empty image");
  if (im.channels != 1 && im.channels != 3)
    throw InputError("", 0, "image",
                     "expected an 8-bit grey (1 channel) or BGR (3 channels) image, got " +
                         std::to_string(im.channels) + " channels");
  if (im.width < 8 || im.height < 8)
    throw InputError("", 0, "image",
                     "image of " + std::to_string(im.width) + "x" + std::to_string(im.height) +
                         " pixels is smaller than the 8x8 libapriltag needs");
  // libapriltag needs ~20 bytes a pixel: a huge image would exhaust memory
  // (and take minutes) rather than fail. 64 Mpixel = 8192 x 8192.
  constexpr long long kMaxPixels = 8192LL * 8192LL;
  if (static_cast<long long>(im.width) * im.height > kMaxPixels)
    throw InputError("", 0, "image",
                     "image of " + std::to_string(im.width) + "x" + std::to_string(im.height) +
                         " pixels is larger than the 8192x8192 the detector takes");
  if (static_cast<long long>(im.stride_bytes) < static_cast<long long>(im.width) * im.channels)
    throw InputError("", 0, "image",
                     "row stride " + std::to_string(im.stride_bytes) + " bytes is shorter than a row (" +
                         std::to_string(im.width * im.channels) + " bytes)");
}

// Period [px of the full image] of libapriltag's threshold tiles (4 x 4
// pixels of the decimated image): 4 * decimate for an integer factor; its
// 1.5 path resamples 3 pixels to 2, so 12 there. Other fractions fall back to
// the integer part (libapriltag 3.3 does the same).
int gridOf(float decimate) {
  if (decimate == 1.5f) return 12;
  return 4 * std::max(1, static_cast<int>(decimate));
}

}  // namespace

std::vector<std::string> supportedTagFamilies() {
  std::vector<std::string> out;
  for (const auto& f : apriltag_families::kFamilies) out.emplace_back(f.name);
  return out;
}

struct TagDetector::Impl {
  apriltag_detector_t* td = nullptr;
  // Families in the order of options.families; each owned here.
  std::vector<std::pair<const FamilyEntry*, apriltag_family_t*>> families;

  ~Impl() {
    if (td) apriltag_detector_destroy(td);  // does not free the families
    for (auto& f : families) f.first->destroy(f.second);
  }
};

TagDetector::TagDetector(const DetectorOptions& options) : options_(options), impl_(new Impl) {
  validate(options_);
  impl_->td = apriltag_detector_create();
  if (!impl_->td) throw std::runtime_error("libapriltag: apriltag_detector_create failed");
  apriltag_detector_t* td = impl_->td;
  td->quad_decimate = options_.decimate;
  td->quad_sigma = options_.blur_sigma;
  td->nthreads = options_.threads;
  td->refine_edges = options_.refine_edges;
  td->decode_sharpening = options_.sharpening;
  for (const auto& name : options_.families) {
    const FamilyEntry* entry = findFamily(name);
    apriltag_family_t* fam = entry->create();
    if (!fam) throw std::runtime_error("libapriltag: cannot create family " + name);
    impl_->families.emplace_back(entry, fam);
    // The quick-decode table corrects up to max_hamming bits; detections with
    // more errors are never produced (and are filtered again below).
    apriltag_detector_add_family_bits(td, fam, options_.max_hamming);
  }
}

TagDetector::~TagDetector() = default;

std::vector<TagDetection> TagDetector::detect(const ImageView& image) const {
  return detect(image, 0, 0, image.width, image.height);
}

std::vector<TagDetection> TagDetector::detect(const ImageView& image, int roi_x, int roi_y, int roi_w,
                                              int roi_h) const {
  std::vector<TagDetection> out;
  detectAppend(image, roi_x, roi_y, roi_w, roi_h, &out);
  return out;
}

void TagDetector::detectAppend(const ImageView& image, int roi_x, int roi_y, int roi_w, int roi_h,
                               std::vector<TagDetection>* out_ptr) const {
  checkImage(image);
  if (roi_w <= 0 || roi_h <= 0)
    throw InputError("", 0, "roi",
                     "region of interest must have a positive size, got " + std::to_string(roi_w) + "x" +
                         std::to_string(roi_h));
  // Clip the region to the image (64-bit: roi_x + roi_w may overflow int).
  int x0 = static_cast<int>(std::clamp<long long>(roi_x, 0, image.width));
  int y0 = static_cast<int>(std::clamp<long long>(roi_y, 0, image.height));
  const int x1 = static_cast<int>(std::clamp<long long>(static_cast<long long>(roi_x) + roi_w, 0, image.width));
  const int y1 = static_cast<int>(std::clamp<long long>(static_cast<long long>(roi_y) + roi_h, 0, image.height));
  if (x1 - x0 < 8 || y1 - y0 < 8) return;
  // Widen the region's origin down to libapriltag's tile grid (4 x 4 pixels of
  // the decimated image), so that a tag inside it is thresholded, and so
  // detected, exactly as in a full-image detection.
  const int grid = gridOf(options_.decimate);
  x0 -= x0 % grid;
  y0 -= y0 % grid;
  const int w = x1 - x0, h = y1 - y0;

  // The sub-image as an OpenCV header (no copy), then grey.
  const cv::Mat full(image.height, image.width, image.channels == 3 ? CV_8UC3 : CV_8UC1,
                     const_cast<std::uint8_t*>(image.data), static_cast<std::size_t>(image.stride_bytes));
  const cv::Mat roi = full(cv::Rect(x0, y0, w, h));
  cv::Mat grey;
  if (image.channels == 3) {
    cv::cvtColor(roi, grey, cv::COLOR_BGR2GRAY);
  } else if (options_.blur_sigma != 0.0f && options_.decimate <= 1.0f) {
    // libapriltag then blurs its input in place: never touch the caller's pixels.
    grey = roi.clone();
  } else {
    grey = roi;  // read only by libapriltag
  }
  image_u8_t im{grey.cols, grey.rows, static_cast<int32_t>(grey.step[0]), grey.data};

  zarray_t* dets = apriltag_detector_detect(impl_->td, &im);
  if (!dets) throw std::runtime_error("libapriltag: apriltag_detector_detect failed");
  const std::unique_ptr<zarray_t, void (*)(zarray_t*)> free_dets(dets, apriltag_detections_destroy);
  std::vector<TagDetection>& out = *out_ptr;
  const std::size_t first = out.size();
  out.reserve(first + static_cast<std::size_t>(zarray_size(dets)));
  for (int i = 0; i < zarray_size(dets); ++i) {
    apriltag_detection_t* det = nullptr;
    zarray_get(dets, i, &det);
    if (det->hamming > options_.max_hamming || det->decision_margin < options_.min_decision_margin) continue;
    TagDetection d;
    for (const auto& f : impl_->families)
      if (f.second == det->family) d.family = f.first->name;
    d.id = det->id;
    const double dx = kApriltagToOurs + x0, dy = kApriltagToOurs + y0;
    for (int k = 0; k < 4; ++k) d.corners_px[k] = Eigen::Vector2d(det->p[k][0] + dx, det->p[k][1] + dy);
    d.center_px = Eigen::Vector2d(det->c[0] + dx, det->c[1] + dy);
    d.decision_margin = det->decision_margin;
    d.hamming = det->hamming;
    out.push_back(std::move(d));
  }

  auto familyRank = [this](const std::string& name) {
    return std::find(options_.families.begin(), options_.families.end(), name) - options_.families.begin();
  };
  std::sort(out.begin() + static_cast<std::ptrdiff_t>(first), out.end(), [&](const TagDetection& a, const TagDetection& b) {
    return std::make_tuple(familyRank(a.family), a.id, a.center_px.y(), a.center_px.x()) <
           std::make_tuple(familyRank(b.family), b.id, b.center_px.y(), b.center_px.x());
  });
}

}  // namespace visualloc
