// The ekf mode (localizer/fusion_modes.h): the filter (fusion/ekf_filter.h),
// its published pose (output_smoother.h), the output delay
// (OnlineOptions::output_delay_s) and the suspicious-tag tracker.
#include <cmath>
#include <deque>

#include "localizer/camera_detector.h"
#include "localizer/fusion_modes.h"
#include "localizer/output_smoother.h"
#include "localizer/suspicious_tags.h"
#include "visualloc/fusion/ekf_filter.h"
#include "visualloc/core/tag_id.h"

namespace visualloc {
namespace {

// A lone mapped tag gated out while the filter is confident is suspicious
// (moved?) only if the filter is this sure of itself (1 sigma, m).
constexpr double kConfidentSigmaM = 0.05;

class EkfMode : public ModeFusion {
 public:
  explicit EkfMode(const ModeContext& c) : c_(c), ekf_(c.options->ekf), smoother_(*c.options) {}

  void addOdometry(TimeNs stamp_ns, const Pose3& T_odom_base) override {
    const Pose2 odom = toPose2(T_odom_base);
    last_odom_ = odom;
    last_odom_stamp_ = stamp_ns;
    ekf_.addOdometry(stamp_ns, T_odom_base);
    if (delayed()) {
      held_.emplace_back(stamp_ns, odom);
      releaseOutput(stamp_ns - secondsToNs(c_.options->online.output_delay_s), nullptr);
    } else {
      smoother_.update(stamp_ns, odom, ekf_.current(), ekf_.relocalizations(), operator_poses_);
    }
  }

  void setPose(TimeNs stamp_ns, const Pose2& T_map_base, const Cov3& covariance) override {
    ekf_.setPose(stamp_ns, T_map_base, covariance);
    ++operator_poses_;
    // A rough pose ("about here", 1 m) is a prior, not a fix: published once the tags confirm it.
    if (delayed()) addOutputReset(OutputReset{stamp_ns, true, false, covariance});
    else smoother_.operatorPose(covariance);
  }

  void addObservations(TimeNs capture_ns, int, const std::vector<TagObservation>& observations,
                       ImageReport* report) override {
    // The prior at the image's stamp, not the newest odometry's: an image
    // arrives 40-100 ms late, when a robot turning at 40 deg/s has turned
    // 2-4 deg further, and a tight prior taken then biases the measurement
    // (the equivalent measurement of pose/joint_pose.h) towards the wrong
    // heading; turn after turn the filter's turn-scale state learnt that
    // bias. The covariance is the newest (it changes little over that time).
    std::optional<std::pair<Pose2, Cov3>> prior;
    const auto s = ekf_.current();
    const auto at_stamp = ekf_.poseAt(capture_ns);
    if (s && at_stamp) prior = std::make_pair(*at_stamp, s->P);
    const JointPoseResult joint = measureJointly(c_, observations, prior, report, &suspicious_);
    if (!joint.valid) return;

    const double t1 = threadCpuMs();
    PlanarMeasurement meas{capture_ns, joint.T_map_base, joint.covariance, joint.tags_used};
    meas.unambiguous = joint.tags_used == 1 && !joint.ambiguous;
    const auto prior_state = ekf_.current();
    // Too late for the delayed output: the estimates at its stamp are out.
    if (delayed() && have_out_ && capture_ns <= out_stamp_) ++c_.status->images_after_output;
    const MeasurementOutcome outcome = ekf_.addMeasurement(meas);
    report->fuse_ms = msSince(t1);
    report->outcome = imageOutcomeOf(outcome);
    report->applied = outcome == MeasurementOutcome::kApplied || outcome == MeasurementOutcome::kInitialized ||
                      outcome == MeasurementOutcome::kRelocalized;
    const bool fix = outcome == MeasurementOutcome::kInitialized || outcome == MeasurementOutcome::kRelocalized;
    if (fix && delayed())
      addOutputReset(OutputReset{capture_ns, false, outcome == MeasurementOutcome::kRelocalized, Cov3::Zero()});
    else if (fix)
      smoother_.startFixFromTags(ekf_.current());  // published once sure enough
    if (outcome == MeasurementOutcome::kRelocalized) {
      ++c_.status->relocalizations;
      suspicious_.clear();  // the rejections before were the filter's fault, not the tags'
    }
    if (report->applied) {
      ++c_.status->measurements_applied;
      last_tags_used_ = joint.tags_used;
      return;
    }
    ++c_.status->measurements_rejected;
    for (auto& t : report->tags)
      if (t.accepted) t.accepted = false, t.reason = TagReason::kGated;
    // A lone tag gated out while the filter is sure of itself: suspicious.
    if (outcome == MeasurementOutcome::kGated && joint.tags_used == 1 && prior_state &&
        std::sqrt(prior_state->P(0, 0) + prior_state->P(1, 1)) < kConfidentSigmaM)
      for (std::size_t i = 0; i < joint.tags.size(); ++i)
        if (joint.tags[i].verdict == TagVerdict::kUsed)
          suspicious_.disagreed(TagId{report->tags[i].family, report->tags[i].id}.toString());
  }

  std::optional<Estimate> estimate() const override {
    if (delayed()) return output_;
    if (!last_odom_) return std::nullopt;
    return smoother_.estimate(last_odom_stamp_, *last_odom_, ekf_.current(), last_tags_used_);
  }

  void fillStatus(LocalizerStatus* s) const override {
    s->initialized = ekf_.initialized();
    s->dropped_too_old = ekf_.droppedTooOld();
    s->suspicious_tags = suspicious_.flagged();
  }

  std::optional<GuidedPrior> predict(TimeNs stamp_ns) const override {
    // The filter in doubt (a measurement gated out lately, EkfFilter::inDoubt:
    // the robot may have been carried away, or started elsewhere): the
    // prediction is what is in doubt, so whole frames are searched.
    if (ekf_.inDoubt(stamp_ns)) return std::nullopt;
    const auto s = ekf_.current();
    const auto pose = ekf_.poseAt(stamp_ns);
    if (!s || !pose) return std::nullopt;
    GuidedPrior p;
    p.T_map_base = toPose3(*pose);
    p.sigma_m = std::sqrt(std::max(0.0, s->P(0, 0) + s->P(1, 1)));
    p.sigma_yaw_rad = std::sqrt(std::max(0.0, s->P(2, 2)));
    return p;
  }

  std::vector<Estimate> flushOutput() override {
    std::vector<Estimate> released;
    if (delayed() && !held_.empty()) releaseOutput(held_.back().first, &released);
    return released;
  }

 private:
  // Delayed output: a filter reset (operator pose, initialization,
  // relocalization) reaches the published pose when the published stamp
  // reaches its stamp, as the immediate output takes it at once.
  struct OutputReset {
    TimeNs stamp_ns = 0;
    bool operator_pose = false;      // else a fix from tags
    bool relocalization = false;     // a fix from tags that relocalized
    Cov3 covariance = Cov3::Zero();  // operator pose: its covariance (sure enough to publish at once?)
  };

  bool delayed() const { return c_.options->online.output_delay_s > 0.0; }

  // In stamp order (after those with the same stamp).
  void addOutputReset(const OutputReset& r) {
    auto it = output_resets_.end();
    while (it != output_resets_.begin() && std::prev(it)->stamp_ns > r.stamp_ns) --it;
    output_resets_.insert(it, r);
  }

  // Publishes the held samples stamped <= up_to_ns, in order; their
  // estimates are appended to `released` if given.
  void releaseOutput(TimeNs up_to_ns, std::vector<Estimate>* released) {
    while (!held_.empty() && held_.front().first <= up_to_ns) {
      const auto [t, odom] = held_.front();
      held_.pop_front();
      // The resets the filter state at t includes.
      while (!output_resets_.empty() && output_resets_.front().stamp_ns <= t) {
        const OutputReset& r = output_resets_.front();
        if (r.operator_pose) {
          ++out_operator_poses_;
          smoother_.operatorPose(r.covariance);
        } else {
          if (r.relocalization) ++out_relocalizations_;
          smoother_.startFixFromTags(std::nullopt);  // published once sure enough (OutputSmoother::update)
        }
        output_resets_.pop_front();
      }
      const std::optional<EkfState> s = ekf_.stateAt(t);
      smoother_.update(t, odom, s, out_relocalizations_, out_operator_poses_);
      output_ = smoother_.estimate(t, odom, s, last_tags_used_);
      out_stamp_ = t;
      have_out_ = true;
      if (released && output_) released->push_back(*output_);
    }
  }

  ModeContext c_;
  EkfFilter ekf_;
  OutputSmoother smoother_;
  SuspiciousTags suspicious_;
  std::optional<Pose2> last_odom_;
  TimeNs last_odom_stamp_ = 0;
  int last_tags_used_ = 0;
  long operator_poses_ = 0;
  // Delayed output: the odometry samples not yet published, the resets not
  // yet reached, and the newest published estimate.
  std::deque<std::pair<TimeNs, Pose2>> held_;
  std::deque<OutputReset> output_resets_;
  long out_relocalizations_ = 0, out_operator_poses_ = 0;
  TimeNs out_stamp_ = 0;
  bool have_out_ = false;
  std::optional<Estimate> output_;
};

}  // namespace

std::unique_ptr<ModeFusion> makeEkfMode(const ModeContext& context) { return std::make_unique<EkfMode>(context); }

}  // namespace visualloc
