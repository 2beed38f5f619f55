#include "calibration/calibration_problem.h"

#include <algorithm>
#include <cmath>

#include "calibration/cost_functions.h"
#include "core/ceres_compat.h"

namespace visualloc::calib {

namespace {

class ProgressCallback : public ceres::IterationCallback {
 public:
  explicit ProgressCallback(const ProblemConfig& config) : config_(config) {}
  ceres::CallbackReturnType operator()(const ceres::IterationSummary& s) override {
    if (config_.progress && (s.iteration % std::max(config_.progress_every_n, 1) == 0)) {
      CalibrationProgress p;
      p.stage = config_.stage;
      p.iteration = s.iteration;
      p.cost = s.cost;
      p.elapsed_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - config_.start).count();
      config_.progress(p);
    }
    return ceres::SOLVER_CONTINUE;
  }

 private:
  const ProblemConfig& config_;
};

}  // namespace

ceres::LossFunction* makeSightingLoss(RobustLoss loss, double scale_px, double pixel_sigma_px) {
  // The loss acts on a sighting's 8 residuals: |r| = 2 * (its RMS corner
  // error), so Ceres' scale a = 2 * scale_px puts the knee (Huber) or the
  // peak of influence (Cauchy) at an RMS corner error of scale_px. The
  // weight 1 / sigma^2 whitens the pixels against odometry and priors.
  ceres::LossFunction* robust = nullptr;
  switch (loss) {
    case RobustLoss::kHuber: robust = new ceres::HuberLoss(2.0 * scale_px); break;
    case RobustLoss::kCauchy: robust = new ceres::CauchyLoss(2.0 * scale_px); break;
    case RobustLoss::kNone: break;
  }
  if (pixel_sigma_px == 1.0) return robust;
  return new ceres::ScaledLoss(robust, 1.0 / (pixel_sigma_px * pixel_sigma_px), ceres::TAKE_OWNERSHIP);
}

CalibrationProblem::CalibrationProblem(const ProblemConfig& config, const std::vector<Observation>& observations,
                                       const std::vector<int>& active, State* state)
    : config_(config), state_(state), problem_(std::make_unique<ceres::Problem>()) {
  const Rig& rig = *config_.rig;
  const TagMap& map = *config_.map;
  frame_in_problem_.assign(state_->frames.size(), false);
  camera_in_problem_.assign(state_->cameras.size(), false);
  tag_in_problem_.assign(state_->tags.size(), false);
  // shared by all sightings, owned by the problem
  ceres::LossFunction* loss = makeSightingLoss(config_.loss, config_.loss_scale_px, config_.pixel_sigma_px);
  // Bootstrap weights: one loss per multiplicity (the problem owns each once).
  std::vector<ceres::LossFunction*> weighted_loss(1, loss);
  auto lossFor = [&](int oi) -> ceres::LossFunction* {
    if (config_.observation_count.empty()) return loss;
    const int n = std::max(1, config_.observation_count[oi]);
    if (static_cast<int>(weighted_loss.size()) <= n) weighted_loss.resize(n + 1, nullptr);
    if (n == 1) return loss;
    if (weighted_loss[n] == nullptr)
      weighted_loss[n] = makeSightingLoss(config_.loss, config_.loss_scale_px, config_.pixel_sigma_px / std::sqrt(double(n)));
    return weighted_loss[n];
  };

  intrinsics_free_.assign(state_->cameras.size(), 0);
  auto intrinsicsOf = [&](int c) -> double* {  // the camera's intrinsics block, or null (the rig's model)
    if (static_cast<std::size_t>(c) >= state_->intrinsics.size() || state_->intrinsics[c].empty()) return nullptr;
    return state_->intrinsics[c].data();
  };
  for (int oi : active) {
    const Observation& o = observations[oi];
    QuatPose& cam = state_->cameras[o.camera];
    double* frame = state_->frames[o.frame].pose.x;
    double* intrinsics = intrinsicsOf(o.camera);
    const CameraModel* model = &rig.cameras[o.camera].model;
    frame_in_problem_[o.frame] = true;
    camera_in_problem_[o.camera] = true;
    const double size_m = map.tags()[o.tag].size_m;
    if (config_.refine_map) {
      QuatPose& tag = state_->tags[o.tag];
      tag_in_problem_[o.tag] = true;
      if (intrinsics != nullptr)
        problem_->AddResidualBlock(RefinedTagCost::CreateWithIntrinsics(model, size_m, o.corners_px), lossFor(oi),
                                   cam.q, cam.t, frame, tag.q, tag.t, intrinsics);
      else
        problem_->AddResidualBlock(RefinedTagCost::Create(model, size_m, o.corners_px), lossFor(oi), cam.q, cam.t,
                                   frame, tag.q, tag.t);
    } else {
      const Pose3 T_map_tag = fromQuatPose(state_->tags[o.tag]);
      std::array<Eigen::Vector3d, 4> corners_map;
      const auto corners_tag = tagCornersInTag(size_m);
      for (int k = 0; k < 4; ++k) corners_map[k] = T_map_tag * corners_tag[k];
      if (intrinsics != nullptr)
        problem_->AddResidualBlock(FixedTagCost::CreateWithIntrinsics(model, corners_map, o.corners_px), lossFor(oi),
                                   cam.q, cam.t, frame, intrinsics);
      else
        problem_->AddResidualBlock(FixedTagCost::Create(model, corners_map, o.corners_px), lossFor(oi), cam.q, cam.t,
                                   frame);
    }
  }
  // The intrinsics blocks: held whole, or the held values (padding, the
  // terms the drive cannot determine) on a subset manifold, with a weak
  // prior around the rig's values.
  for (std::size_t c = 0; c < state_->cameras.size(); ++c) {
    double* intrinsics = intrinsicsOf(static_cast<int>(c));
    if (intrinsics == nullptr || !camera_in_problem_[c]) continue;
    const bool variable = c < config_.intrinsics_variable.size() && config_.intrinsics_variable[c];
    const CameraIntrinsics& k0 = rig.cameras[c].model.intrinsics();
    const int used = 4 + static_cast<int>(k0.coefficients.size());
    std::vector<int> held;
    for (int i = used; i < kIntrinsicsBlock; ++i) held.push_back(i);
    if (c < config_.intrinsics_held.size())
      for (int i : config_.intrinsics_held[c])
        if (i < used) held.push_back(i);
    std::sort(held.begin(), held.end());
    held.erase(std::unique(held.begin(), held.end()), held.end());
    if (!variable || static_cast<int>(held.size()) >= kIntrinsicsBlock) {
      problem_->SetParameterBlockConstant(intrinsics);
      continue;
    }
    if (!held.empty()) ceres_compat::setSubsetConstant(problem_.get(), intrinsics, kIntrinsicsBlock, held);
    intrinsics_free_[c] = kIntrinsicsBlock - static_cast<int>(held.size());
    std::vector<double> x0(kIntrinsicsBlock, 0.0), sigma(kIntrinsicsBlock, 0.0);
    CameraModel::packIntrinsics(k0, x0.data());
    const double f = 0.5 * (k0.fx + k0.fy);
    for (int i = 0; i < used; ++i)
      sigma[i] = i < 4 ? config_.intrinsics_prior_focal_fraction * f : config_.intrinsics_prior_distortion;
    for (int i : held) sigma[i] = 0.0;
    problem_->AddResidualBlock(IntrinsicsPriorCost::Create(x0, sigma), nullptr, intrinsics);
  }
  for (int f : config_.extra_frames) {
    if (frame_in_problem_[f]) continue;
    problem_->AddParameterBlock(state_->frames[f].pose.x, 6);
    frame_in_problem_[f] = true;
  }

  for (const OdometryLink& l : config_.links) {
    if (!frame_in_problem_[l.frame_i] || !frame_in_problem_[l.frame_j]) continue;
    problem_->AddResidualBlock(OdometryCost::Create(l), nullptr,
                               state_->frames[l.frame_i].pose.x, state_->frames[l.frame_j].pose.x,
                               state_->odometry_bias);
    has_odometry_ = true;
  }
  if (has_odometry_) {
    if (config_.estimate_odometry_bias) {
      problem_->AddResidualBlock(
          OdometryBiasPriorCost::Create(config_.odometry_bias_prior_scale, config_.odometry_bias_prior_rad_per_m),
          nullptr, state_->odometry_bias);
      bias_estimated_ = true;
    } else {
      problem_->SetParameterBlockConstant(state_->odometry_bias);
    }
  }
  if (config_.planar_prior) {
    for (std::size_t f = 0; f < state_->frames.size(); ++f)
      if (frame_in_problem_[f])
        problem_->AddResidualBlock(
            PlanarPriorCost::Create(config_.planar_z_m, config_.planar_sigma_z_m, config_.planar_sigma_tilt_rad),
            nullptr, state_->frames[f].pose.x);
  }

  for (std::size_t c = 0; c < state_->cameras.size(); ++c) {
    if (!camera_in_problem_[c]) continue;
    ceres_compat::setEigenQuaternion(problem_.get(), state_->cameras[c].q);
    if (!config_.camera_variable[c]) {
      problem_->SetParameterBlockConstant(state_->cameras[c].q);
      problem_->SetParameterBlockConstant(state_->cameras[c].t);
    } else if (config_.extrinsic_prior_sigma_m > 0.0) {
      // Weak prior around the initial (tape-measured) extrinsics: in an
      // observed direction it weighs ~1e-7 of the sightings; in one the data
      // leave free (a gauge) it keeps the initial value instead of a drift.
      const Pose3& T0 = config_.rig->cameras[c].T_base_camera;
      problem_->AddResidualBlock(PosePriorCost::Create(Eigen::Quaterniond(T0.linear()), T0.translation(),
                                                       config_.extrinsic_prior_sigma_m, config_.extrinsic_prior_sigma_rad),
                                 nullptr, state_->cameras[c].q, state_->cameras[c].t);
    }
  }
  for (std::size_t t = 0; t < state_->tags.size(); ++t) {
    if (!tag_in_problem_[t]) continue;
    ceres_compat::setEigenQuaternion(problem_.get(), state_->tags[t].q);
    if (config_.map_prior_sigma_m > 0.0 && config_.map_prior_sigma_rad > 0.0) {
      const Pose3& T_surveyed = map.tags()[t].T_map_tag;
      problem_->AddResidualBlock(PosePriorCost::Create(Eigen::Quaterniond(T_surveyed.linear()), T_surveyed.translation(),
                                                       config_.map_prior_sigma_m, config_.map_prior_sigma_rad),
                                 nullptr, state_->tags[t].q, state_->tags[t].t);
    }
    if (static_cast<int>(t) == config_.anchor_tag) {
      problem_->SetParameterBlockConstant(state_->tags[t].q);
      problem_->SetParameterBlockConstant(state_->tags[t].t);
    }
  }
}

bool CalibrationProblem::cameraEstimated(int c) const {
  return camera_in_problem_[c] && config_.camera_variable[c];
}

bool CalibrationProblem::intrinsicsEstimated(int c) const { return intrinsics_free_[c] > 0; }

int CalibrationProblem::tangentParameterCount() const {
  int n = 0;
  for (std::size_t f = 0; f < frame_in_problem_.size(); ++f) n += frame_in_problem_[f] ? 6 : 0;
  for (std::size_t c = 0; c < camera_in_problem_.size(); ++c) n += cameraEstimated(static_cast<int>(c)) ? 6 : 0;
  for (std::size_t t = 0; t < tag_in_problem_.size(); ++t)
    n += (tag_in_problem_[t] && static_cast<int>(t) != config_.anchor_tag) ? 6 : 0;
  for (int k : intrinsics_free_) n += k;
  return n + (bias_estimated_ ? 3 : 0);
}

SolveReport CalibrationProblem::solve() {
  SolveReport report;
  ceres::Solver::Options options;
  options.max_num_iterations = config_.max_iterations;
  options.num_threads = config_.num_threads;
  options.function_tolerance = config_.function_tolerance;
  options.parameter_tolerance = 1e-10;
  options.gradient_tolerance = 1e-12;
  options.minimizer_progress_to_stdout = false;
  options.logging_type = ceres::SILENT;

  // Frame poses are eliminated by the Schur complement when they do not touch
  // each other (no odometry); the reduced system then holds only the
  // extrinsics (and tags), small and dense. Odometry chains the frames: then
  // a sparse Cholesky of the whole (banded) system.
  int reduced_size = 0;
  for (std::size_t c = 0; c < camera_in_problem_.size(); ++c) reduced_size += cameraEstimated(static_cast<int>(c)) ? 6 : 0;
  for (std::size_t t = 0; t < tag_in_problem_.size(); ++t)
    reduced_size += (tag_in_problem_[t] && static_cast<int>(t) != config_.anchor_tag) ? 6 : 0;
  for (int k : intrinsics_free_) reduced_size += k;
  if (!has_odometry_ && reduced_size > 0) {
    auto* ordering = new ceres::ParameterBlockOrdering;
    for (std::size_t f = 0; f < frame_in_problem_.size(); ++f)
      if (frame_in_problem_[f]) ordering->AddElementToGroup(state_->frames[f].pose.x, 0);
    for (std::size_t c = 0; c < camera_in_problem_.size(); ++c) {
      if (!camera_in_problem_[c]) continue;
      ordering->AddElementToGroup(state_->cameras[c].q, 1);
      ordering->AddElementToGroup(state_->cameras[c].t, 1);
    }
    for (std::size_t t = 0; t < tag_in_problem_.size(); ++t) {
      if (!tag_in_problem_[t]) continue;
      ordering->AddElementToGroup(state_->tags[t].q, 1);
      ordering->AddElementToGroup(state_->tags[t].t, 1);
    }
    for (std::size_t c = 0; c < camera_in_problem_.size(); ++c)
      if (camera_in_problem_[c] && c < state_->intrinsics.size() && !state_->intrinsics[c].empty())
        ordering->AddElementToGroup(state_->intrinsics[c].data(), 1);
    options.linear_solver_ordering.reset(ordering);  // a shared_ptr in Ceres 1.14 and 2.x
    options.linear_solver_type = reduced_size <= 600 ? ceres::DENSE_SCHUR : ceres::SPARSE_SCHUR;
  } else {
    options.linear_solver_type = ceres::SPARSE_NORMAL_CHOLESKY;
  }
  report.linear_solver = ceres::LinearSolverTypeToString(options.linear_solver_type);

  ProgressCallback callback(config_);
  options.callbacks.push_back(&callback);
  ceres::Solver::Summary summary;
  ceres::Solve(options, problem_.get(), &summary);
  report.iterations = static_cast<int>(summary.iterations.size());
  report.converged = summary.termination_type == ceres::CONVERGENCE;
  report.usable = summary.IsSolutionUsable();
  report.initial_cost = summary.initial_cost;
  report.final_cost = summary.final_cost;
  final_cost_ = summary.final_cost;
  report.message = summary.message;
  if (config_.progress) {
    CalibrationProgress p;
    p.stage = config_.stage;
    p.iteration = report.iterations;
    p.cost = summary.final_cost;
    p.elapsed_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - config_.start).count();
    p.message = std::string(report.converged ? "converged" : "stopped") + " (" + report.linear_solver + "): " +
                summary.message;
    config_.progress(p);
  }
  return report;
}

}  // namespace visualloc::calib
