// Internal: builds and solves the Ceres problem of the extrinsic calibration
// over a State (calibration_state.h) and a list of active observations.
#pragma once

#include <chrono>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include <ceres/ceres.h>

#include "calibration/calibration_state.h"
#include "visualloc/calibration/extrinsic_calibration.h"

namespace visualloc::calib {

// The loss of one sighting's 8 pixel residuals, shared by the calibration and
// the survey: robust (Huber / Cauchy, knee at an RMS corner error of
// scale_px) and whitened by 1 / pixel_sigma_px^2. Owned by the caller (Ceres'
// problem); null when neither robust nor scaled.
ceres::LossFunction* makeSightingLoss(RobustLoss loss, double scale_px, double pixel_sigma_px);

struct ProblemConfig {
  const Rig* rig = nullptr;
  const TagMap* map = nullptr;
  std::vector<bool> camera_variable;  // per rig camera: estimated (else held)
  // --refine-intrinsics: per rig camera, its intrinsics block (State::
  // intrinsics, when not empty) estimated; else held. intrinsics_held: per
  // camera, indices of the block held at their value (the distortion terms
  // the drive cannot determine; the padding is always held).
  std::vector<bool> intrinsics_variable;
  std::vector<std::vector<int>> intrinsics_held;
  // Weak prior of the estimated intrinsics around the rig's: sigma of f and
  // c as a fraction of the focal length, of the distortion coefficients.
  double intrinsics_prior_focal_fraction = 0.5, intrinsics_prior_distortion = 1.0;
  // Weak prior of the estimated extrinsics around the rig's (0: none). Its
  // residual is in units of sigma while the sightings' are in px.
  double extrinsic_prior_sigma_m = 1.0, extrinsic_prior_sigma_rad = 1.0;
  bool refine_map = false;            // tag poses are parameters
  int anchor_tag = -1;                // refine_map: this map tag is held (gauge), or -1
  // refine_map: prior on every tag around its surveyed pose (0: none).
  double map_prior_sigma_m = 0.0, map_prior_sigma_rad = 0.0;
  std::vector<OdometryLink> links;    // between frames of the state
  bool estimate_odometry_bias = false;  // else held at State::odometry_bias
  double odometry_bias_prior_scale = 0.05;        // sigma of s and k
  double odometry_bias_prior_rad_per_m = 0.05;    // sigma of b
  bool planar_prior = false;
  double planar_z_m = 0.0, planar_sigma_z_m = 0.01, planar_sigma_tilt_rad = 0.01;
  RobustLoss loss = RobustLoss::kHuber;
  double loss_scale_px = 1.0;
  // Corner noise [px per coordinate]: the sightings are weighted 1 / sigma^2
  // against the odometry and the priors (which are in units of their sigma).
  double pixel_sigma_px = 1.0;
  // Bootstrap replicates (calibration_uncertainty.cc): per observation (index
  // into the observation list) how many times its frame was drawn; empty =
  // once each. An observation drawn n times weighs n (its sigma / sqrt(n)).
  std::vector<int> observation_count;
  // Frames put in the problem even without an active observation (a frame
  // the bootstrap did not draw keeps its odometry links and planar prior).
  std::vector<int> extra_frames;
  int num_threads = 2;
  int max_iterations = 100;
  double function_tolerance = 1e-8;  // relative cost change that ends the solve
  std::string stage;  // progress label
  std::function<void(const CalibrationProgress&)> progress;
  int progress_every_n = 5;
  std::chrono::steady_clock::time_point start = std::chrono::steady_clock::now();
};

struct SolveReport {
  int iterations = 0;
  bool converged = false;
  bool usable = false;  // Ceres returned a usable solution
  double initial_cost = 0.0;
  double final_cost = 0.0;
  std::string linear_solver;
  std::string message;
};

// Owns the Ceres problem. The State must outlive it: its arrays are the
// parameter blocks. Frames with no active observation are not in the problem.
class CalibrationProblem {
 public:
  CalibrationProblem(const ProblemConfig& config, const std::vector<Observation>& observations,
                     const std::vector<int>& active, State* state);

  SolveReport solve();
  // Ceres' cost (0.5 sum of the robustified, whitened squared residuals)
  // after the last solve.
  double finalCost() const { return final_cost_; }

  ceres::Problem& problem() { return *problem_; }
  // Whether camera c's blocks are parameters of the problem and not constant.
  bool cameraEstimated(int c) const;
  // Whether camera c's intrinsics block is a parameter of the problem and not constant.
  bool intrinsicsEstimated(int c) const;
  // Number of estimated (tangent) parameters and of residuals.
  int tangentParameterCount() const;
  int residualCount() const { return problem_->NumResiduals(); }

 private:
  ProblemConfig config_;
  State* state_;
  std::unique_ptr<ceres::Problem> problem_;
  std::vector<bool> frame_in_problem_;
  std::vector<bool> camera_in_problem_;
  std::vector<int> intrinsics_free_;  // per camera: estimated values of its intrinsics block (0: held or absent)
  std::vector<bool> tag_in_problem_;
  bool has_odometry_ = false;
  bool bias_estimated_ = false;
  double final_cost_ = 0.0;
};

}  // namespace visualloc::calib
