#include "survey/survey_problem.h"

#include <algorithm>
#include <cstdio>

#include "calibration/calibration_covariance.h"
#include "calibration/calibration_problem.h"
#include "calibration/cost_functions.h"
#include "core/ceres_compat.h"
#include "survey/survey_costs.h"
#include "survey/survey_covariance.h"
#include "visualloc/core/error.h"

namespace visualloc::survey {

std::unique_ptr<SurveyProblem> solveSurveyStage(const Rig& rig, const TagMap& map, const SurveyOptions& options,
                                                const std::vector<calib::Observation>& observations,
                                                const std::vector<int>& active, const StageConfig& stage,
                                                calib::State* state, StageReport* report) {
  const CalibrationOptions& o = options.solver;
  auto out = std::make_unique<SurveyProblem>();
  out->problem_ = std::make_unique<ceres::Problem>();
  ceres::Problem& p = *out->problem_;
  std::vector<bool> frame_in(state->frames.size(), false), tag_in(state->tags.size(), false);
  ceres::LossFunction* loss = calib::makeSightingLoss(o.loss, stage.loss_scale_px, stage.pixel_sigma_px);  // owned by p
  const bool keyed = stage.key_of && !stage.key_of->empty();
  for (int oi : active) {
    const calib::Observation& ob = observations[oi];
    const int key = keyed ? (*stage.key_of)[ob.frame] : ob.frame;
    double* frame = state->frames[key].pose.x;
    calib::QuatPose& tag = state->tags[ob.tag];
    frame_in[key] = tag_in[ob.tag] = true;
    // The camera seen from the key's base: offset * T_base_camera (held).
    const Pose3 T_key_camera =
        keyed ? Pose3((*stage.key_offset)[ob.frame] * rig.cameras[ob.camera].T_base_camera) : rig.cameras[ob.camera].T_base_camera;
    p.AddResidualBlock(SurveyTagCost::Create(&rig.cameras[ob.camera].model, T_key_camera, map.tags()[ob.tag].size_m,
                                             ob.corners_px),
                       loss, frame, tag.q, tag.t);
  }
  bool has_odometry = false;
  for (const calib::OdometryLink& l : stage.links) {
    if (!frame_in[l.frame_i] || !frame_in[l.frame_j]) continue;
    p.AddResidualBlock(calib::OdometryCost::Create(l), nullptr, state->frames[l.frame_i].pose.x,
                       state->frames[l.frame_j].pose.x, state->odometry_bias);
    has_odometry = true;
  }
  if (has_odometry) {
    if (o.estimate_odometry_bias) {
      const calib::ProblemConfig defaults;  // the calibration's bias prior
      p.AddResidualBlock(calib::OdometryBiasPriorCost::Create(defaults.odometry_bias_prior_scale,
                                                              defaults.odometry_bias_prior_rad_per_m),
                         nullptr, state->odometry_bias);
    } else {
      p.SetParameterBlockConstant(state->odometry_bias);
    }
  }
  for (std::size_t f = 0; f < state->frames.size(); ++f) {
    if (!frame_in[f]) continue;
    if (stage.planar)
      p.AddResidualBlock(calib::PlanarPriorCost::Create(o.planar_z_m, o.planar_sigma_z_m, o.planar_sigma_tilt_rad),
                         nullptr, state->frames[f].pose.x);
    if (state->frames[f].stamp_ns < stage.hold_before_ns) p.SetParameterBlockConstant(state->frames[f].pose.x);
  }
  for (std::size_t t = 0; t < state->tags.size(); ++t)
    if (tag_in[t]) ceres_compat::setEigenQuaternion(&p, state->tags[t].q);
  for (const AnchorPrior& a : stage.anchors) {
    calib::QuatPose& t = state->tags[a.tag];
    if (!p.HasParameterBlock(t.q)) continue;
    p.AddResidualBlock(calib::PosePriorCost::Create(Eigen::Quaterniond(a.T_map_tag.linear()), a.T_map_tag.translation(),
                                                    a.sigma_m, a.sigma_rad),
                       nullptr, t.q, t.t);
  }
  if (stage.anchors.empty() && stage.gauge_frame >= 0) {
    double* x = state->frames[stage.gauge_frame].pose.x;
    if (p.HasParameterBlock(x)) p.SetParameterBlockConstant(x);
  }

  ceres::Solver::Options so;
  so.max_num_iterations = stage.max_iterations;
  so.num_threads = std::max(1, o.num_threads);
  so.function_tolerance = stage.function_tolerance;
  so.parameter_tolerance = 1e-10;
  so.gradient_tolerance = 1e-12;
  so.logging_type = ceres::SILENT;
  if (has_odometry) {
    // Odometry chains the frames: the system is banded (plus the tags' columns).
    so.linear_solver_type = ceres::SPARSE_NORMAL_CHOLESKY;
  } else {
    // Frames touch only tags: eliminated by the Schur complement, the
    // reduced system holds the tags (6 each).
    auto* ordering = new ceres::ParameterBlockOrdering;
    for (std::size_t f = 0; f < state->frames.size(); ++f)
      if (frame_in[f]) ordering->AddElementToGroup(state->frames[f].pose.x, 0);
    for (std::size_t t = 0; t < state->tags.size(); ++t)
      if (tag_in[t]) {
        ordering->AddElementToGroup(state->tags[t].q, 1);
        ordering->AddElementToGroup(state->tags[t].t, 1);
      }
    so.linear_solver_ordering.reset(ordering);
    so.linear_solver_type = std::count(tag_in.begin(), tag_in.end(), true) * 6 <= 600 ? ceres::DENSE_SCHUR
                                                                                       : ceres::SPARSE_SCHUR;
  }
  ceres::Solver::Summary summary;
  ceres::Solve(so, &p, &summary);
  report->iterations = static_cast<int>(summary.iterations.size());
  report->converged = summary.termination_type == ceres::CONVERGENCE;
  report->message = summary.message;
  if (o.progress) {
    CalibrationProgress pr;
    pr.stage = stage.stage;
    pr.iteration = report->iterations;
    pr.cost = summary.final_cost;
    pr.elapsed_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - stage.start).count();
    char times[160];
    std::snprintf(times, sizeof times, " (%d residual blocks; %.2f s: residuals and Jacobians %.2f s, linear solver %.2f s)",
                  summary.num_residual_blocks, summary.total_time_in_seconds,
                  summary.residual_evaluation_time_in_seconds + summary.jacobian_evaluation_time_in_seconds,
                  summary.linear_solver_time_in_seconds);
    pr.message = std::string(report->converged ? "converged" : "stopped") + ": " + summary.message + times;
    o.progress(pr);
  }
  if (!summary.IsSolutionUsable())
    throw InputError("", 0, "", "the solver failed (" + stage.stage + "): " + summary.message);
  if (keyed)  // the other frames follow their keys
    for (std::size_t f = 0; f < state->frames.size(); ++f) {
      const int key = (*stage.key_of)[f];
      if (key != static_cast<int>(f) && frame_in[key])
        state->frames[f].pose = calib::toFramePose(calib::fromFramePose(state->frames[key].pose) * (*stage.key_offset)[f]);
    }
  return out;
}

bool tagCovariances(SurveyProblem* problem, calib::State* state, const std::vector<int>& tags, int num_threads,
                    std::vector<Cov6>* out) {
  std::vector<calib::PoseBlocks> poses;
  for (int j : tags) poses.push_back({state->tags[j].q, state->tags[j].t});
  (void)num_threads;  // the Schur complement is single-threaded
  return schurPoseCovariances(&problem->problem(), poses, out);
}

}  // namespace visualloc::survey
