// Internal: one solve of the survey. The calibration's problem
// (calibration/calibration_problem.h: odometry links, planar prior, bias
// prior, robust loss, 1 / sigma^2 weights) with the extrinsics held as
// constants of the sighting cost (survey_costs.h) and the tag poses as
// parameters, plus the survey's gauge: priors on anchor tags, or the first
// frame held; and the covariance of the tag poses.
#pragma once

#include <chrono>
#include <limits>
#include <memory>
#include <string>
#include <vector>

#include <ceres/ceres.h>

#include "calibration/calibration_state.h"
#include "visualloc/core/covariance.h"
#include "visualloc/core/time.h"
#include "visualloc/survey/tag_survey.h"

namespace visualloc::survey {

struct AnchorPrior {
  int tag = 0;  // work map index
  Pose3 T_map_tag = Pose3::Identity();
  double sigma_m = 0.001, sigma_rad = 0.001;
};

struct StageConfig {
  std::vector<AnchorPrior> anchors;  // empty: hold gauge_frame
  int gauge_frame = -1;
  std::vector<calib::OdometryLink> links;
  bool planar = false;
  double pixel_sigma_px = 1.0;
  double loss_scale_px = 1.0;
  double function_tolerance = 1e-8;
  // Frames stamped before this are held at their values (a window's solve:
  // the solved past stays, the recent frames and every tag in view move).
  TimeNs hold_before_ns = std::numeric_limits<TimeNs>::min();
  // Keyframes: frame f's pose is its key's, carried by a held offset,
  // T_map_base(f) = T_map_base(key_of[f]) * key_offset[f] (the raw
  // odometry's motion between the two stamps): only key frames are
  // parameters (empty: every frame is its own key).
  const std::vector<int>* key_of = nullptr;
  const std::vector<Pose3>* key_offset = nullptr;
  int max_iterations = 100;
  std::string stage;
  std::chrono::steady_clock::time_point start = std::chrono::steady_clock::now();  // progress: elapsed since
};

struct StageReport {
  int iterations = 0;
  bool converged = false;
  std::string message;
};

// The Ceres problem of one stage; the State must outlive it (its arrays are
// the parameter blocks).
class SurveyProblem {
 public:
  ceres::Problem& problem() { return *problem_; }
  std::unique_ptr<ceres::Problem> problem_;
};

// Builds and solves; throws InputError when Ceres returns no usable solution.
std::unique_ptr<SurveyProblem> solveSurveyStage(const Rig& rig, const TagMap& map, const SurveyOptions& options,
                                                const std::vector<calib::Observation>& observations,
                                                const std::vector<int>& active, const StageConfig& stage,
                                                calib::State* state, StageReport* report);

// Covariance (x, y, z, rot about the map axes) of the tags in `tags` (work
// map indices, all parameters of the problem); false when Ceres cannot
// compute it (rank-deficient).
bool tagCovariances(SurveyProblem* problem, calib::State* state, const std::vector<int>& tags, int num_threads,
                    std::vector<Cov6>* out);

}  // namespace visualloc::survey
