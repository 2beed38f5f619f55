#include "localizer/camera_detector.h"

#include <time.h>

#include "visualloc/core/error.h"

namespace visualloc {

bool usesGuidedSearch(const LocalizerOptions& options) {
  return options.detection == DetectionMode::kGuided && options.mode == FusionMode::kEkf;
}

double threadCpuMs() {
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return ts.tv_sec * 1e3 + ts.tv_nsec * 1e-6;
}

std::string checkImage(const RigCamera& camera, const ImageView& image) {
  const CameraModel& cam = camera.model;
  if (image.width == cam.width() && image.height == cam.height()) return "";
  return "image is " + std::to_string(image.width) + "x" + std::to_string(image.height) + ", camera '" +
         camera.name + "' is " + std::to_string(cam.width()) + "x" + std::to_string(cam.height());
}

CameraDetector::CameraDetector(const TagMap& map, const LocalizerOptions& options) : map_(map), options_(options) {}

bool CameraDetector::detect(TimeNs stamp_ns, const RigCamera& camera, const ImageView& image,
                            const std::optional<GuidedPrior>& prior, std::vector<TagDetection>* out,
                            ImageReport* report) {
  out->clear();
  const std::string bad = checkImage(camera, image);
  if (!bad.empty()) {
    report->outcome = ImageOutcome::kBadImage;
    report->outcome_detail = bad;
    report->bad_image = true;
    return false;
  }
  const double t0 = threadCpuMs();
  GuidedFrameInfo info;
  info.full_frame = true;
  info.searched_fraction = 1.0;
  const bool guided = usesGuidedSearch(options_);
  try {
    if (guided) {
      if (!guided_) guided_ = std::make_unique<GuidedDetector>(map_, options_.detector, options_.guided);
      *out = guided_->detect(image, stamp_ns, camera.model, camera.T_base_camera, prior, &info);
    } else {
      if (!whole_) {
        DetectorOptions o = options_.detector;
        if (options_.detection == DetectionMode::kDecimate2) o.decimate = 2.0f;
        whole_ = std::make_unique<TagDetector>(o);
      }
      whole_->detectAppend(image, 0, 0, image.width, image.height, out);
    }
  } catch (const InputError& e) {
    out->clear();
    report->outcome = ImageOutcome::kBadImage;
    report->outcome_detail = e.what();
    report->bad_image = true;
    return false;
  }
  report->detect_ms = threadCpuMs() - t0;
  report->full_frame = info.full_frame;
  report->searched_fraction = info.searched_fraction;
  report->search = guided ? info.why : detectionModeName(options_.detection);
  return true;
}

void copyDetectionInfo(const ImageReport& detected, ImageReport* fused) {
  fused->detect_ms = detected.detect_ms;
  fused->full_frame = detected.full_frame;
  fused->searched_fraction = detected.searched_fraction;
  fused->search = detected.search;
}

}  // namespace visualloc
