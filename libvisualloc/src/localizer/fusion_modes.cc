#include "localizer/fusion_modes.h"

#include "localizer/camera_detector.h"
#include "localizer/suspicious_tags.h"
#include "visualloc/fusion/seed_fusion.h"
#include "visualloc/pose/tag_pose.h"
#include "visualloc/core/tag_id.h"

namespace visualloc {

double msSince(double t0_ms) { return threadCpuMs() - t0_ms; }

JointPoseResult measureJointly(const ModeContext& c, const std::vector<TagObservation>& observations,
                               const std::optional<std::pair<Pose2, Cov3>>& prior, ImageReport* report,
                               SuspiciousTags* suspicious) {
  const double t0 = threadCpuMs();
  const JointPoseResult joint = solveJointPose(*c.map, *c.rig, observations, prior, c.options->measurement);
  report->measure_ms = msSince(t0);
  for (std::size_t i = 0; i < joint.tags.size(); ++i) {
    TagReport& t = report->tags[i];
    const TagUse& u = joint.tags[i];
    t.accepted = u.verdict == TagVerdict::kUsed;
    t.reason = tagReasonOf(u.verdict);
    t.residual_rms_px = u.residual_rms_px;
    t.distance_m = u.distance_m;
    t.T_camera_tag = u.T_camera_tag;
    if (!t.accepted) ++c.status->tags_rejected;
    if (joint.valid && u.verdict != TagVerdict::kNotInMap) suspicious->seen(TagId{t.family, t.id}.toString());
    if ((u.verdict == TagVerdict::kOutlierCluster || u.verdict == TagVerdict::kHighResidual) && joint.valid)
      suspicious->disagreed(TagId{t.family, t.id}.toString());
  }
  if (!joint.valid) {
    report->outcome = ImageOutcome::kNoMeasurement;
    return joint;
  }
  report->measured = true;
  report->measurement = joint.T_map_base;
  report->measurement_covariance = joint.covariance;
  return joint;
}

namespace {

// seed: the 2015 thesis, one robot pose per tag (best IPPE solution),
// weighted by distance (fusion/seed_fusion.h). No covariance (zero).
class SeedMode : public ModeFusion {
 public:
  explicit SeedMode(const ModeContext& c) : c_(c), seed_(c.options->seed) {}

  void addOdometry(TimeNs stamp_ns, const Pose3& T_odom_base) override {
    seed_.addOdometry(stamp_ns, T_odom_base);
    last_odom_ = toPose2(T_odom_base);
    last_odom_stamp_ = stamp_ns;
  }
  void setPose(TimeNs, const Pose2& T_map_base, const Cov3&) override { seed_.setPose(T_map_base); }

  void addObservations(TimeNs, int camera_index, const std::vector<TagObservation>& observations,
                       ImageReport* report) override {
    const double t0 = threadCpuMs();
    std::vector<SeedTagEstimate> per_tag;
    const RigCamera& cam = c_.rig->cameras[camera_index];
    for (std::size_t i = 0; i < observations.size(); ++i) {
      const MapTag* tag = c_.map->find(observations[i].family, observations[i].tag_id);
      TagReport& t = report->tags[i];
      if (!tag) {
        t.reason = TagReason::kNotInMap;
        continue;
      }
      const auto cands = solveTagPoseCandidates(cam.model, observations[i].corners_px, tag->size_m);
      if (cands.empty()) {
        t.reason = TagReason::kNoPose;
        continue;
      }
      const Pose3 T_map_base = tag->T_map_tag * cands.front().T_camera_tag.inverse() * cam.T_base_camera.inverse();
      t.T_camera_tag = cands.front().T_camera_tag;
      t.distance_m = cands.front().T_camera_tag.translation().norm();
      t.residual_rms_px = cands.front().reprojection_rms_px;
      t.accepted = true;
      t.reason = TagReason::kUsed;
      per_tag.push_back(SeedTagEstimate{toPose2(T_map_base), t.distance_m});
    }
    report->measure_ms = msSince(t0);
    const double t1 = threadCpuMs();
    const int kept = seed_.addVisual(per_tag);
    report->fuse_ms = msSince(t1);
    report->measured = !per_tag.empty();
    report->applied = kept > 0;
    report->outcome = kept > 0 ? ImageOutcome::kApplied : ImageOutcome::kDiskRejected;
    if (kept > 0) {
      last_tags_used_ = kept;
      ++c_.status->measurements_applied;
    } else if (!per_tag.empty()) {
      ++c_.status->measurements_rejected;
    }
  }

  std::optional<Estimate> estimate() const override {
    const auto s = seed_.estimate();
    if (!s || !last_odom_) return std::nullopt;
    Estimate e;
    e.stamp_ns = last_odom_stamp_;
    e.tags_used = last_tags_used_;
    e.covariance = Cov3::Zero();
    e.T_map_base = toPose3(*s);
    e.T_map_odom = e.T_map_base * toPose3(*last_odom_).inverse();
    return e;
  }
  void fillStatus(LocalizerStatus* s) const override { s->initialized = seed_.initialized(); }

 private:
  ModeContext c_;
  SeedFusion seed_;
  std::optional<Pose2> last_odom_;
  TimeNs last_odom_stamp_ = 0;
  int last_tags_used_ = 0;
};

// odometry: dead reckoning from a start, the operator's pose or else the
// first joint measurement of >= 2 tags. No covariance (zero).
class OdometryMode : public ModeFusion {
 public:
  explicit OdometryMode(const ModeContext& c) : c_(c) {}

  void addOdometry(TimeNs stamp_ns, const Pose3& T_odom_base) override {
    last_odom_ = toPose2(T_odom_base);
    last_odom_stamp_ = stamp_ns;
    if (start_map_ && !start_odom_) start_odom_ = last_odom_;
  }
  void setPose(TimeNs, const Pose2& T_map_base, const Cov3&) override {
    start_map_ = T_map_base;
    start_odom_ = last_odom_;  // nullopt: taken from the next odometry sample
  }

  void addObservations(TimeNs, int, const std::vector<TagObservation>& observations, ImageReport* report) override {
    if (start_map_) {
      report->outcome = ImageOutcome::kOdometryMode;
      return;
    }
    const JointPoseResult joint = measureJointly(c_, observations, std::nullopt, report, &suspicious_);
    if (!joint.valid) return;
    // Odometry alone; a measurement only gives the start when nobody did.
    if (joint.tags_used >= 2) {
      start_map_ = joint.T_map_base;
      start_odom_ = last_odom_;
    }
    report->outcome = ImageOutcome::kOdometryMode;
  }

  std::optional<Estimate> estimate() const override {
    if (!start_map_ || !start_odom_ || !last_odom_) return std::nullopt;
    Estimate e;
    e.stamp_ns = last_odom_stamp_;
    e.tags_used = 0;
    e.covariance = Cov3::Zero();
    e.T_map_base = toPose3(compose(*start_map_, between(*start_odom_, *last_odom_)));
    e.T_map_odom = e.T_map_base * toPose3(*last_odom_).inverse();
    return e;
  }
  void fillStatus(LocalizerStatus* s) const override {
    s->initialized = start_map_.has_value();
    s->suspicious_tags = suspicious_.flagged();
  }

 private:
  ModeContext c_;
  std::optional<Pose2> start_map_, start_odom_;  // the start pose and the odometry there
  std::optional<Pose2> last_odom_;
  TimeNs last_odom_stamp_ = 0;
  SuspiciousTags suspicious_;
};

}  // namespace

std::unique_ptr<ModeFusion> makeModeFusion(const ModeContext& context) {
  switch (context.options->mode) {
    case FusionMode::kEkf: return makeEkfMode(context);
    case FusionMode::kSeed: return std::make_unique<SeedMode>(context);
    case FusionMode::kOdometry: return std::make_unique<OdometryMode>(context);
  }
  return makeEkfMode(context);
}

}  // namespace visualloc
