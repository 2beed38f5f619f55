// The extrinsic calibration: validates the log, initialises the frames
// (per-tag IPPE, then a per-frame multi-tag refinement), solves the full
// problem, removes outliers and solves again, computes the covariance and
// fills the result. The maths: the public header.
#include "visualloc/calibration/extrinsic_calibration.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <map>
#include <memory>
#include <sstream>
#include <unordered_set>

#include "calibration/calibration_covariance.h"
#include "calibration/calibration_problem.h"
#include "calibration/frame_initialization.h"
#include "calibration/frame_selection.h"
#include "visualloc/core/error.h"

namespace visualloc {

bool parseRobustLoss(const std::string& name, RobustLoss* loss) {
  if (name == "huber") {
    *loss = RobustLoss::kHuber;
  } else if (name == "cauchy") {
    *loss = RobustLoss::kCauchy;
  } else if (name == "none") {
    *loss = RobustLoss::kNone;
  } else {
    return false;
  }
  return true;
}

namespace {

using namespace calib;
using Clock = std::chrono::steady_clock;
constexpr double kCoarseTolerance = 1e-5;  // Ceres function_tolerance of the intermediate solves
constexpr double kFineTolerance = 1e-8;    // and of the final one

std::string tagName(const std::string& family, int id) { return family + ":" + std::to_string(id); }

// Area of the corner quadrilateral [px^2] (shoelace), NaN for non-finite corners.
double quadArea(const TagCornersPx& c) {
  double a = 0.0;
  for (int k = 0; k < 4; ++k) {
    const Eigen::Vector2d& p = c[k];
    const Eigen::Vector2d& q = c[(k + 1) % 4];
    a += p.x() * q.y() - q.x() * p.y();
  }
  return std::abs(0.5 * a);
}

void checkOptions(const CalibrationOptions& o) {
  auto positive = [](double v, const char* key) {
    if (!(v > 0.0) || !std::isfinite(v)) throw InputError("", 0, key, "must be a positive number");
  };
  positive(o.loss_scale_px, "loss_scale_px");
  positive(o.max_initial_rms_px, "max_initial_rms_px");
  positive(o.outlier_min_px, "outlier_min_px");
  positive(o.outlier_k, "outlier_k");
  positive(o.odom_min_sigma_m, "odom_min_sigma_m");
  positive(o.odom_min_sigma_rad, "odom_min_sigma_rad");
  positive(o.planar_sigma_z_m, "planar_sigma_z_m");
  positive(o.planar_sigma_tilt_rad, "planar_sigma_tilt_rad");
  positive(o.max_odometry_gap_s, "max_odometry_gap_s");
  if (o.odom_sigma_per_m < 0 || o.odom_sigma_rad_per_rad < 0 || o.odom_sigma_rad_per_m < 0)
    throw InputError("", 0, "odom_sigma", "odometry noise rates must be >= 0");
  if (o.frame_tolerance_ns < 0) throw InputError("", 0, "frame_tolerance_ns", "must be >= 0");
  if (o.max_iterations < 1) throw InputError("", 0, "max_iterations", "must be >= 1");
}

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
  bool updateOutliers(const FrameSelection& sel);
  FrameSelection select(bool throw_if_too_few);
  std::unique_ptr<CalibrationProblem> solveStage(const std::string& stage, bool estimate, const std::vector<int>& active,
                                                 const std::vector<OdometryLink>& links, bool planar,
                                                 double function_tolerance = 1e-8);
  void fillResult(const FrameSelection& sel, CalibrationProblem* final_problem);

  const TagMap& map_;
  const Rig& rig_;
  const std::vector<Sighting>& sightings_;
  const std::vector<StampedPose>& odometry_;
  const CalibrationOptions& options_;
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
};

void Calibrator::resolveSightings() {
  std::unordered_set<std::string> seen;
  for (std::size_t i = 0; i < sightings_.size(); ++i) {
    const Sighting& s = sightings_[i];
    const int c = rig_.indexOf(s.camera);
    if (c < 0) {
      reject(i, "camera '" + s.camera + "' is not in the rig");
      continue;
    }
    const MapTag* tag = map_.find(s.family, s.tag_id);
    if (tag == nullptr) {
      reject(i, "tag " + tagName(s.family, s.tag_id) + " is not in the map");
      continue;
    }
    const double area = quadArea(s.corners_px);
    if (!std::isfinite(area)) {
      reject(i, "non-finite corner coordinates");
      continue;
    }
    if (area < 1.0) {
      reject(i, "degenerate corners (area " + std::to_string(area) + " px^2)");
      continue;
    }
    const std::string key = std::to_string(s.stamp_ns) + "|" + s.camera + "|" + tagName(s.family, s.tag_id);
    if (!seen.insert(key).second) {
      reject(i, "duplicate of an earlier row (same stamp, camera and tag)");
      continue;
    }
    Observation o;
    o.sighting = i;
    o.camera = c;
    o.tag = static_cast<int>(tag - map_.tags().data());
    o.corners_px = s.corners_px;
    obs_.push_back(o);
  }
}

void Calibrator::initialiseFrames() {
  alive_.assign(obs_.size(), true);
  // 1. Per frame, the best per-tag pose (IPPE) through the initial rig.
  const double cap_px = 2.0 * options_.max_initial_rms_px;
  std::vector<int> pools;  // scoring observations of every frame
  for (Frame& frame : state_.frames) {
    double rms = 0.0;
    std::vector<int> pool;
    const std::optional<Pose3> pose = initialFramePose(rig_, map_, state_, frame, obs_, fixed_, cap_px, &rms, &pool);
    if (!pose) {
      for (int oi : frame.observations) {
        alive_[oi] = false;
        reject(obs_[oi].sighting, "frame dropped: no tag gives a pose");
      }
      continue;
    }
    frame.pose = toFramePose(*pose);
    for (int oi : pool)
      if (std::isfinite(observationRms(rig_, map_, state_, obs_[oi]))) pools.push_back(oi);
  }
  // 2. Each frame's pose refined on those observations alone (a multi-tag
  // PnP of the frame; one tag's IPPE pose extrapolates poorly to the others).
  // Only a start: 1e-5 of the cost is plenty.
  if (!pools.empty()) solveStage("initial poses", false, pools, {}, false, kCoarseTolerance);
  std::vector<bool> in_pool(obs_.size(), false);
  for (int oi : pools) in_pool[oi] = true;
  // 3. Frames that even so do not fit are dropped; sightings behind the
  // camera at the frame's pose cannot enter the problem.
  for (Frame& frame : state_.frames) {
    double sum = 0.0;
    int n = 0;
    for (int oi : frame.observations) {
      if (!alive_[oi]) continue;
      if (!in_pool[oi]) continue;
      const double r = observationRms(rig_, map_, state_, obs_[oi]);
      sum += r * r;
      ++n;
    }
    const double rms = n > 0 ? std::sqrt(sum / n) : std::numeric_limits<double>::infinity();
    if (rms > options_.max_initial_rms_px) {
      std::ostringstream why;
      why.precision(3);
      why << "frame dropped: its pose fits its tags at " << rms << " px RMS only (> " << options_.max_initial_rms_px
          << " px)";
      for (int oi : frame.observations) {
        if (!alive_[oi]) continue;
        alive_[oi] = false;
        reject(obs_[oi].sighting, why.str());
      }
      continue;
    }
    for (int oi : frame.observations) {
      if (!alive_[oi] || std::isfinite(observationRms(rig_, map_, state_, obs_[oi]))) continue;
      alive_[oi] = false;
      reject(obs_[oi].sighting, "behind the camera at the frame's initial pose");
    }
  }
}

// One round of the outlier test at the current solution. Sightings above
// the threshold become outliers worst first: in each frame, only those at
// least half as bad as its worst inlier (one wrong tag drags its frame's
// pose, and with it the frame's good tags, above the threshold). Outliers
// of earlier rounds that now fit are readmitted. Returns whether the set
// changed.
bool Calibrator::updateOutliers(const FrameSelection& sel) {
  std::vector<double> inlier_rms;
  std::vector<double> worst_in_frame(state_.frames.size(), 0.0);
  outlier_rms_.assign(obs_.size(), 0.0);
  for (std::size_t f = 0; f < state_.frames.size(); ++f) {
    if (!sel.frame_used[f]) continue;
    for (int oi : state_.frames[f].observations) {
      if (!alive_[oi]) continue;
      outlier_rms_[oi] = observationRms(rig_, map_, state_, obs_[oi]);
      if (outlier_[oi]) continue;
      inlier_rms.push_back(outlier_rms_[oi]);
      worst_in_frame[f] = std::max(worst_in_frame[f], outlier_rms_[oi]);
    }
  }
  if (inlier_rms.empty()) return false;
  std::nth_element(inlier_rms.begin(), inlier_rms.begin() + inlier_rms.size() / 2, inlier_rms.end());
  outlier_threshold_px_ = std::max(options_.outlier_min_px, options_.outlier_k * inlier_rms[inlier_rms.size() / 2]);
  int added = 0, readmitted = 0;
  for (std::size_t f = 0; f < state_.frames.size(); ++f) {
    if (!sel.frame_used[f]) continue;
    for (int oi : state_.frames[f].observations) {
      if (!alive_[oi]) continue;
      const double r = outlier_rms_[oi];
      if (outlier_[oi] && r <= outlier_threshold_px_) {
        outlier_[oi] = false;
        ++readmitted;
      } else if (!outlier_[oi] && r > outlier_threshold_px_ && r >= 0.5 * worst_in_frame[f]) {
        outlier_[oi] = true;
        ++added;
      }
    }
  }
  if (added + readmitted > 0)
    say(std::to_string(added) + " sightings set aside as outliers, " + std::to_string(readmitted) +
        " readmitted (threshold " + std::to_string(outlier_threshold_px_).substr(0, 5) + " px)");
  return added + readmitted > 0;
}

FrameSelection Calibrator::select(bool throw_if_too_few) {
  in_problem_.assign(obs_.size(), false);
  for (std::size_t oi = 0; oi < obs_.size(); ++oi) in_problem_[oi] = alive_[oi] && !(oi < outlier_.size() && outlier_[oi]);
  FrameSelection sel = selectFrames(state_, obs_, in_problem_, fixed_, odometry_, planar_, options_);
  const bool any_fixed = std::find(fixed_.begin(), fixed_.end(), true) != fixed_.end();
  if (!any_fixed && sel.links.empty() && !planar_)
    throw InputError("", 0, "fix",
                     "no camera is fixed and no odometry or planar prior ties the robot frame: the extrinsics "
                     "have no unique solution; hold one camera fixed (--fix NAME)" +
                         std::string(odometry_.empty() ? "" : " (the odometry covers none of the frames)"));
  if (throw_if_too_few && sel.frames_used < options_.min_frames) {
    std::map<std::string, int> reasons;
    for (const RejectedSighting& r : result_.rejected) ++reasons[r.reason.substr(0, r.reason.find(" ("))];
    std::ostringstream msg;
    msg << "too few usable frames to calibrate: " << sel.frames_used << " (need at least " << options_.min_frames
        << "); " << sightings_.size() << " sightings, " << result_.rejected.size() << " rejected";
    for (const auto& [reason, n] : reasons) msg << "; " << n << " x " << reason;
    if (sel.frames_uninformative > 0)
      msg << "; " << sel.frames_uninformative
          << " frames constrain nothing (one camera only, no odometry: fix a camera seen together with the others)";
    throw InputError("", 0, "", msg.str());
  }
  return sel;
}

std::unique_ptr<CalibrationProblem> Calibrator::solveStage(const std::string& stage, bool estimate,
                                                           const std::vector<int>& active,
                                                           const std::vector<OdometryLink>& links, bool planar,
                                                           double function_tolerance) {
  ProblemConfig config;
  config.rig = &rig_;
  config.map = &map_;
  config.camera_variable.assign(rig_.cameras.size(), false);
  if (estimate)
    for (std::size_t c = 0; c < rig_.cameras.size(); ++c) config.camera_variable[c] = !fixed_[c] && observable_[c];
  config.refine_map = estimate && options_.refine_map;
  config.anchor_tag = anchor_tag_;
  config.map_prior_sigma_m = options_.map_prior_sigma_m;
  config.extrinsic_prior_sigma_m = options_.extrinsic_prior_sigma_m;
  config.extrinsic_prior_sigma_rad = options_.extrinsic_prior_sigma_rad;
  config.map_prior_sigma_rad = options_.map_prior_sigma_rad;
  config.links = links;
  config.estimate_odometry_bias = estimate && options_.estimate_odometry_bias;
  config.planar_prior = planar;
  config.planar_z_m = options_.planar_z_m;
  config.planar_sigma_z_m = options_.planar_sigma_z_m;
  config.planar_sigma_tilt_rad = options_.planar_sigma_tilt_rad;
  config.loss = options_.loss;
  config.loss_scale_px = options_.loss_scale_px;
  config.num_threads = std::max(1, options_.num_threads);
  config.max_iterations = options_.max_iterations;
  config.function_tolerance = function_tolerance;
  config.stage = stage;
  config.progress = options_.progress;
  config.progress_every_n = options_.progress_every_n_iterations;
  config.start = start_;
  auto problem = std::make_unique<CalibrationProblem>(config, obs_, active, &state_);
  const SolveReport report = problem->solve();
  result_.iterations += report.iterations;
  result_.converged = report.converged;
  if (!report.usable) throw InputError("", 0, "", "the solver failed (" + stage + "): " + report.message);
  return problem;
}

CalibrationResult Calibrator::run() {
  checkOptions(options_);
  result_.rig = rig_;
  result_.map = map_;
  result_.sightings_total = static_cast<int>(sightings_.size());
  fixed_.assign(rig_.cameras.size(), false);
  for (const std::string& name : options_.fixed_cameras) {
    const int c = rig_.indexOf(name);
    if (c < 0) {
      std::string names;
      for (const auto& cam : rig_.cameras) names += (names.empty() ? "" : ", ") + cam.name;
      throw InputError("", 0, "fix", "camera '" + name + "' is not in the rig (cameras: " + names + ")");
    }
    fixed_[c] = true;
  }
  planar_ = options_.planar_prior == PlanarPrior::kOn ||
            (options_.planar_prior == PlanarPrior::kAuto && !odometry_.empty());
  result_.planar_prior = planar_;

  // Frames of the whole log (rejected rows included), for the counts.
  {
    std::vector<Observation> all(sightings_.size());
    for (std::size_t i = 0; i < all.size(); ++i) all[i].sighting = i;
    result_.frames_total = static_cast<int>(groupIntoFrames(sightings_, &all, options_.frame_tolerance_ns).size());
  }

  resolveSightings();
  for (const RigCamera& c : rig_.cameras) state_.cameras.push_back(toQuatPose(c.T_base_camera));
  for (const MapTag& t : map_.tags()) state_.tags.push_back(toQuatPose(t.T_map_tag));
  state_.frames = groupIntoFrames(sightings_, &obs_, options_.frame_tolerance_ns);
  initialiseFrames();
  {
    std::ostringstream msg;
    msg << sightings_.size() << " sightings in " << result_.frames_total << " frames; " << result_.rejected.size()
        << " rejected before solving" << (odometry_.empty() ? "; no odometry" : "; with odometry")
        << (planar_ ? ", planar prior" : "");
    say(msg.str());
  }

  FrameSelection sel = select(true);
  observable_ = sel.camera_observable;

  const bool map_priors = options_.map_prior_sigma_m > 0.0 && options_.map_prior_sigma_rad > 0.0;
  if (options_.refine_map && !map_priors) {
    std::vector<int> count(map_.size(), 0);
    for (int oi : sel.active) ++count[obs_[oi].tag];
    anchor_tag_ = static_cast<int>(std::max_element(count.begin(), count.end()) - count.begin());
    const MapTag& a = map_.tags()[anchor_tag_];
    result_.map_anchor = tagName(a.family, a.id);
  }

  // The full problem, then the outlier rounds. With outliers still in, the
  // robust loss makes the last digits slow to come: the solves before a
  // change of the outlier set stop at 1e-5 of the cost, the final one at 1e-8.
  outlier_.assign(obs_.size(), false);
  std::unique_ptr<CalibrationProblem> problem =
      solveStage("solve", true, sel.active, sel.links, planar_, kCoarseTolerance);
  for (int round = 0; round < options_.outlier_rounds && updateOutliers(sel); ++round) {
    sel = select(true);
    for (std::size_t c = 0; c < observable_.size(); ++c) observable_[c] = observable_[c] && sel.camera_observable[c];
    problem = solveStage("re-solve", true, sel.active, sel.links, planar_, kCoarseTolerance);
  }
  problem = solveStage("final", true, sel.active, sel.links, planar_, kFineTolerance);
  for (std::size_t oi = 0; oi < obs_.size(); ++oi) {
    if (!outlier_[oi]) continue;
    std::ostringstream why;
    why.precision(3);
    why << "outlier: RMS " << outlier_rms_[oi] << " px > " << outlier_threshold_px_ << " px";
    reject(obs_[oi].sighting, why.str(), outlier_rms_[oi]);
  }
  fillResult(sel, problem.get());
  return result_;
}

void Calibrator::fillResult(const FrameSelection& sel, CalibrationProblem* problem) {
  const std::size_t n_cameras = rig_.cameras.size();
  // Residuals over the used sightings, after, and before: the initial rig
  // (and map) through the refined frame poses, i.e. how far the initial
  // extrinsics are from explaining the calibrated trajectory.
  State before = state_;
  for (std::size_t c = 0; c < rig_.cameras.size(); ++c) before.cameras[c] = toQuatPose(rig_.cameras[c].T_base_camera);
  for (std::size_t t = 0; t < map_.size(); ++t) before.tags[t] = toQuatPose(map_.tags()[t].T_map_tag);
  std::vector<double> sq_before(n_cameras, 0.0), sq_after(n_cameras, 0.0);
  std::vector<int> used(n_cameras, 0);
  double sum_after = 0.0;
  for (int oi : sel.active) {
    const Observation& o = obs_[oi];
    const double b = std::min(observationRms(rig_, map_, before, o), 1000.0);
    const double a = observationRms(rig_, map_, state_, o);
    sq_before[o.camera] += b * b;
    sq_after[o.camera] += a * a;
    sum_after += 4.0 * a * a;
    ++used[o.camera];
  }
  const int corners = 4 * static_cast<int>(sel.active.size());
  const int dof = std::max(1, 2 * corners - problem->tangentParameterCount());
  result_.pixel_sigma_px = std::sqrt(sum_after / dof);

  ExtrinsicCovariance cov;
  if (options_.compute_covariance) {
    if (options_.progress) {
      CalibrationProgress p;
      p.stage = "covariance";
      p.elapsed_s = std::chrono::duration<double>(Clock::now() - start_).count();
      p.message = "computing the covariance of the extrinsics (ceres::Covariance, SPARSE_QR)";
      options_.progress(p);
    }
    cov = computeExtrinsicCovariance(problem, &state_, std::max(1, options_.num_threads));
    if (cov.rank_deficient) result_.warnings.push_back(cov.message);
  }
  const double var_px = result_.pixel_sigma_px * result_.pixel_sigma_px;

  std::vector<int> rejected(n_cameras, 0);
  for (const RejectedSighting& r : result_.rejected) {
    const int c = rig_.indexOf(r.camera);
    if (c >= 0) ++rejected[c];
  }
  double all_before = 0.0, all_after = 0.0;
  int all_used = 0;
  for (std::size_t c = 0; c < n_cameras; ++c) {
    CameraCalibration cc;
    cc.name = rig_.cameras[c].name;
    cc.fixed = fixed_[c];
    cc.T_base_camera_initial = rig_.cameras[c].T_base_camera;
    const bool estimated = problem->cameraEstimated(static_cast<int>(c));
    cc.observable = cc.fixed || estimated;
    cc.T_base_camera = estimated ? fromQuatPose(state_.cameras[c]) : cc.T_base_camera_initial;
    cc.dpos_m = (cc.T_base_camera.translation() - cc.T_base_camera_initial.translation()).norm();
    cc.drot_rad = rotationAngleBetween(cc.T_base_camera_initial.linear(), cc.T_base_camera.linear());
    cc.sightings_used = used[c];
    cc.sightings_rejected = rejected[c];
    cc.rms_before_px = used[c] ? std::sqrt(sq_before[c] / used[c]) : 0.0;
    cc.rms_after_px = used[c] ? std::sqrt(sq_after[c] / used[c]) : 0.0;
    all_before += sq_before[c];
    all_after += sq_after[c];
    all_used += used[c];
    if (!cc.fixed && !estimated) {
      cc.observable = false;
      result_.warnings.push_back("camera " + cc.name +
                                 ": not observable from these data (no usable sighting shares a frame with a fixed "
                                 "camera, and no odometry): left at its initial extrinsics");
    }
    if (estimated && cov.computed) {
      cc.has_stddev = true;
      cc.stddev = (cov.covariance[c].diagonal() * var_px).cwiseSqrt();
      const auto weak = weakDegreesOfFreedom(cc.stddev, options_.unobservable_stddev_m, options_.unobservable_stddev_rad);
      if (!weak.empty()) {
        std::string names;
        for (const auto& w : weak) names += (names.empty() ? "" : ", ") + w;
        cc.observable = false;
        result_.warnings.push_back("camera " + cc.name + ": " + names +
                                   " (base frame) poorly observable from these data (std dev above " +
                                   std::to_string(options_.unobservable_stddev_m * 1000.0).substr(0, 4) + " mm / " +
                                   std::to_string(options_.unobservable_stddev_rad * 180.0 / M_PI).substr(0, 4) +
                                   " deg)");
      }
    } else if (estimated && cov.rank_deficient && cov.weak_prior_computed) {
      const Eigen::Matrix<double, 6, 1> sd = (cov.with_weak_prior[c].diagonal() * var_px).cwiseSqrt();
      const auto weak = weakDegreesOfFreedom(sd, options_.unobservable_stddev_m, options_.unobservable_stddev_rad);
      if (!weak.empty()) {
        std::string names;
        for (const auto& w : weak) names += (names.empty() ? "" : ", ") + w;
        cc.observable = false;
        result_.warnings.push_back("camera " + cc.name + ": " + names +
                                   " (base frame) not observable from these data (rank-deficient Jacobian); "
                                   "their values are arbitrary: hold the camera fixed, add odometry or the planar "
                                   "prior, or record more varied motion");
      }
    }
    result_.cameras.push_back(cc);
    if (estimated) result_.rig.cameras[c].T_base_camera = cc.T_base_camera;
  }
  result_.rms_before_px = all_used ? std::sqrt(all_before / all_used) : 0.0;
  result_.rms_after_px = all_used ? std::sqrt(all_after / all_used) : 0.0;
  if (options_.refine_map)
    for (std::size_t t = 0; t < map_.size(); ++t) result_.map.setPose(t, fromQuatPose(state_.tags[t]));

  for (std::size_t f = 0; f < state_.frames.size(); ++f)
    if (sel.frame_used[f]) result_.frame_poses.push_back({state_.frames[f].stamp_ns, fromFramePose(state_.frames[f].pose)});
  result_.frames_used = sel.frames_used;
  result_.frames_uninformative = sel.frames_uninformative;
  result_.frames_dropped = result_.frames_total - result_.frames_used - result_.frames_uninformative;
  result_.sightings_used = static_cast<int>(sel.active.size());
  result_.sightings_rejected = static_cast<int>(result_.rejected.size());
  result_.sightings_unused = result_.sightings_total - result_.sightings_used - result_.sightings_rejected;
  result_.odometry_links = static_cast<int>(sel.links.size());
  result_.odometry_scale = state_.odometry_bias[0];
  result_.odometry_yaw_drift_rad_per_m = state_.odometry_bias[1];
  result_.odometry_yaw_scale = state_.odometry_bias[2];
  result_.solve_time_s = std::chrono::duration<double>(Clock::now() - start_).count();
}

}  // namespace

CalibrationResult calibrateExtrinsics(const TagMap& map, const Rig& rig, const std::vector<Sighting>& sightings,
                                      const std::vector<StampedPose>& odometry, const CalibrationOptions& options) {
  Calibrator calibrator(map, rig, sightings, odometry, options);
  return calibrator.run();
}

}  // namespace visualloc
