#include "visualloc/localizer/localizer.h"

#include "localizer/camera_detector.h"
#include "localizer/fusion_modes.h"
#include "visualloc/core/error.h"

namespace visualloc {

bool parseFusionMode(const std::string& name, FusionMode* mode) {
  if (name == "ekf") *mode = FusionMode::kEkf;
  else if (name == "seed") *mode = FusionMode::kSeed;
  else if (name == "odometry") *mode = FusionMode::kOdometry;
  else return false;
  return true;
}

const char* fusionModeName(FusionMode m) {
  switch (m) {
    case FusionMode::kEkf: return "ekf";
    case FusionMode::kSeed: return "seed";
    case FusionMode::kOdometry: return "odometry";
  }
  return "ekf";
}

namespace {

bool finitePose(const Pose3& T) { return T.matrix().allFinite(); }

}  // namespace

// What every mode shares; the mode itself (localizer/fusion_modes.h) does the rest.
struct Localizer::Impl {
  std::vector<std::unique_ptr<CameraDetector>> detectors;  // one per camera, made on first use
  std::vector<TagDetection> detections;                    // addImage's, reused
  bool have_odom = false;
  TimeNs last_odom_stamp = 0;
  LocalizerStatus status;
  std::unique_ptr<ModeFusion> mode;  // made last: it counts in `status`
};

Localizer::Localizer(TagMap map, Rig rig, const LocalizerOptions& options)
    : map_(std::move(map)), rig_(std::move(rig)), options_(options), impl_(std::make_unique<Impl>()) {
  if (rig_.cameras.empty()) throw InputError("the rig has no cameras");
  if (!(options_.measurement.pixel_sigma_px > 0)) throw InputError("measurement pixel sigma must be > 0");
  impl_->detectors.resize(rig_.cameras.size());
  options_.guided.max_range_m = options_.measurement.max_range_m;
  validateGuidedOptions(options_.guided);  // its errors now, not at the first image
  impl_->mode = makeModeFusion(ModeContext{&map_, &rig_, &options_, &impl_->status});
}

std::optional<GuidedPrior> Localizer::predict(TimeNs stamp_ns) const { return impl_->mode->predict(stamp_ns); }

Localizer::~Localizer() = default;

void Localizer::addOdometry(TimeNs stamp_ns, const Pose3& T_odom_base) {
  Impl& m = *impl_;
  if (!finitePose(T_odom_base) || (m.have_odom && stamp_ns <= m.last_odom_stamp)) {
    ++m.status.odometry_rejected;
    return;
  }
  m.have_odom = true;
  m.last_odom_stamp = stamp_ns;
  m.mode->addOdometry(stamp_ns, T_odom_base);
}

std::vector<Estimate> Localizer::flushOutput() { return impl_->mode->flushOutput(); }

void Localizer::setPose(TimeNs stamp_ns, const Pose2& T_map_base, const Cov3& covariance) {
  impl_->mode->setPose(stamp_ns, T_map_base, covariance);
}

TimeNs Localizer::captureStamp(int camera_index, TimeNs stamp_ns) const {
  return stamp_ns + secondsToNs(rig_.cameras[camera_index].time_offset_s);
}

ImageReport Localizer::addImage(TimeNs stamp_ns, int camera_index, const ImageView& image) {
  ImageReport report;
  report.stamp_ns = stamp_ns;
  report.camera_index = camera_index;
  if (camera_index < 0 || camera_index >= static_cast<int>(rig_.cameras.size())) {
    report.outcome = ImageOutcome::kUnknownCamera;
    report.outcome_detail = std::to_string(camera_index);
    return report;
  }
  auto& detector = impl_->detectors[camera_index];
  if (!detector) detector = std::make_unique<CameraDetector>(map_, options_);
  const std::optional<GuidedPrior> prior =
      usesGuidedSearch(options_) ? predict(captureStamp(camera_index, stamp_ns)) : std::optional<GuidedPrior>();
  std::vector<TagDetection>& detections = impl_->detections;
  if (!detector->detect(stamp_ns, rig_.cameras[camera_index], image, prior, &detections, &report)) {
    ++impl_->status.images_rejected;
    return report;
  }
  ImageReport fused = addDetections(stamp_ns, camera_index, detections);
  copyDetectionInfo(report, &fused);
  return fused;
}

ImageReport Localizer::addDetections(TimeNs stamp_ns, int camera_index, const std::vector<TagDetection>& detections) {
  Impl& m = *impl_;
  ImageReport report;
  report.stamp_ns = stamp_ns;
  report.camera_index = camera_index;
  ++m.status.images;
  if (camera_index < 0 || camera_index >= static_cast<int>(rig_.cameras.size())) {
    report.outcome = ImageOutcome::kUnknownCamera;
    report.outcome_detail = std::to_string(camera_index);
    return report;
  }
  if (detections.empty()) {
    report.outcome = ImageOutcome::kNoTags;
    return report;
  }
  ++m.status.images_with_tags;
  m.status.tags_seen += static_cast<long>(detections.size());
  // Fused where the odometry clock says the image was taken (rig.yaml time_offset_s).
  const TimeNs capture_ns = captureStamp(camera_index, stamp_ns);

  std::vector<TagObservation> observations;
  observations.reserve(detections.size());
  for (const auto& d : detections) {
    observations.push_back(TagObservation{camera_index, d.family, d.id, d.corners_px});
    TagReport t;
    t.family = d.family;
    t.id = d.id;
    t.corners_px = d.corners_px;
    report.tags.push_back(t);
  }

  m.mode->addObservations(capture_ns, camera_index, observations, &report);
  return report;
}

std::optional<Estimate> Localizer::estimate() const {
  if (!impl_->have_odom) return std::nullopt;
  return impl_->mode->estimate();
}

LocalizerStatus Localizer::status() const {
  LocalizerStatus s = impl_->status;
  impl_->mode->fillStatus(&s);
  return s;
}

}  // namespace visualloc
