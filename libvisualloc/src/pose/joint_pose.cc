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
  Eigen::Vector3d centre_base = Eigen::Vector3d::Zero();  // tag centre seen in base_link
  Eigen::Vector3d centre_map = Eigen::Vector3d::Zero();   // tag centre in the map
  double range = 0.0;                                     // camera to tag, m
};

// The planar robot pose that puts the tag centre seen in base_link onto its
// mapped place, given the yaw.
Pose2 poseFromCentre(const ObservationData& d, double yaw) {
  const double c = std::cos(yaw), s = std::sin(yaw);
  const Eigen::Vector2d rotated(c * d.centre_base.x() - s * d.centre_base.y(),
                                s * d.centre_base.x() + c * d.centre_base.y());
  return Pose2{d.centre_map.x() - rotated.x(), d.centre_map.y() - rotated.y(), yaw};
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
  Eigen::Matrix3d information = Eigen::Matrix3d::Zero();  // J^T J of the reprojection residuals (scaled)
  int corners = 0;
  std::vector<double> tag_rms_px;  // per member, same order as `members`
};

// Ceres: minimise the reprojection error of every corner of `members`
// over (x, y, yaw), starting from `start`.
// With `prior`, the prior is a residual too (the MAP estimate); the
// covariance returned is still that of the reprojection residuals alone,
// evaluated at the optimum.
RefineResult refine(const std::vector<ObservationData>& data, const std::vector<TagObservation>& obs,
                    const std::vector<int>& members, const Pose2& start, const JointPoseOptions& o,
                    const std::pair<Pose2, Cov3>* prior = nullptr) {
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
  if (prior) {
    const Eigen::Matrix3d info = prior->second.inverse();
    const Eigen::Matrix3d L = Eigen::LLT<Eigen::Matrix3d>(info).matrixU();
    problem.AddResidualBlock(PlanarPriorCost::Create(prior->first, L), nullptr, x);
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
  out.information = JtJ;
  Eigen::FullPivLU<Eigen::Matrix3d> lu(JtJ);
  if (!lu.isInvertible() && !prior) return out;
  // Noise level: the configured sigma pooled with what the residuals say
  // (nu0 pseudo-observations of the configured value), so that a fit worse
  // than modelled is reported as less certain and a better one as more.
  const int dof = 2 * out.corners - 3;
  const double nu0 = 8.0;
  const double s2_est = (ssr_px2 + nu0 * s2) / (std::max(dof, 0) + nu0);
  const double scale = s2_est / s2;
  out.information /= scale;
  if (lu.isInvertible()) {
    out.cov = lu.inverse() * scale;
    out.cov = 0.5 * (out.cov + out.cov.transpose());
  }
  out.pose = Pose2{x[0], x[1], wrapAngle(x[2])};
  out.cost_px2 = ssr_px2;
  out.ok = std::isfinite(out.pose.x) && std::isfinite(out.pose.y) && std::isfinite(out.pose.yaw) &&
           out.cov.allFinite();
  return out;
}

// The measurement equivalent to a MAP fit with the prior (see step 5 below):
// z = x_map + Lm^-1 Lp (x_map - x_prior), R = Lm^-1.
RefineResult equivalentMeasurement(const RefineResult& map_fit, const std::pair<Pose2, Cov3>& prior) {
  RefineResult out = map_fit;
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(0.5 * (map_fit.information + map_fit.information.transpose()));
  Eigen::Vector3d d = eig.eigenvalues();
  for (int i = 0; i < 3; ++i) d(i) = std::max(d(i), 1e-6);  // unobserved directions: variance <= 1e6
  const Eigen::Matrix3d R = eig.eigenvectors() * d.cwiseInverse().asDiagonal() * eig.eigenvectors().transpose();
  const Eigen::Vector3d dx(map_fit.pose.x - prior.first.x, map_fit.pose.y - prior.first.y,
                           wrapAngle(map_fit.pose.yaw - prior.first.yaw));
  const Eigen::Vector3d z =
      Eigen::Vector3d(map_fit.pose.x, map_fit.pose.y, map_fit.pose.yaw) + R * prior.second.ldlt().solve(dx);
  out.pose = Pose2{z.x(), z.y(), wrapAngle(z.z())};
  out.cov = 0.5 * (R + R.transpose());
  return out;
}

}  // namespace

JointPoseResult solveJointPose(const TagMap& map, const Rig& rig, const std::vector<TagObservation>& observations,
                               const std::optional<std::pair<Pose2, Cov3>>& prior, const JointPoseOptions& o) {
  JointPoseResult result;
  result.tags.resize(observations.size());
  std::vector<ObservationData> data(observations.size());

  // 1. Per tag: both IPPE candidates. Their translations (the tag centre in
  //    the camera) are accurate; their rotations are not (far away, a few
  //    degrees, and the two differ by the flip), so hypotheses are built
  //    mostly from tag centres.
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

  // 2. Consensus. Hypotheses: from every pair of tags far enough apart (yaw
  //    from the line between their centres), and from each tag's candidates.
  //    A tag agrees with a hypothesis when its mapped centre lands within a
  //    tolerance that grows with range. Most agreeing tags wins; ties: the
  //    prior, else the smaller disagreement.
  std::vector<Pose2> hypotheses;
  std::vector<double> hypothesis_slack;  // extra tolerance per metre of separation (single-tag yaw is rough)
  std::vector<int> usable;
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
  if (hypotheses.empty()) return result;
  std::vector<int> best_members;
  std::size_t best_h = 0;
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
    if (members.size() > best_members.size() ||
        (members.size() == best_members.size() && tiebreak < best_tiebreak)) {
      best_members = members;
      best_h = h;
      best_tiebreak = tiebreak;
    }
  }
  for (int i : usable)
    if (std::find(best_members.begin(), best_members.end(), i) == best_members.end())
      result.tags[i].verdict = TagVerdict::kOutlierCluster;
  // Fast path, while tracking: one solve with the prior (step 5 below)
  // when it explains every agreeing tag within the noise; otherwise the
  // general path, which also shows the filter how far off its prior is.
  if (prior && !prior->second.hasNaN() && !best_members.empty()) {
    const RefineResult map_fit = refine(data, observations, best_members, prior->first, o, &*prior);
    const double s2 = o.pixel_sigma_px * o.pixel_sigma_px;
    const double limit = std::max(o.max_tag_rms_px, 4.0 * o.pixel_sigma_px);
    const int n_res = 2 * kTagCorners * static_cast<int>(best_members.size());
    bool good = map_fit.ok && map_fit.cost_px2 / s2 <= 2.0 * n_res + 10.0;
    for (double r : map_fit.tag_rms_px) good = good && r <= limit;
    if (good) {
      const RefineResult eq = equivalentMeasurement(map_fit, *prior);
      result.valid = true;
      result.T_map_base = eq.pose;
      result.covariance = eq.cov;
      result.tags_used = static_cast<int>(best_members.size());
      result.rms_px = std::sqrt(map_fit.cost_px2 / std::max(1, map_fit.corners));
      // A lone tag whose two candidates fit alike: the prior chose.
      if (best_members.size() == 1 && data[best_members[0]].plausible.size() == 2) {
        const auto& c = data[best_members[0]].plausible;
        result.ambiguous = std::max(c[0].rms_px, c[1].rms_px) < 2.0 * std::min(c[0].rms_px, c[1].rms_px) + 0.1;
      }
      for (std::size_t i = 0; i < best_members.size(); ++i) {
        TagUse& use = result.tags[best_members[i]];
        const ObservationData& d = data[best_members[i]];
        use.verdict = TagVerdict::kUsed;
        use.residual_rms_px = map_fit.tag_rms_px[i];
        use.T_camera_tag = d.camera->T_base_camera.inverse() * toPose3(map_fit.pose).inverse() * d.tag->T_map_tag;
      }
      return result;
    }
  }

  // 3. Joint refinement; drop the worst tag while one disagrees with the rest.
  std::vector<int> members = best_members;
  RefineResult fit;
  for (;;) {
    fit = refine(data, observations, members, hypotheses[best_h], o);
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

  // 4. A lone tag constrains yaw and the position across the line of sight
  //    only weakly, and its two candidates may both fit. Refine from the other
  //    candidate and from the prior too; every fit within ambiguity_chi2 of
  //    the best is acceptable; the prior chooses among them (else the best
  //    fit), and if the acceptable fits land apart the measurement is
  //    ambiguous and its covariance is widened to cover them.
  if (members.size() == 1) {
    const ObservationData& d = data[members[0]];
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
      result.ambiguous = true;
      // Cover the alternative unless the covariance already does (Mahalanobis < 1).
      if (diff.dot(widened.cov.ldlt().solve(diff)) > 1.0) widened.cov += diff * diff.transpose();
    }
    fit = widened;
  }

  Pose2 display_pose = fit.pose;  // the pose the tags are drawn from
  // 5. With a prior: relinearize where the prior and the tags agree (the MAP
  //    point) and report the equivalent measurement there, z = x_map +
  //    Lm^-1 Lp (x_map - x_prior), R = Lm^-1 (Lm, Lp: information of the
  //    tags and of the prior) -- an iterated-EKF update, so that a weakly
  //    constrained view (a lone far tag) is not linearized at a point far
  //    from the truth. Skipped when the prior disagrees with the tags (the
  //    filter must see that disagreement, to gate it or relocalize).
  if (prior && !prior->second.hasNaN()) {
    const RefineResult map_fit = refine(data, observations, members, prior->first, o, &*prior);
    const double s2 = o.pixel_sigma_px * o.pixel_sigma_px;
    if (map_fit.ok && (map_fit.cost_px2 - fit.cost_px2) / s2 <= o.ambiguity_chi2 + 3.0) {
      display_pose = map_fit.pose;
      fit = equivalentMeasurement(map_fit, *prior);
    }
  }

  result.valid = true;
  result.T_map_base = fit.pose;
  result.covariance = fit.cov;
  result.tags_used = static_cast<int>(members.size());
  result.rms_px = std::sqrt(fit.cost_px2 / std::max(1, fit.corners));
  for (std::size_t i = 0; i < members.size(); ++i) {
    TagUse& use = result.tags[members[i]];
    use.verdict = TagVerdict::kUsed;
    use.residual_rms_px = fit.tag_rms_px.size() == members.size() ? fit.tag_rms_px[i] : use.residual_rms_px;
    // The tag pose in the camera implied by the solution, for display.
    const ObservationData& d = data[members[i]];
    use.T_camera_tag = d.camera->T_base_camera.inverse() * toPose3(display_pose).inverse() * d.tag->T_map_tag;
  }
  return result;
}

}  // namespace visualloc
