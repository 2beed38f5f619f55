#include "survey/survey_problem.h"

#include "calibration/calibration_covariance.h"
#include "calibration/cost_functions.h"
#include "visualloc/core/error.h"

namespace visualloc::survey {

std::unique_ptr<calib::CalibrationProblem> solveSurveyStage(const Rig& rig, const TagMap& map,
                                                            const SurveyOptions& options,
                                                            const std::vector<calib::Observation>& observations,
                                                            const std::vector<int>& active, const StageConfig& stage,
                                                            calib::State* state, calib::SolveReport* report) {
  const CalibrationOptions& o = options.solver;
  calib::ProblemConfig config;
  config.rig = &rig;
  config.map = &map;
  config.camera_variable.assign(rig.cameras.size(), false);  // extrinsics held at the rig's
  config.refine_map = true;                                   // the tags are the unknowns
  config.anchor_tag = -1;
  config.map_prior_sigma_m = config.map_prior_sigma_rad = 0.0;  // gauge: below
  config.links = stage.links;
  config.estimate_odometry_bias = o.estimate_odometry_bias;
  config.planar_prior = stage.planar;
  config.planar_z_m = o.planar_z_m;
  config.planar_sigma_z_m = o.planar_sigma_z_m;
  config.planar_sigma_tilt_rad = o.planar_sigma_tilt_rad;
  config.loss = o.loss;
  config.loss_scale_px = stage.loss_scale_px;
  config.pixel_sigma_px = stage.pixel_sigma_px;
  config.num_threads = std::max(1, o.num_threads);
  config.max_iterations = o.max_iterations;
  config.function_tolerance = stage.function_tolerance;
  config.stage = stage.stage;
  config.progress = o.progress;
  config.progress_every_n = o.progress_every_n_iterations;
  auto problem = std::make_unique<calib::CalibrationProblem>(config, observations, active, state);
  ceres::Problem& p = problem->problem();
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
  *report = problem->solve();
  if (!report->usable) throw InputError("", 0, "", "the solver failed (" + stage.stage + "): " + report->message);
  return problem;
}

bool tagCovariances(calib::CalibrationProblem* problem, calib::State* state, const std::vector<int>& tags,
                    int num_threads, std::vector<Cov6>* out) {
  std::vector<calib::PoseBlocks> poses;
  for (int j : tags) poses.push_back({state->tags[j].q, state->tags[j].t});
  return calib::poseCovariances(&problem->problem(), poses, num_threads, out);
}

}  // namespace visualloc::survey
