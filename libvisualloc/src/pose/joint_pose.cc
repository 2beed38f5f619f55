// solveJointPose (visualloc/pose/joint_pose.h) as its named steps
// (pose/joint_pose_steps.h): candidates and consensus
// (joint_pose_hypotheses.cc), the Ceres fits (joint_pose_refine.cc), and here
// the tracking fast path, the joint solve with outlier rejection, the lone
// tag's ambiguity and the relinearization at the prior.
#include "visualloc/pose/joint_pose.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "pose/joint_pose_steps.h"

namespace visualloc {

const char* tagVerdictName(TagVerdict v) {
  switch (v) {
    case TagVerdict::kUsed: return "used";
    case TagVerdict::kNotInMap: return "not_in_map";
    case TagVerdict::kNoPose: return "no_pose";
    case TagVerdict::kImplausible: return "implausible";
    case TagVerdict::kOutlierCluster: return "outlier";
    case TagVerdict::kHighResidual: return "high_residual";
    case TagVerdict::kTooFar: return "too_far";
  }
  return "unknown";
}

namespace {

using namespace joint_pose_detail;

// A tag whose residual RMS exceeds this is rejected [px].
double tagRmsLimit(const JointPoseOptions& o) { return std::max(o.max_tag_rms_px, 4.0 * o.pixel_sigma_px); }

// Marks the `members` used, with their residuals from `fit` (when it has one
// per member), and their T_camera_tag implied by the robot pose
// `display_pose` (T_map_base), for display.
void markUsed(const std::vector<ObservationData>& data, const std::vector<int>& members,
              const RefineResult& fit, const Pose2& display_pose, JointPoseResult& result) {
  for (std::size_t i = 0; i < members.size(); ++i) {
    TagUse& use = result.tags[members[i]];
    use.verdict = TagVerdict::kUsed;
    use.residual_rms_px = fit.tag_rms_px.size() == members.size() ? fit.tag_rms_px[i] : use.residual_rms_px;
    const ObservationData& d = data[members[i]];
    use.T_camera_tag = d.camera->T_base_camera.inverse() * toPose3(display_pose).inverse() * d.tag->T_map_tag;
  }
}

// The fast path, while tracking: one solve with the prior (see
// relinearizeAtPrior) over the consensus' tags. Returns true and fills
// `result` when that fit explains every tag within the noise (chi^2 of the
// reprojection residuals <= 2 n + 10, every tag's RMS within tagRmsLimit);
// false (result untouched) otherwise, and the general path runs, which also
// shows the filter how far off its prior is.
bool trackingFastPath(const std::vector<ObservationData>& data, const std::vector<TagObservation>& observations,
                      const std::vector<int>& members, const std::pair<Pose2, Cov3>& prior,
                      const JointPoseOptions& o, JointPoseResult& result) {
  const RefineResult map_fit = refine(data, observations, members, prior.first, o, &prior);
  const double s2 = o.pixel_sigma_px * o.pixel_sigma_px;
  const int n_res = 2 * kTagCorners * static_cast<int>(members.size());
  bool good = map_fit.ok && map_fit.cost_px2 / s2 <= 2.0 * n_res + 10.0;
  for (double r : map_fit.tag_rms_px) good = good && r <= tagRmsLimit(o);
  if (!good) return false;
  const RefineResult eq = equivalentMeasurement(map_fit, prior);
  result.valid = true;
  result.T_map_base = eq.pose;
  result.covariance = eq.cov;
  result.tags_used = static_cast<int>(members.size());
  result.rms_px = std::sqrt(map_fit.cost_px2 / std::max(1, map_fit.corners));
  // A lone tag whose two candidates fit alike: the prior chose.
  if (members.size() == 1 && data[members[0]].plausible.size() == 2) {
    const auto& c = data[members[0]].plausible;
    result.ambiguous = std::max(c[0].rms_px, c[1].rms_px) < 2.0 * std::min(c[0].rms_px, c[1].rms_px) + 0.1;
  }
  markUsed(data, members, map_fit, map_fit.pose, result);
  return true;
}

// The joint solve from `start` over `members`; while the worst tag's RMS
// exceeds tagRmsLimit, that tag is marked kHighResidual (with its RMS),
// dropped, and the rest re-solved. Returns false when a solve fails or the
// last tag is dropped (no measurement); else `fit` is the final solve and
// `members` the tags in it.
bool refineDroppingOutliers(const std::vector<ObservationData>& data,
                            const std::vector<TagObservation>& observations, const Pose2& start,
                            const JointPoseOptions& o, std::vector<int>& members, RefineResult& fit,
                            JointPoseResult& result) {
  for (;;) {
    fit = refine(data, observations, members, start, o);
    if (!fit.ok) return false;
    const auto worst = std::max_element(fit.tag_rms_px.begin(), fit.tag_rms_px.end());
    if (*worst <= tagRmsLimit(o)) return true;
    const int idx = static_cast<int>(worst - fit.tag_rms_px.begin());
    result.tags[members[idx]].verdict = TagVerdict::kHighResidual;
    result.tags[members[idx]].residual_rms_px = *worst;
    if (members.size() == 1) return false;
    members.erase(members.begin() + idx);
  }
}

// A lone tag constrains yaw and the position across the line of sight only
// weakly, and its two candidates may both fit. Refines from each candidate
// and from the prior too; every fit within ambiguity_chi2 of the best is
// acceptable; the prior chooses among them (else the best fit), and if the
// acceptable fits land apart (1 cm, 0.002 rad) the measurement is ambiguous
// (`ambiguous` set) and the chosen fit's covariance is widened to cover them.
// `fit` is the joint solve of the tag `member`; returns the chosen fit.
RefineResult resolveLoneTag(const std::vector<ObservationData>& data,
                            const std::vector<TagObservation>& observations, int member,
                            const RefineResult& fit, const Prior& prior, const JointPoseOptions& o,
                            bool& ambiguous) {
  const std::vector<int> members{member};
  const ObservationData& d = data[member];
  std::vector<RefineResult> fits{fit};
  for (const Hypothesis& h : d.plausible) {
    const RefineResult r = refine(data, observations, members, h.pose, o);
    if (r.ok) fits.push_back(r);
  }
  if (prior) {
    const RefineResult r = refine(data, observations, members, prior->first, o);
    if (r.ok) fits.push_back(r);
  }
  const double s2 = o.pixel_sigma_px * o.pixel_sigma_px;
  double best_cost = std::numeric_limits<double>::infinity();
  for (const auto& f : fits) best_cost = std::min(best_cost, f.cost_px2);
  std::vector<const RefineResult*> acceptable;
  for (const auto& f : fits)
    if ((f.cost_px2 - best_cost) / s2 <= o.ambiguity_chi2) acceptable.push_back(&f);
  const RefineResult* chosen = acceptable.front();
  for (const RefineResult* f : acceptable) {
    const bool better = prior ? priorDistance2(f->pose, prior) < priorDistance2(chosen->pose, prior)
                              : f->cost_px2 < chosen->cost_px2;
    if (better) chosen = f;
  }
  RefineResult widened = *chosen;
  for (const RefineResult* f : acceptable) {
    const Eigen::Vector3d diff(f->pose.x - chosen->pose.x, f->pose.y - chosen->pose.y,
                               wrapAngle(f->pose.yaw - chosen->pose.yaw));
    if (diff.head<2>().norm() < 0.01 && std::abs(diff.z()) < 0.002) continue;
    ambiguous = true;
    // Cover the alternative unless the covariance already does (Mahalanobis < 1).
    if (diff.dot(widened.cov.ldlt().solve(diff)) > 1.0) widened.cov += diff * diff.transpose();
  }
  return widened;
}

// With a prior: relinearizes where the prior and the tags agree (the MAP
// point) and replaces `fit` by the equivalent measurement there, z = x_map +
// Lm^-1 Lp (x_map - x_prior), R = Lm^-1 (Lm, Lp: information of the tags and
// of the prior) -- an iterated-EKF update, so that a weakly constrained view
// (a lone far tag) is not linearized at a point far from the truth; then
// `display_pose` becomes the MAP point. Leaves both alone when the MAP fit
// fails or costs more than ambiguity_chi2 + 3 over `fit` (the prior
// disagrees with the tags: the filter must see that, to gate it or
// relocalize).
void relinearizeAtPrior(const std::vector<ObservationData>& data, const std::vector<TagObservation>& observations,
                        const std::vector<int>& members, const std::pair<Pose2, Cov3>& prior,
                        const JointPoseOptions& o, RefineResult& fit, Pose2& display_pose) {
  const RefineResult map_fit = refine(data, observations, members, prior.first, o, &prior);
  const double s2 = o.pixel_sigma_px * o.pixel_sigma_px;
  if (map_fit.ok && (map_fit.cost_px2 - fit.cost_px2) / s2 <= o.ambiguity_chi2 + 3.0) {
    display_pose = map_fit.pose;
    fit = equivalentMeasurement(map_fit, prior);
  }
}

}  // namespace

JointPoseResult solveJointPose(const TagMap& map, const Rig& rig, const std::vector<TagObservation>& observations,
                               const std::optional<std::pair<Pose2, Cov3>>& prior, const JointPoseOptions& o) {
  JointPoseResult result;
  // 1. Per tag: both IPPE candidates, plausibility, their hypotheses.
  const std::vector<ObservationData> data = prepareObservations(map, rig, observations, o, result.tags);

  // 2. Consensus: the hypothesis most tags agree with; the others are outliers.
  const Consensus consensus = findConsensus(data, prior, o);
  if (consensus.hypotheses.empty()) return result;
  for (int i : consensus.usable)
    if (std::find(consensus.members.begin(), consensus.members.end(), i) == consensus.members.end())
      result.tags[i].verdict = TagVerdict::kOutlierCluster;
  const bool usable_prior = prior && !prior->second.hasNaN();
  if (usable_prior && !consensus.members.empty() &&
      trackingFastPath(data, observations, consensus.members, *prior, o, result))
    return result;

  // 3. Joint refinement; drop the worst tag while one disagrees with the rest.
  std::vector<int> members = consensus.members;
  RefineResult fit;
  if (!refineDroppingOutliers(data, observations, consensus.hypotheses[consensus.best], o, members, fit, result))
    return result;

  // 4. A lone tag: its flip.
  if (members.size() == 1) fit = resolveLoneTag(data, observations, members[0], fit, prior, o, result.ambiguous);

  // 5. With a prior: the equivalent measurement at the MAP point.
  Pose2 display_pose = fit.pose;  // the pose the tags are drawn from
  if (usable_prior) relinearizeAtPrior(data, observations, members, *prior, o, fit, display_pose);

  result.valid = true;
  result.T_map_base = fit.pose;
  result.covariance = fit.cov;
  result.tags_used = static_cast<int>(members.size());
  result.rms_px = std::sqrt(fit.cost_px2 / std::max(1, fit.corners));
  markUsed(data, members, fit, display_pose, result);
  return result;
}

}  // namespace visualloc
