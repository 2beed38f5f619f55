#include "visualloc/pose/joint_pose.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include <ceres/ceres.h>

#include "planar_reprojection_cost.h"
#include "visualloc/pose/tag_pose.h"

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

// One robot-pose hypothesis implied by one IPPE candidate of one tag.
struct Hypothesis {
  int obs = 0;
  Pose2 pose;
  double rms_px = 0.0;
  Pose3 T_camera_tag;
};

struct ObservationData {
  const MapTag* tag = nullptr;
  const RigCamera* camera = nullptr;
  std::vector<Hypothesis> plausible;  // 0..2, best reprojection first
};

bool agree(const Pose2& a, const Pose2& b, const JointPoseOptions& o) {
  return std::hypot(a.x - b.x, a.y - b.y) <= o.cluster_radius_m &&
         std::abs(wrapAngle(a.yaw - b.yaw)) <= o.cluster_angle_rad;
}

double priorDistance2(const Pose2& p, const std::optional<std::pair<Pose2, Cov3>>& prior) {
  if (!prior) return 0.0;
  const Eigen::Vector3d d(p.x - prior->first.x, p.y - prior->first.y, wrapAngle(p.yaw - prior->first.yaw));
  const Cov3 S = prior->second + Cov3(Eigen::Vector3d(1e-4, 1e-4, 1e-4).asDiagonal());
  return d.dot(S.ldlt().solve(d));
}

struct RefineResult {
  bool ok = false;
  Pose2 pose;
  Cov3 cov = Cov3::Identity();
  double cost_px2 = 0.0;  // sum of squared pixel residuals
  int corners = 0;
  std::vector<double> tag_rms_px;  // per member, same order as `members`
};

// Ceres: minimise the reprojection error of every corner of `members`
// over (x, y, yaw), starting from `start`.
RefineResult refine(const std::vector<ObservationData>& data, const std::vector<TagObservation>& obs,
                    const std::vector<int>& members, const Pose2& start, const JointPoseOptions& o) {
  RefineResult out;
  double x[3] = {start.x, start.y, start.yaw};
  ceres::Problem::Options problem_options;
  ceres::Problem problem(problem_options);
  std::vector<ceres::ResidualBlockId> blocks;
  for (int m : members) {
    const ObservationData& d = data[m];
    const Pose3 T_camera_base = d.camera->T_base_camera.inverse();
    for (int k = 0; k < kTagCorners; ++k) {
      const Eigen::Vector3d p_map = d.tag->T_map_tag * tagCornerInTag(k, d.tag->size_m);
      blocks.push_back(problem.AddResidualBlock(
          PlanarReprojectionCost::Create(&d.camera->model, T_camera_base, p_map, obs[m].corners_px[k],
                                         o.pixel_sigma_px),
          nullptr, x));
    }
  }
  ceres::Solver::Options options;
  options.linear_solver_type = ceres::DENSE_QR;
  options.max_num_iterations = 20;
  options.logging_type = ceres::SILENT;
  options.minimizer_progress_to_stdout = false;
  options.num_threads = 1;
  ceres::Solver::Summary summary;
  ceres::Solve(options, &problem, &summary);
  if (!summary.IsSolutionUsable()) return out;

  // Residuals and Jacobian at the optimum (residuals are already divided by sigma).
  std::vector<double> residuals;
  ceres::CRSMatrix J;
  ceres::Problem::EvaluateOptions eval;
  eval.residual_blocks = blocks;
  double cost = 0.0;
  if (!problem.Evaluate(eval, &cost, &residuals, nullptr, &J)) return out;
  Eigen::Matrix3d JtJ = Eigen::Matrix3d::Zero();
  for (int r = 0; r < J.num_rows; ++r) {
    Eigen::Vector3d row = Eigen::Vector3d::Zero();
    for (int i = J.rows[r]; i < J.rows[r + 1]; ++i) row(J.cols[i]) = J.values[i];
    JtJ += row * row.transpose();
  }
  const double s2 = o.pixel_sigma_px * o.pixel_sigma_px;
  out.corners = static_cast<int>(members.size()) * kTagCorners;
  out.tag_rms_px.resize(members.size());
  double ssr_px2 = 0.0;
  for (std::size_t i = 0; i < members.size(); ++i) {
    double t = 0.0;
    for (int k = 0; k < 2 * kTagCorners; ++k) t += residuals[i * 2 * kTagCorners + k] * residuals[i * 2 * kTagCorners + k];
    t *= s2;
    ssr_px2 += t;
    out.tag_rms_px[i] = std::sqrt(t / kTagCorners);
  }
  Eigen::FullPivLU<Eigen::Matrix3d> lu(JtJ);
  if (!lu.isInvertible()) return out;
  // Noise level: the configured sigma pooled with what the residuals say
  // (nu0 pseudo-observations of the configured value), never below it... and
  // the covariance scaled by the ratio, so that a worse-than-modelled fit is
  // reported as less certain.
  const int dof = 2 * out.corners - 3;
  const double nu0 = 8.0;
  const double s2_est = (ssr_px2 + nu0 * s2) / (std::max(dof, 0) + nu0);
  const double scale = std::max(1.0, s2_est / s2);
  out.cov = lu.inverse() * scale;
  out.cov = 0.5 * (out.cov + out.cov.transpose());
  out.pose = Pose2{x[0], x[1], wrapAngle(x[2])};
  out.cost_px2 = ssr_px2;
  out.ok = std::isfinite(out.pose.x) && std::isfinite(out.pose.y) && std::isfinite(out.pose.yaw) &&
           out.cov.allFinite();
  return out;
}

}  // namespace

JointPoseResult solveJointPose(const TagMap& map, const Rig& rig, const std::vector<TagObservation>& observations,
                               const std::optional<std::pair<Pose2, Cov3>>& prior, const JointPoseOptions& o) {
  JointPoseResult result;
  result.tags.resize(observations.size());
  std::vector<ObservationData> data(observations.size());

  // 1. Per tag: both IPPE candidates and the robot poses they imply.
  for (std::size_t i = 0; i < observations.size(); ++i) {
    const TagObservation& ob = observations[i];
    TagUse& use = result.tags[i];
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
    for (const auto& c : candidates) {
      const Pose3 T_map_base = d.tag->T_map_tag * c.T_camera_tag.inverse() * d.camera->T_base_camera.inverse();
      const double tilt = std::acos(std::clamp(T_map_base.linear()(2, 2), -1.0, 1.0));
      if (std::abs(T_map_base.translation().z()) > o.max_height_error_m || tilt > o.max_tilt_rad) continue;
      d.plausible.push_back(Hypothesis{static_cast<int>(i), toPose2(T_map_base), c.reprojection_rms_px, c.T_camera_tag});
    }
    if (d.plausible.empty()) use.verdict = TagVerdict::kImplausible;
  }

  // 2. Cluster: the hypothesis that the most tags agree with wins.
  struct Cluster {
    std::vector<int> members;        // observation indices
    std::vector<int> choice;         // which hypothesis of each member
    double score_rms = 0.0;
    double prior_d2 = 0.0;
    Pose2 seed;
  };
  std::optional<Cluster> best;
  for (std::size_t i = 0; i < data.size(); ++i) {
    for (const Hypothesis& h : data[i].plausible) {
      Cluster c;
      c.seed = h.pose;
      for (std::size_t j = 0; j < data.size(); ++j) {
        int pick = -1;
        double pick_d = std::numeric_limits<double>::infinity();
        for (std::size_t k = 0; k < data[j].plausible.size(); ++k) {
          const Pose2& q = data[j].plausible[k].pose;
          if (!agree(h.pose, q, o)) continue;
          const double dd = std::hypot(q.x - h.pose.x, q.y - h.pose.y);
          if (dd < pick_d) pick_d = dd, pick = static_cast<int>(k);
        }
        if (pick < 0) continue;
        c.members.push_back(static_cast<int>(j));
        c.choice.push_back(pick);
        c.score_rms += data[j].plausible[pick].rms_px;
      }
      c.score_rms /= std::max<std::size_t>(1, c.members.size());
      c.prior_d2 = priorDistance2(h.pose, prior);
      const bool better =
          !best || c.members.size() > best->members.size() ||
          (c.members.size() == best->members.size() &&
           (prior ? c.prior_d2 < best->prior_d2 : c.score_rms < best->score_rms));
      if (better) best = c;
    }
  }
  if (!best) return result;
  for (std::size_t j = 0; j < data.size(); ++j) {
    if (data[j].plausible.empty()) continue;
    if (std::find(best->members.begin(), best->members.end(), static_cast<int>(j)) == best->members.end())
      result.tags[j].verdict = TagVerdict::kOutlierCluster;
  }

  // 3. Joint refinement; drop the worst tag while one disagrees with the rest.
  std::vector<int> members = best->members;
  RefineResult fit;
  for (;;) {
    fit = refine(data, observations, members, best->seed, o);
    if (!fit.ok) return result;
    const auto worst = std::max_element(fit.tag_rms_px.begin(), fit.tag_rms_px.end());
    const double limit = std::max(o.max_tag_rms_px, 4.0 * o.pixel_sigma_px);
    if (*worst <= limit) break;
    const int idx = static_cast<int>(worst - fit.tag_rms_px.begin());
    result.tags[members[idx]].verdict = TagVerdict::kHighResidual;
    result.tags[members[idx]].residual_rms_px = *worst;
    if (members.size() == 1) return result;
    members.erase(members.begin() + idx);
  }

  // 4. A lone tag: refine from its other candidate too; if both fit about as
  //    well and land apart, the prior chooses and the covariance covers both.
  if (members.size() == 1 && data[members[0]].plausible.size() == 2) {
    const ObservationData& d = data[members[0]];
    const int used = best->choice[0];
    const RefineResult alt = refine(data, observations, members, d.plausible[1 - used].pose, o);
    if (alt.ok) {
      const bool distinct = std::hypot(alt.pose.x - fit.pose.x, alt.pose.y - fit.pose.y) > 0.01 ||
                            std::abs(wrapAngle(alt.pose.yaw - fit.pose.yaw)) > 0.002;
      const double ratio = (alt.cost_px2 + 1e-9) / (fit.cost_px2 + 1e-9);
      if (distinct && ratio < o.ambiguity_ratio && ratio > 1.0 / o.ambiguity_ratio) {
        result.ambiguous = true;
        RefineResult chosen = fit, other = alt;
        if (prior ? priorDistance2(alt.pose, prior) < priorDistance2(fit.pose, prior) : ratio < 1.0)
          std::swap(chosen, other);
        const Eigen::Vector3d diff(other.pose.x - chosen.pose.x, other.pose.y - chosen.pose.y,
                                   wrapAngle(other.pose.yaw - chosen.pose.yaw));
        chosen.cov += diff * diff.transpose();
        fit = chosen;
      } else if (alt.cost_px2 < fit.cost_px2 && distinct) {
        fit = alt;
      }
    }
  }

  result.valid = true;
  result.T_map_base = fit.pose;
  result.covariance = fit.cov;
  result.tags_used = static_cast<int>(members.size());
  result.rms_px = std::sqrt(fit.cost_px2 / std::max(1, fit.corners) / 2.0 * 2.0);
  for (std::size_t i = 0; i < members.size(); ++i) {
    TagUse& use = result.tags[members[i]];
    use.verdict = TagVerdict::kUsed;
    use.residual_rms_px = fit.tag_rms_px.size() == members.size() ? fit.tag_rms_px[i] : use.residual_rms_px;
    // The tag pose in the camera implied by the solution, for display.
    const ObservationData& d = data[members[i]];
    use.T_camera_tag = d.camera->T_base_camera.inverse() * toPose3(fit.pose).inverse() * d.tag->T_map_tag;
  }
  return result;
}

}  // namespace visualloc
