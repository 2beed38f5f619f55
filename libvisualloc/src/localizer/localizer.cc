#include "visualloc/localizer/localizer.h"

#include <cmath>
#include <algorithm>
#include <deque>
#include <map>

#include "localizer/camera_detector.h"
#include "localizer/output_smoother.h"
#include "localizer/suspicious_tags.h"
#include "visualloc/core/error.h"
#include "visualloc/core/tag_id.h"
#include "visualloc/pose/tag_pose.h"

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

// Stage costs are thread CPU time (threadCpuMs), ms.
double msSince(double t0_ms) { return threadCpuMs() - t0_ms; }

bool finitePose(const Pose3& T) { return T.matrix().allFinite(); }

// A lone mapped tag gated out while the filter is confident is suspicious
// (moved?) only if the filter is this sure of itself (1 sigma, m).
constexpr double kConfidentSigmaM = 0.05;

// Inserts r in stamp order (after those with the same stamp).
template <typename Reset>
void addOutputReset(std::deque<Reset>* resets, const Reset& r) {
  auto it = resets->end();
  while (it != resets->begin() && std::prev(it)->stamp_ns > r.stamp_ns) --it;
  resets->insert(it, r);
}

}  // namespace

struct Localizer::Impl {
  EkfFilter ekf;
  SeedFusion seed;
  std::vector<std::unique_ptr<CameraDetector>> detectors;  // one per camera, made on first use
  std::vector<TagDetection> detections;                    // addImage's, reused
  // odometry mode: start pose and the odometry there
  std::optional<Pose2> odom_start_map, odom_start_odom;
  std::optional<Pose2> last_odom;
  TimeNs last_odom_stamp = 0;
  int last_tags_used = 0;
  // ekf: the published pose (corrections spread out, the first fix withheld until sure).
  OutputSmoother smoother;
  long operator_poses = 0;
  // Delayed output (OnlineOptions::output_delay_s > 0, ekf): the odometry
  // samples not yet published, and the filter's resets (operator poses,
  // initializations, relocalizations) in stamp order, applied to the output
  // when the published stamp reaches theirs; the newest published estimate.
  struct OutputReset {
    TimeNs stamp_ns = 0;
    bool operator_pose = false;   // else a fix from tags
    bool relocalization = false;  // a fix from tags that relocalized
    Cov3 covariance = Cov3::Zero();  // operator pose: its covariance (sure enough to publish at once?)
  };
  std::deque<std::pair<TimeNs, Pose2>> held;
  std::deque<OutputReset> output_resets;
  long out_relocalizations = 0, out_operator_poses = 0;
  TimeNs out_stamp = 0;
  bool have_out = false;
  std::optional<Estimate> output;
  LocalizerStatus status;
  SuspiciousTags suspicious;

  Impl(const LocalizerOptions& o) : ekf(o.ekf), seed(o.seed), smoother(o) {}
};

Localizer::Localizer(TagMap map, Rig rig, const LocalizerOptions& options)
    : map_(std::move(map)), rig_(std::move(rig)), options_(options), impl_(std::make_unique<Impl>(options)) {
  if (rig_.cameras.empty()) throw InputError("the rig has no cameras");
  if (!(options_.measurement.pixel_sigma_px > 0)) throw InputError("measurement pixel sigma must be > 0");
  impl_->detectors.resize(rig_.cameras.size());
  options_.guided.max_range_m = options_.measurement.max_range_m;
  validateGuidedOptions(options_.guided);  // its errors now, not at the first image
}

std::optional<GuidedPrior> Localizer::predict(TimeNs stamp_ns) const {
  if (options_.mode != FusionMode::kEkf) return std::nullopt;
  // The filter in doubt (a measurement gated out lately, EkfFilter::inDoubt:
  // the robot may have been carried away, or started elsewhere): the
  // prediction is what is in doubt, so whole frames are searched.
  if (impl_->ekf.inDoubt(stamp_ns)) return std::nullopt;
  const auto s = impl_->ekf.current();
  const auto pose = impl_->ekf.poseAt(stamp_ns);
  if (!s || !pose) return std::nullopt;
  GuidedPrior p;
  p.T_map_base = toPose3(*pose);
  p.sigma_m = std::sqrt(std::max(0.0, s->P(0, 0) + s->P(1, 1)));
  p.sigma_yaw_rad = std::sqrt(std::max(0.0, s->P(2, 2)));
  return p;
}

Localizer::~Localizer() = default;

void Localizer::addOdometry(TimeNs stamp_ns, const Pose3& T_odom_base) {
  Impl& m = *impl_;
  if (!finitePose(T_odom_base) || (m.last_odom && stamp_ns <= m.last_odom_stamp)) {
    ++m.status.odometry_rejected;
    return;
  }
  const Pose2 odom = toPose2(T_odom_base);
  m.last_odom = odom;
  m.last_odom_stamp = stamp_ns;
  switch (options_.mode) {
    case FusionMode::kEkf: m.ekf.addOdometry(stamp_ns, T_odom_base); break;
    case FusionMode::kSeed: m.seed.addOdometry(stamp_ns, T_odom_base); break;
    case FusionMode::kOdometry:
      if (m.odom_start_map && !m.odom_start_odom) m.odom_start_odom = odom;
      break;
  }
  if (options_.mode != FusionMode::kEkf) return;
  if (delayedOutput()) {
    m.held.emplace_back(stamp_ns, odom);
    releaseOutput(stamp_ns - secondsToNs(options_.online.output_delay_s));
  } else {
    m.smoother.update(stamp_ns, odom, m.ekf.current(), m.ekf.relocalizations(), m.operator_poses);
  }
}

bool Localizer::delayedOutput() const {
  return options_.mode == FusionMode::kEkf && options_.online.output_delay_s > 0.0;
}

void Localizer::releaseOutput(TimeNs up_to_ns, std::vector<Estimate>* released) {
  Impl& m = *impl_;
  while (!m.held.empty() && m.held.front().first <= up_to_ns) {
    const auto [t, odom] = m.held.front();
    m.held.pop_front();
    // The resets the filter state at t includes, as the immediate output takes them.
    while (!m.output_resets.empty() && m.output_resets.front().stamp_ns <= t) {
      const Impl::OutputReset& r = m.output_resets.front();
      if (r.operator_pose) {
        ++m.out_operator_poses;
        m.smoother.operatorPose(r.covariance);
      } else {
        if (r.relocalization) ++m.out_relocalizations;
        m.smoother.startFixFromTags(std::nullopt);  // published once sure enough (OutputSmoother::update)
      }
      m.output_resets.pop_front();
    }
    const std::optional<EkfState> s = m.ekf.stateAt(t);
    m.smoother.update(t, odom, s, m.out_relocalizations, m.out_operator_poses);
    m.output = m.smoother.estimate(t, odom, s, m.last_tags_used);
    m.out_stamp = t;
    m.have_out = true;
    if (released && m.output) released->push_back(*m.output);
  }
}

std::vector<Estimate> Localizer::flushOutput() {
  std::vector<Estimate> released;
  if (delayedOutput() && !impl_->held.empty()) releaseOutput(impl_->held.back().first, &released);
  return released;
}

void Localizer::setPose(TimeNs stamp_ns, const Pose2& T_map_base, const Cov3& covariance) {
  Impl& m = *impl_;
  switch (options_.mode) {
    case FusionMode::kEkf:
      m.ekf.setPose(stamp_ns, T_map_base, covariance);
      ++m.operator_poses;
      // A rough pose ("about here", 1 m) is a prior, not a fix: published once the tags confirm it.
      if (delayedOutput()) addOutputReset(&m.output_resets, Impl::OutputReset{stamp_ns, true, false, covariance});
      else m.smoother.operatorPose(covariance);
      break;
    case FusionMode::kSeed: m.seed.setPose(T_map_base); break;
    case FusionMode::kOdometry:
      m.odom_start_map = T_map_base;
      m.odom_start_odom = m.last_odom;  // nullopt: taken from the next odometry sample
      break;
  }
}

TimeNs Localizer::captureStamp(int camera_index, TimeNs stamp_ns) const {
  return stamp_ns + secondsToNs(rig_.cameras[camera_index].time_offset_s);
}

ImageReport Localizer::addImage(TimeNs stamp_ns, int camera_index, const ImageView& image) {
  ImageReport report;
  report.stamp_ns = stamp_ns;
  report.camera_index = camera_index;
  if (camera_index < 0 || camera_index >= static_cast<int>(rig_.cameras.size())) {
    report.outcome = "unknown camera index " + std::to_string(camera_index);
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
    report.outcome = "unknown camera index " + std::to_string(camera_index);
    return report;
  }
  if (detections.empty()) {
    report.outcome = "no_tags";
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

  if (options_.mode == FusionMode::kSeed) {
    // The thesis: one robot pose per tag (best IPPE solution), weighted by distance.
    const double t0 = threadCpuMs();
    std::vector<SeedTagEstimate> per_tag;
    const RigCamera& cam = rig_.cameras[camera_index];
    for (std::size_t i = 0; i < observations.size(); ++i) {
      const MapTag* tag = map_.find(observations[i].family, observations[i].tag_id);
      TagReport& t = report.tags[i];
      if (!tag) {
        t.reason = "not_in_map";
        continue;
      }
      const auto cands = solveTagPoseCandidates(cam.model, observations[i].corners_px, tag->size_m);
      if (cands.empty()) {
        t.reason = "no_pose";
        continue;
      }
      const Pose3 T_map_base = tag->T_map_tag * cands.front().T_camera_tag.inverse() * cam.T_base_camera.inverse();
      t.T_camera_tag = cands.front().T_camera_tag;
      t.distance_m = cands.front().T_camera_tag.translation().norm();
      t.residual_rms_px = cands.front().reprojection_rms_px;
      t.accepted = true;
      t.reason = "used";
      per_tag.push_back(SeedTagEstimate{toPose2(T_map_base), t.distance_m});
    }
    report.measure_ms = msSince(t0);
    const double t1 = threadCpuMs();
    const int kept = m.seed.addVisual(per_tag);
    report.fuse_ms = msSince(t1);
    report.measured = !per_tag.empty();
    report.applied = kept > 0;
    report.outcome = kept > 0 ? "applied" : "disk_rejected";
    if (kept > 0) {
      m.last_tags_used = kept;
      ++m.status.measurements_applied;
    } else if (!per_tag.empty()) {
      ++m.status.measurements_rejected;
    }
    return report;
  }

  if (options_.mode == FusionMode::kOdometry && m.odom_start_map) {
    report.outcome = "odometry_mode";
    return report;
  }

  // ekf and odometry: the joint measurement.
  std::optional<std::pair<Pose2, Cov3>> prior;
  if (options_.mode == FusionMode::kEkf) {
    // At the image's stamp, not the newest odometry's: an image arrives
    // 40-100 ms late, when a robot turning at 40 deg/s has turned 2-4 deg
    // further, and a tight prior taken then biases the measurement (the
    // equivalent measurement of pose/joint_pose.h) towards the wrong heading;
    // turn after turn the filter's turn-scale state learnt that bias.
    // The covariance is the newest (it changes little over that time).
    const auto s = m.ekf.current();
    const auto at_stamp = m.ekf.poseAt(capture_ns);
    if (s && at_stamp) prior = std::make_pair(*at_stamp, s->P);
  }
  const double t0 = threadCpuMs();
  const JointPoseResult joint = solveJointPose(map_, rig_, observations, prior, options_.measurement);
  report.measure_ms = msSince(t0);
  for (std::size_t i = 0; i < joint.tags.size(); ++i) {
    TagReport& t = report.tags[i];
    const TagUse& u = joint.tags[i];
    t.accepted = u.verdict == TagVerdict::kUsed;
    t.reason = tagVerdictName(u.verdict);
    t.residual_rms_px = u.residual_rms_px;
    t.distance_m = u.distance_m;
    t.T_camera_tag = u.T_camera_tag;
    if (!t.accepted) ++m.status.tags_rejected;
    if (joint.valid && u.verdict != TagVerdict::kNotInMap) m.suspicious.seen(TagId{t.family, t.id}.toString());
    if ((u.verdict == TagVerdict::kOutlierCluster || u.verdict == TagVerdict::kHighResidual) && joint.valid)
      m.suspicious.disagreed(TagId{t.family, t.id}.toString());
  }
  if (!joint.valid) {
    report.outcome = "no_measurement";
    return report;
  }
  report.measured = true;
  report.measurement = joint.T_map_base;
  report.measurement_covariance = joint.covariance;

  if (options_.mode == FusionMode::kOdometry) {
    // Odometry alone; a measurement only gives the start when nobody did.
    if (!m.odom_start_map && joint.tags_used >= 2) {
      m.odom_start_map = joint.T_map_base;
      m.odom_start_odom = m.last_odom;
    }
    report.outcome = "odometry_mode";
    return report;
  }

  const double t1 = threadCpuMs();
  PlanarMeasurement meas{capture_ns, joint.T_map_base, joint.covariance, joint.tags_used};
  meas.unambiguous = joint.tags_used == 1 && !joint.ambiguous;
  const auto prior_state = m.ekf.current();
  // Too late for the delayed output: the estimates at its stamp are out.
  if (delayedOutput() && m.have_out && capture_ns <= m.out_stamp) ++m.status.images_after_output;
  const MeasurementOutcome outcome = m.ekf.addMeasurement(meas);
  report.fuse_ms = msSince(t1);
  report.outcome = measurementOutcomeName(outcome);
  report.applied = outcome == MeasurementOutcome::kApplied || outcome == MeasurementOutcome::kInitialized ||
                   outcome == MeasurementOutcome::kRelocalized;
  if (delayedOutput() &&
      (outcome == MeasurementOutcome::kInitialized || outcome == MeasurementOutcome::kRelocalized)) {
    addOutputReset(&m.output_resets,
                   Impl::OutputReset{capture_ns, false, outcome == MeasurementOutcome::kRelocalized, Cov3::Zero()});
  } else if (outcome == MeasurementOutcome::kInitialized || outcome == MeasurementOutcome::kRelocalized) {
    m.smoother.startFixFromTags(m.ekf.current());  // published once sure enough
  }
  if (outcome == MeasurementOutcome::kRelocalized) {
    ++m.status.relocalizations;
    m.suspicious.clear();  // the rejections before were the filter's fault, not the tags'
  }
  if (report.applied) {
    ++m.status.measurements_applied;
    m.last_tags_used = joint.tags_used;
  } else {
    ++m.status.measurements_rejected;
    for (auto& t : report.tags)
      if (t.accepted) t.accepted = false, t.reason = "gated";
    // A lone tag gated out while the filter is sure of itself: suspicious.
    if (outcome == MeasurementOutcome::kGated && joint.tags_used == 1 && prior_state &&
        std::sqrt(prior_state->P(0, 0) + prior_state->P(1, 1)) < kConfidentSigmaM)
      for (std::size_t i = 0; i < joint.tags.size(); ++i)
        if (joint.tags[i].verdict == TagVerdict::kUsed)
          m.suspicious.disagreed(TagId{report.tags[i].family, report.tags[i].id}.toString());
  }
  return report;
}

std::optional<Estimate> Localizer::estimate() const {
  const Impl& m = *impl_;
  if (!m.last_odom) return std::nullopt;
  Estimate e;
  e.stamp_ns = m.last_odom_stamp;
  e.tags_used = m.last_tags_used;
  Pose2 pose;
  switch (options_.mode) {
    case FusionMode::kEkf:
      if (delayedOutput()) return m.output;
      return m.smoother.estimate(m.last_odom_stamp, *m.last_odom, m.ekf.current(), m.last_tags_used);
    case FusionMode::kSeed: {
      const auto s = m.seed.estimate();
      if (!s) return std::nullopt;
      pose = *s;
      e.covariance = Cov3::Zero();
      break;
    }
    case FusionMode::kOdometry: {
      if (!m.odom_start_map || !m.odom_start_odom) return std::nullopt;
      pose = compose(*m.odom_start_map, between(*m.odom_start_odom, *m.last_odom));
      e.covariance = Cov3::Zero();
      break;
    }
  }
  e.T_map_base = toPose3(pose);
  e.T_map_odom = e.T_map_base * toPose3(*m.last_odom).inverse();
  return e;
}

LocalizerStatus Localizer::status() const {
  LocalizerStatus s = impl_->status;
  switch (options_.mode) {
    case FusionMode::kEkf: s.initialized = impl_->ekf.initialized(); break;
    case FusionMode::kSeed: s.initialized = impl_->seed.initialized(); break;
    case FusionMode::kOdometry: s.initialized = impl_->odom_start_map.has_value(); break;
  }
  s.dropped_too_old = impl_->ekf.droppedTooOld();
  s.suspicious_tags = impl_->suspicious.flagged();
  return s;
}

}  // namespace visualloc
