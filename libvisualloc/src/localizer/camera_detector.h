// One camera's tag detection for the localizers (Localizer::addImage and
// OnlineLocalizer::addImage run this same code, so the robot and the bench
// detect alike): the image checked against the rig camera, then whole frames
// (full: at detector.decimate; d2: at decimate 2) or the guided search
// (detection/guided_detector.h) from the filter's prediction.
//
// Not thread-safe: one CameraDetector per camera. Detectors of different
// cameras may run at the same time (they share only the const map).
#pragma once

#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "visualloc/camera/rig.h"
#include "visualloc/detection/guided_detector.h"
#include "visualloc/detection/tag_detector.h"
#include "visualloc/localizer/localizer.h"

namespace visualloc {

// Whether addImage runs the guided search: it needs the ekf's covariance, so
// seed and odometry modes search whole frames.
bool usesGuidedSearch(const LocalizerOptions& options);

// Thread CPU time [ms]: what a stage cost this thread, whatever else the
// machine is doing.
double threadCpuMs();

// Empty if `image` can be given to `camera`'s detector, else why not
// (its size is not the camera model's).
std::string checkImage(const RigCamera& camera, const ImageView& image);

class CameraDetector {
 public:
  // `map` must outlive the detector; `options.guided.max_range_m` is used as
  // given (Localizer replaces it by measurement.max_range_m).
  CameraDetector(const TagMap& map, const LocalizerOptions& options);

  // Detects the tags of `image` (taken at stamp_ns by `camera`) into *out
  // (cleared first); `prior` is the filter's pose at the stamp (guided
  // search; ignored otherwise, nullopt: lost). Fills report's detect_ms,
  // full_frame, searched_fraction and search. A bad image (size, channels)
  // returns false with report->bad_image and report->outcome naming the problem.
  bool detect(TimeNs stamp_ns, const RigCamera& camera, const ImageView& image,
              const std::optional<GuidedPrior>& prior, std::vector<TagDetection>* out, ImageReport* report);

 private:
  const TagMap& map_;
  LocalizerOptions options_;
  std::unique_ptr<TagDetector> whole_;     // full, d2: made on first use
  std::unique_ptr<GuidedDetector> guided_; // guided: made on first use
};

// Copies what the detector filled (detect_ms, full_frame, searched_fraction,
// search) from `detected` into `fused` (the report of the fusion step).
void copyDetectionInfo(const ImageReport& detected, ImageReport* fused);

}  // namespace visualloc
