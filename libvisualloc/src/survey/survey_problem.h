// Internal: one solve of the survey, the calibration's problem
// (calibration/calibration_problem.h) with the tag poses as parameters,
// the extrinsics held, plus the survey's gauge: priors on anchor tags, or
// the first frame held; and the covariance of the tag poses.
#pragma once

#include <memory>
#include <vector>

#include "calibration/calibration_problem.h"
#include "calibration/calibration_state.h"
#include "visualloc/core/covariance.h"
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
  std::string stage;
};

// Builds and solves; throws InputError when Ceres returns no usable solution.
std::unique_ptr<calib::CalibrationProblem> solveSurveyStage(const Rig& rig, const TagMap& map,
                                                            const SurveyOptions& options,
                                                            const std::vector<calib::Observation>& observations,
                                                            const std::vector<int>& active, const StageConfig& stage,
                                                            calib::State* state, calib::SolveReport* report);

// Covariance (x, y, z, rot about the map axes) of the tags in `tags` (work
// map indices, all parameters of the problem); false when Ceres cannot
// compute it (rank-deficient).
bool tagCovariances(calib::CalibrationProblem* problem, calib::State* state, const std::vector<int>& tags,
                    int num_threads, std::vector<Cov6>* out);

}  // namespace visualloc::survey
