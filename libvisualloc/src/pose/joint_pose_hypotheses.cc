// Steps 1 and 2 of solveJointPose (joint_pose_steps.h): per tag, the IPPE
// candidates and the robot poses they imply; then the consensus among them.
#include <algorithm>
#include <cmath>
#include <limits>

#include "pose/joint_pose_steps.h"
#include "visualloc/pose/tag_pose.h"

namespace visualloc::joint_pose_detail {

namespace {

// The planar robot pose that puts the tag centre seen in base_link onto its
// mapped place, given the yaw [rad].
Pose2 poseFromCentre(const ObservationData& d, double yaw) {
  const double c = std::cos(yaw), s = std::sin(yaw);
  const Eigen::Vector2d rotated(c * d.centre_base.x() - s * d.centre_base.y(),
                                s * d.centre_base.x() + c * d.centre_base.y());
  return Pose2{d.centre_map.x() - rotated.x(), d.centre_map.y() - rotated.y(), yaw};
}

}  // namespace

double priorDistance2(const Pose2& p, const Prior& prior) {
  if (!prior) return 0.0;
  const Eigen::Vector3d d(p.x - prior->first.x, p.y - prior->first.y, wrapAngle(p.yaw - prior->first.yaw));
  const Cov3 S = prior->second + Cov3(Eigen::Vector3d(1e-4, 1e-4, 1e-4).asDiagonal());
  return d.dot(S.ldlt().solve(d));
}

// Their translations (the tag centre in the camera) are accurate; their
// rotations are not (far away, a few degrees, and the two differ by the
// flip), so hypotheses are built mostly from tag centres.
std::vector<ObservationData> prepareObservations(const TagMap& map, const Rig& rig,
                                                 const std::vector<TagObservation>& observations,
                                                 const JointPoseOptions& o, std::vector<TagUse>& uses) {
  uses.resize(observations.size());
  std::vector<ObservationData> data(observations.size());
  for (std::size_t i = 0; i < observations.size(); ++i) {
    const TagObservation& ob = observations[i];
    TagUse& use = uses[i];
    use.observation_index = static_cast<int>(i);
    ObservationData& d = data[i];
    d.tag = map.find(ob.family, ob.tag_id);
    if (ob.camera_index < 0 || ob.camera_index >= static_cast<int>(rig.cameras.size())) {
      use.verdict = TagVerdict::kNoPose;
      continue;
    }
    d.camera = &rig.cameras[ob.camera_index];
    if (!d.tag) {
      use.verdict = TagVerdict::kNotInMap;
      continue;
    }
    const auto candidates = solveTagPoseCandidates(d.camera->model, ob.corners_px, d.tag->size_m);
    if (candidates.empty()) {
      use.verdict = TagVerdict::kNoPose;
      continue;
    }
    use.T_camera_tag = candidates.front().T_camera_tag;
    use.residual_rms_px = candidates.front().reprojection_rms_px;
    use.distance_m = candidates.front().T_camera_tag.translation().norm();
    if (use.distance_m > o.max_range_m) {
      use.verdict = TagVerdict::kTooFar;
      continue;
    }
    d.centre_base = d.camera->T_base_camera * candidates.front().T_camera_tag.translation();
    d.centre_map = d.tag->T_map_tag.translation();
    d.range = use.distance_m;
    // The floor constrains the height: a tag seen far off its mapped height is
    // a bad decode or a wrong map entry.
    if (std::abs(d.centre_base.z() - d.centre_map.z()) > o.max_height_error_m + 0.05 * d.range) {
      use.verdict = TagVerdict::kImplausible;
      continue;
    }
    for (const auto& c : candidates) {
      // Yaw from the tag's normal: map normal vs normal seen in base_link.
      const Eigen::Vector3d n_map = d.tag->T_map_tag.linear().col(2);
      const Eigen::Vector3d n_base = d.camera->T_base_camera.linear() * c.T_camera_tag.linear().col(2);
      if (std::hypot(n_map.x(), n_map.y()) < 0.3 || std::hypot(n_base.x(), n_base.y()) < 0.3) continue;
      const double yaw = wrapAngle(std::atan2(n_map.y(), n_map.x()) - std::atan2(n_base.y(), n_base.x()));
      d.plausible.push_back(Hypothesis{static_cast<int>(i), poseFromCentre(d, yaw), c.reprojection_rms_px,
                                       c.T_camera_tag});
    }
    if (d.plausible.empty()) use.verdict = TagVerdict::kImplausible;
  }
  return data;
}

Consensus findConsensus(const std::vector<ObservationData>& data, const Prior& prior,
                        const JointPoseOptions& o) {
  Consensus out;
  std::vector<Pose2>& hypotheses = out.hypotheses;
  std::vector<double> hypothesis_slack;  // extra tolerance per metre of separation (single-tag yaw is rough)
  std::vector<int>& usable = out.usable;
  for (std::size_t i = 0; i < data.size(); ++i)
    if (!data[i].plausible.empty()) usable.push_back(static_cast<int>(i));
  for (std::size_t a = 0; a < usable.size(); ++a)
    for (std::size_t b = a + 1; b < usable.size(); ++b) {
      const ObservationData& A = data[usable[a]];
      const ObservationData& B = data[usable[b]];
      const Eigen::Vector2d v_map = (B.centre_map - A.centre_map).head<2>();
      const Eigen::Vector2d v_base = (B.centre_base - A.centre_base).head<2>();
      if (v_map.norm() < 0.5 || v_base.norm() < 0.5) continue;
      const double yaw = wrapAngle(std::atan2(v_map.y(), v_map.x()) - std::atan2(v_base.y(), v_base.x()));
      hypotheses.push_back(poseFromCentre(A, yaw));
      hypothesis_slack.push_back(0.0);
    }
  for (int i : usable)
    for (const Hypothesis& h : data[i].plausible) {
      hypotheses.push_back(h.pose);
      hypothesis_slack.push_back(0.1);
    }
  double best_tiebreak = std::numeric_limits<double>::infinity();
  for (std::size_t h = 0; h < hypotheses.size(); ++h) {
    const Pose3 T = toPose3(hypotheses[h]);
    std::vector<int> members;
    double disagreement = 0.0;
    for (int i : usable) {
      const ObservationData& d = data[i];
      const Eigen::Vector3d predicted = T * d.centre_base;
      const double err = (predicted - d.centre_map).head<2>().norm();
      const double sep = (d.centre_map - hypotheses[h].x * Eigen::Vector3d::UnitX() -
                          hypotheses[h].y * Eigen::Vector3d::UnitY()).head<2>().norm();
      const double tol = o.consensus_tol_m + o.consensus_tol_per_m * d.range + hypothesis_slack[h] * sep;
      if (err <= tol) {
        members.push_back(i);
        disagreement += err / tol;
      }
    }
    const double tiebreak = prior ? priorDistance2(hypotheses[h], prior) : disagreement;
    if (members.size() > out.members.size() ||
        (members.size() == out.members.size() && tiebreak < best_tiebreak)) {
      out.members = members;
      out.best = h;
      best_tiebreak = tiebreak;
    }
  }
  return out;
}

}  // namespace visualloc::joint_pose_detail
