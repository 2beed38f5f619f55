// Internal: the steps of one extrinsic calibration run, as one class whose
// methods are split over extrinsic_calibration.cc (set-up, initialisation,
// solves), calibration_outliers.cc (outlier rounds, pixel noise),
// calibration_odometry_noise.cc (odometry noise) and calibration_result.cc
// (figures, covariance, warnings, guards).
#pragma once

#include <chrono>
#include <memory>
#include <string>
#include <vector>

#include "calibration/calibration_intrinsics.h"
#include "calibration/calibration_problem.h"
#include "calibration/calibration_state.h"
#include "calibration/frame_selection.h"
#include "visualloc/core/covariance.h"
#include "visualloc/core/tag_id.h"
#include "visualloc/calibration/extrinsic_calibration.h"

namespace visualloc::calib {

using Clock = std::chrono::steady_clock;
constexpr double kCoarseTolerance = 1e-5;  // Ceres function_tolerance of the intermediate solves
constexpr double kFineTolerance = 1e-8;    // and of the final one
constexpr double kSmoothingWindowS = 2.0;  // frame starts: vision medians over +-2 s of odometry
constexpr double kMinPixelSigmaPx = 0.02;  // floor of the estimated corner noise

// "family:id" (core/tag_id.h).
inline std::string tagName(const std::string& family, int id) { return TagId{family, id}.toString(); }

class Calibrator {
 public:
  Calibrator(const TagMap& map, const Rig& rig, const std::vector<Sighting>& sightings,
             const std::vector<StampedPose>& odometry, const CalibrationOptions& options)
      : map_(map), rig_(rig), sightings_(sightings), odometry_(odometry), options_(options) {}

  CalibrationResult run();

 private:
  void say(const std::string& message) const {
    if (!options_.progress) return;
    CalibrationProgress p;
    p.stage = "setup";
    p.message = message;
    p.elapsed_s = std::chrono::duration<double>(Clock::now() - start_).count();
    options_.progress(p);
  }
  void reject(std::size_t sighting, const std::string& reason, double rms_px = 0.0) {
    const Sighting& s = sightings_[sighting];
    result_.rejected.push_back({sighting, s.stamp_ns, s.camera, s.family, s.tag_id, reason, rms_px});
  }
  void resolveSightings();
  void initialiseFrames();
  void handEyeStart(const FrameSelection& sel);
  void rejectBehindCamera(const FrameSelection& sel);
  double estimatePixelSigma(const FrameSelection& sel) const;
  bool updateOutliers(const FrameSelection& sel);
  // calibration_odometry_noise.cc: scales options_'s odometry noise to the
  // link residuals at the current solution; true when a term changed by > 5 %.
  bool estimateOdometryNoise(const FrameSelection& sel);
  Eigen::Vector3d linkError(const OdometryLink& l) const;
  // calibration_result.cc: the guards against a diverged solution (errors).
  void checkSolution();
  FrameSelection select(bool throw_if_too_few);
  // calibration_intrinsics.cc (--refine-intrinsics): before solving, the
  // coverage of each such camera's image, refusal or the distortion terms
  // held, the intrinsics blocks in the state; after, the values, stds and
  // warnings into result_ (and the refined models into result_.rig).
  void prepareIntrinsics(const FrameSelection& sel);
  void fillIntrinsics(const IntrinsicsCovariance& cov, bool has_bootstrap,
                      const std::vector<Eigen::MatrixXd>& bootstrap_cov);
  // calibration_uncertainty.cc: the bootstrap and intrinsics covariances of
  // every camera (zero for cameras not estimated) at the current solution,
  // which they leave as they found it. False when not computed.
  bool bootstrapCovariance(const FrameSelection& sel, std::vector<Cov6>* out);
  bool intrinsicsCovariance(const FrameSelection& sel, std::vector<Cov6>* out);
  // The extrinsics of the estimated cameras after a re-solve from the
  // solution with `config` over `active`, as offsets (t - t0, Log(R R0^T))
  // from the solution; the state is restored. False when Ceres failed.
  // intrinsics_offsets, if given, receives per camera the refined
  // intrinsics block's change (empty for cameras whose intrinsics are held).
  bool resolveOffsets(const ProblemConfig& config, const std::vector<int>& active,
                      std::vector<Eigen::Matrix<double, 6, 1>>* offsets,
                      std::vector<Eigen::VectorXd>* intrinsics_offsets = nullptr);
  ProblemConfig problemConfig(const std::string& stage, bool estimate, const std::vector<OdometryLink>& links,
                              bool planar, double function_tolerance, double loss_scale_px) const;
  std::unique_ptr<CalibrationProblem> solveStage(const std::string& stage, bool estimate, const std::vector<int>& active,
                                                 const std::vector<OdometryLink>& links, bool planar,
                                                 double function_tolerance = 1e-8, double loss_scale_px = 0.0);
  void fillResult(const FrameSelection& sel, CalibrationProblem* final_problem);

  const TagMap& map_;
  const Rig& rig_;
  const std::vector<Sighting>& sightings_;
  const std::vector<StampedPose>& odometry_;
  CalibrationOptions options_;  // a copy: estimate_odometry_noise rescales its odometry noise
  const Clock::time_point start_ = Clock::now();

  CalibrationResult result_;
  std::vector<bool> fixed_;
  bool planar_ = false;
  int anchor_tag_ = -1;
  std::vector<Observation> obs_;
  std::vector<bool> alive_;    // false: rejected before solving (bad row, frame dropped)
  std::vector<bool> outlier_;  // rejected by its residual (may be readmitted)
  std::vector<double> outlier_rms_;
  double outlier_threshold_px_ = 0.0;
  std::vector<bool> in_problem_;  // alive and not an outlier
  State state_;
  std::vector<bool> observable_;
  std::vector<int> frame_pool_camera_;  // the one camera that placed each frame, or -1
  double pixel_sigma_px_ = 1.0;         // corner noise the sightings are weighted with
  std::vector<Cov6> bootstrap_cov_, intrinsics_cov_;  // per camera (calibration_uncertainty.cc)
  // --refine-intrinsics: per camera estimated (false also when refused), the
  // block indices held, and the bootstrap covariance of the blocks.
  std::vector<bool> refine_intrinsics_;
  std::vector<std::vector<int>> intrinsics_held_;
  std::vector<Eigen::MatrixXd> bootstrap_intrinsics_cov_;
  bool has_bootstrap_ = false, has_intrinsics_ = false;
};

}  // namespace visualloc::calib
