// Fuzz entry of the detector's image input (detection/tag_detector.h).
//
// Input: a 16-byte header, then pixels (tiled over the image when short):
//   0-1  width (uint16, little endian)      2-3  height (uint16)
//   4    channels (uint8, as given: only 1 and 3 are valid)
//   5    stride - width * channels (int8; negative makes an invalid view)
//   6-13 region of interest x, y, w, h (int16 each)
//   14   options: bits 0-1 decimate 1 / 2 / 1.5 / 3, bit 2 blur_sigma 0.8,
//        bit 3 families tag36h11 + tag25h9, bit 4 refine_edges off
//   15   bit 0: data pointer null
// A valid view (checked here independently, in 64-bit arithmetic) gets a
// buffer of stride x height bytes; an invalid one a buffer that is too small,
// so that a check the detector forgets reads out of bounds (ASan).
// Oracle: an invalid view or region is an InputError, a valid one is not;
// detections are finite, of a requested family, within max_hamming, and the
// region's detections lie inside the region (plus libapriltag's tile grid).
#include <algorithm>
#include <map>
#include <memory>
#include <vector>

#include "fuzz_entries.h"
#include "visualloc/core/error.h"
#include "visualloc/detection/tag_detector.h"

namespace visualloc {
namespace fuzz {
namespace {

constexpr std::size_t kHeaderBytes = 16;
constexpr long long kMaxImageBytes = 1 << 17;  // larger images are slow, not more interesting
constexpr int kMaxGridPx = 12;                  // libapriltag's tile grid, at most (decimate 1.5 or 3)

int u16(const std::uint8_t* p) { return p[0] | (p[1] << 8); }
int i16(const std::uint8_t* p) { return static_cast<std::int16_t>(static_cast<std::uint16_t>(u16(p))); }

// Detectors are costly to create (quick-decode tables): one per option set, kept.
const TagDetector& detectorFor(int bits) {
  static std::map<int, std::unique_ptr<TagDetector>> cache;
  auto& d = cache[bits];
  if (!d) {
    DetectorOptions o;
    const float decimates[4] = {1.0f, 2.0f, 1.5f, 3.0f};
    o.decimate = decimates[bits & 3];
    o.blur_sigma = (bits & 4) ? 0.8f : 0.0f;
    if (bits & 8) o.families = {"tag36h11", "tag25h9"};
    o.refine_edges = !(bits & 16);
    d = std::make_unique<TagDetector>(o);
  }
  return *d;
}

void checkDetections(const std::vector<TagDetection>& dets, const TagDetector& detector, double x0,
                     double y0, double x1, double y1, const char* call) {
  const DetectorOptions& o = detector.options();
  for (const TagDetection& d : dets) {
    bool known = false;
    for (const auto& f : o.families) known = known || f == d.family;
    if (!known) oracleFailed(std::string(call) + ": a detection of a family not asked for");
    if (d.hamming < 0 || d.hamming > o.max_hamming) oracleFailed(std::string(call) + ": hamming out of range");
    for (const auto& c : d.corners_px)
      if (!c.allFinite()) oracleFailed(std::string(call) + ": a non-finite corner");
    const Eigen::Vector2d& c = d.center_px;
    if (!c.allFinite() || c.x() < x0 || c.x() > x1 || c.y() < y0 || c.y() > y1)
      oracleFailed(std::string(call) + ": a tag centre outside the pixels it was detected in");
  }
}

template <typename F>
void mustReject(const char* call, F&& f) {
  try {
    f();
  } catch (const InputError&) {
    return;
  }
  oracleFailed(std::string(call) + " accepted an invalid image or region");
}

}  // namespace

Outcome detectorImage(const std::uint8_t* data, std::size_t size) {
  if (size < kHeaderBytes) return Outcome::kIgnored;
  const long long width = u16(data), height = u16(data + 2), channels = data[4];
  const long long row = width * channels;
  const long long stride = row + static_cast<std::int8_t>(data[5]);
  const int roi_x = i16(data + 6), roi_y = i16(data + 8), roi_w = i16(data + 10), roi_h = i16(data + 12);
  const int option_bits = data[14] & 31;
  const bool null_data = data[15] & 1;
  const std::uint8_t* pixels = data + kHeaderBytes;
  const std::size_t n_pixels = size - kHeaderBytes;

  const bool valid = !null_data && width >= 8 && height >= 8 && (channels == 1 || channels == 3) &&
                     stride >= row;
  if (valid && stride * height > kMaxImageBytes) return Outcome::kIgnored;
  // A valid view gets its whole buffer; an invalid one at most what the input holds.
  std::vector<std::uint8_t> buffer(valid ? static_cast<std::size_t>(stride * height)
                                         : std::max<std::size_t>(n_pixels, 1));
  for (std::size_t i = 0; i < buffer.size() && n_pixels > 0; ++i) buffer[i] = pixels[i % n_pixels];

  ImageView view;
  view.width = static_cast<int>(width);
  view.height = static_cast<int>(height);
  view.channels = static_cast<int>(channels);
  view.stride_bytes = static_cast<int>(stride);
  view.data = null_data ? nullptr : buffer.data();
  const TagDetector& detector = detectorFor(option_bits);

  if (!valid) {
    mustReject("detect(image)", [&] { detector.detect(view); });
    mustReject("detect(image, roi)", [&] { detector.detect(view, roi_x, roi_y, roi_w, roi_h); });
    return Outcome::kRejected;
  }
  try {
    checkDetections(detector.detect(view), detector, -1.0, -1.0, width, height, "detect(image)");
  } catch (const InputError& e) {
    oracleFailed(std::string("detect(image) rejected a valid image: ") + e.what());
  }
  if (roi_w <= 0 || roi_h <= 0) {
    mustReject("detect(image, roi)", [&] { detector.detect(view, roi_x, roi_y, roi_w, roi_h); });
    return Outcome::kRejected;
  }
  // The region clipped to the image, its origin up to one tile grid lower.
  const double x0 = std::clamp<long long>(roi_x, 0, width), y0 = std::clamp<long long>(roi_y, 0, height);
  const double x1 = std::clamp<long long>(static_cast<long long>(roi_x) + roi_w, 0, width);
  const double y1 = std::clamp<long long>(static_cast<long long>(roi_y) + roi_h, 0, height);
  try {
    checkDetections(detector.detect(view, roi_x, roi_y, roi_w, roi_h), detector, x0 - kMaxGridPx - 1.0,
                    y0 - kMaxGridPx - 1.0, x1, y1, "detect(image, roi)");
  } catch (const InputError& e) {
    oracleFailed(std::string("detect(image, roi) rejected a valid region: ") + e.what());
  }
  return Outcome::kAccepted;
}

}  // namespace fuzz
}  // namespace visualloc
