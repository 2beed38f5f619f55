// AprilTag detection: a thin RAII wrapper of libapriltag.
//
// Corners come out in this project's pixel convention (centre of pixel (0,0)
// at (0,0)): libapriltag's p[k] and c minus 0.5 in x and y, shifted once
// here. Corner order is libapriltag's p[k] (core/tag_geometry.h).
// Not thread-safe: one TagDetector per thread (libapriltag's own worker pool
// is set by `threads`).
#pragma once

#include <memory>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "visualloc/core/image_view.h"
#include "visualloc/core/tag_geometry.h"

namespace visualloc {

struct TagDetection {
  std::string family;
  int id = 0;
  TagCornersPx corners_px;    // raw (distorted) pixels, our convention
  Eigen::Vector2d center_px;  // likewise
  double decision_margin = 0.0;
  int hamming = 0;
};

struct DetectorOptions {
  std::vector<std::string> families{"tag36h11"};  // tag36h11 tag25h9 tag16h5 tagStandard41h12
  float decimate = 1.0f;      // quad_decimate
  float blur_sigma = 0.0f;    // quad_sigma
  int threads = 1;
  bool refine_edges = true;
  double sharpening = 0.25;   // decode_sharpening
  double min_decision_margin = 0.0;  // weaker decodes are dropped
  int max_hamming = 1;               // decodes with more corrected bits are dropped (0..2)
};
// Valid ranges (checked by TagDetector's constructor): families non-empty,
// known and distinct; decimate >= 1; blur_sigma finite (negative sharpens, as
// in libapriltag); 1 <= threads <= 64; sharpening finite and >= 0;
// min_decision_margin finite and >= 0; max_hamming in 0..2.
// Detections are returned sorted by family (in the order of `families`), id,
// centre y, centre x.

// The families this build can detect.
std::vector<std::string> supportedTagFamilies();

class TagDetector {
 public:
  // Throws InputError on an unknown family or an option out of range.
  explicit TagDetector(const DetectorOptions& options = {});
  ~TagDetector();
  TagDetector(const TagDetector&) = delete;
  TagDetector& operator=(const TagDetector&) = delete;

  // Detects tags in an 8-bit grey or BGR image. Throws InputError for an
  // empty image, one smaller than 8x8 pixels (libapriltag silently returns
  // nothing there) or larger than 8192x8192, a row stride shorter than a row,
  // or an unsupported channel count.
  std::vector<TagDetection> detect(const ImageView& image) const;

  // Detects tags only inside the region of interest [roi_x, roi_x + roi_w) x
  // [roi_y, roi_y + roi_h) (integer pixel indices) of `image`; corners and
  // centres are returned in full-image pixels (our convention). The region is
  // clipped to the image; a clipped region smaller than 8x8 pixels yields no
  // detections (it is not an error: guided search near a border). Its origin
  // is then moved down/left by up to 4 * decimate - 1 pixels onto
  // libapriltag's tile grid, so that a tag well inside the region gets the
  // same corners as in a full-image detection. Throws InputError for a bad
  // image (as above) or roi_w / roi_h <= 0.
  std::vector<TagDetection> detect(const ImageView& image, int roi_x, int roi_y, int roi_w,
                                   int roi_h) const;
  // The same, appending to *out (which keeps its capacity between calls):
  // the appended detections are sorted among themselves.
  void detectAppend(const ImageView& image, int roi_x, int roi_y, int roi_w, int roi_h,
                    std::vector<TagDetection>* out) const;

  const DetectorOptions& options() const { return options_; }

 private:
  struct Impl;
  DetectorOptions options_;
  std::unique_ptr<Impl> impl_;
};

}  // namespace visualloc
