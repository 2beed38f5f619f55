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

#include "calibration/calibrator.h"
#include "calibration/frame_initialization.h"
#include "calibration/frame_selection.h"
#include "calibration/handeye_initialization.h"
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

}  // namespace visualloc

namespace visualloc::calib {

namespace {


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
  positive(o.odom_min_lateral_sigma_m, "odom_min_lateral_sigma_m");
  positive(o.odom_min_sigma_rad, "odom_min_sigma_rad");
  positive(o.planar_sigma_z_m, "planar_sigma_z_m");
  positive(o.planar_sigma_tilt_rad, "planar_sigma_tilt_rad");
  positive(o.max_odometry_gap_s, "max_odometry_gap_s");
  if (!validOdometryNoise(o.odometryNoise()) || !(o.odom_lateral_sigma_per_sqrt_m >= 0))
    throw InputError("", 0, "odom_sigma", "odometry noise rates must be finite and >= 0");
  if (!(o.odom_noise_max_factor >= 1.0)) throw InputError("", 0, "odom_noise_max_factor", "must be >= 1");
  positive(o.max_pixel_sigma_px, "max_pixel_sigma_px");
  positive(o.max_camera_move_m, "max_camera_move_m");
  positive(o.max_camera_move_rad, "max_camera_move_rad");
  if (o.frame_tolerance_ns < 0) throw InputError("", 0, "frame_tolerance_ns", "must be >= 0");
  if (o.max_iterations < 1) throw InputError("", 0, "max_iterations", "must be >= 1");
}

}  // namespace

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
    // Detected corners lie in the raw image; one far outside it is a broken
    // row, rejected alone (in a frame's pose it would drop the whole frame).
    const CameraModel& model = rig_.cameras[static_cast<std::size_t>(c)].model;
    constexpr double kCornerMarginPx = 2.0;
    bool outside = false;
    for (const Eigen::Vector2d& p : s.corners_px)
      outside = outside || p.x() < -kCornerMarginPx || p.y() < -kCornerMarginPx ||
                p.x() > model.width() - 1 + kCornerMarginPx || p.y() > model.height() - 1 + kCornerMarginPx;
    if (outside) {
      reject(i, "corners outside the " + std::to_string(model.width()) + "x" + std::to_string(model.height()) +
                    " image");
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
  frame_pool_camera_.assign(state_.frames.size(), -1);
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
    int pool_camera = pool.empty() ? -1 : obs_[pool.front()].camera;
    for (int oi : pool) {
      if (obs_[oi].camera != pool_camera) pool_camera = -1;
      if (std::isfinite(observationRms(rig_, map_, state_, obs_[oi]))) pools.push_back(oi);
    }
    frame_pool_camera_[&frame - state_.frames.data()] = pool_camera;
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

// With odometry: each estimated camera's start from its own motion against
// the odometry (handeye_initialization.h); the frames it placed move with it.
void Calibrator::handEyeStart(const FrameSelection& sel) {
  for (std::size_t c = 0; c < rig_.cameras.size(); ++c) {
    if (fixed_[c] || !observable_[c]) continue;
    const Pose3 X0 = fromQuatPose(state_.cameras[c]);
    std::vector<StampedPose> camera_poses;
    std::vector<int> frames;
    for (std::size_t f = 0; f < state_.frames.size(); ++f) {
      if (!sel.frame_used[f] || frame_pool_camera_[f] != static_cast<int>(c)) continue;
      camera_poses.push_back({state_.frames[f].stamp_ns, fromFramePose(state_.frames[f].pose) * X0});
      frames.push_back(static_cast<int>(f));
    }
    const HandEyeResult he = handEyeFromOdometry(camera_poses, odometry_, X0, options_);
    if (!he.solved) continue;
    std::ostringstream msg;
    msg.precision(3);
    msg << "camera " << rig_.cameras[c].name << ": start from its motion against the odometry (" << he.pairs
        << " pairs, median misfit " << he.median_error_m * 1000.0 << " mm) moves it by "
        << (he.T_base_camera.translation() - X0.translation()).norm() * 1000.0 << " mm, "
        << rotationAngleBetween(X0.linear(), he.T_base_camera.linear()) * 180.0 / M_PI << " deg";
    say(msg.str());
    state_.cameras[c] = toQuatPose(he.T_base_camera);
    std::copy(he.odometry_bias, he.odometry_bias + 3, state_.odometry_bias);
    for (std::size_t k = 0; k < frames.size(); ++k)
      state_.frames[frames[k]].pose = toFramePose(camera_poses[k].pose * he.T_base_camera.inverse());
  }
  rejectBehindCamera(sel);  // a sighting of another camera in a moved frame may now be behind it
}

void Calibrator::rejectBehindCamera(const FrameSelection& sel) {
  for (std::size_t f = 0; f < state_.frames.size(); ++f) {
    if (!sel.frame_used[f]) continue;
    for (int oi : state_.frames[f].observations) {
      if (!alive_[oi] || std::isfinite(observationRms(rig_, map_, state_, obs_[oi]))) continue;
      alive_[oi] = false;
      reject(obs_[oi].sighting, "behind the camera at the frame's initial pose");
    }
  }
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

ProblemConfig Calibrator::problemConfig(const std::string& stage, bool estimate,
                                        const std::vector<OdometryLink>& links, bool planar,
                                        double function_tolerance, double loss_scale_px) const {
  ProblemConfig config;
  config.rig = &rig_;
  config.map = &map_;
  config.camera_variable.assign(rig_.cameras.size(), false);
  if (estimate)
    for (std::size_t c = 0; c < rig_.cameras.size(); ++c) config.camera_variable[c] = !fixed_[c] && observable_[c];
  config.intrinsics_variable.assign(rig_.cameras.size(), false);
  if (estimate)
    for (std::size_t c = 0; c < rig_.cameras.size(); ++c)
      config.intrinsics_variable[c] = c < refine_intrinsics_.size() && refine_intrinsics_[c];
  config.intrinsics_held = intrinsics_held_;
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
  config.loss_scale_px = loss_scale_px > 0.0 ? loss_scale_px : options_.loss_scale_px;
  config.pixel_sigma_px = pixel_sigma_px_;
  config.num_threads = std::max(1, options_.num_threads);
  config.max_iterations = options_.max_iterations;
  config.function_tolerance = function_tolerance;
  config.stage = stage;
  config.progress = options_.progress;
  config.progress_every_n = options_.progress_every_n_iterations;
  config.start = start_;
  return config;
}

std::unique_ptr<CalibrationProblem> Calibrator::solveStage(const std::string& stage, bool estimate,
                                                           const std::vector<int>& active,
                                                           const std::vector<OdometryLink>& links, bool planar,
                                                           double function_tolerance, double loss_scale_px) {
  const ProblemConfig config = problemConfig(stage, estimate, links, planar, function_tolerance, loss_scale_px);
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
  refine_intrinsics_.assign(rig_.cameras.size(), false);
  for (const std::string& name : options_.refine_intrinsics) {
    const int c = rig_.indexOf(name);
    if (c < 0) {
      std::string names;
      for (const auto& cam : rig_.cameras) names += (names.empty() ? "" : ", ") + cam.name;
      throw InputError("", 0, "refine-intrinsics", "camera '" + name + "' is not in the rig (cameras: " + names + ")");
    }
    refine_intrinsics_[c] = true;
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
  {
    std::ostringstream msg;
    msg << sightings_.size() << " sightings in " << result_.frames_total << " frames, " << result_.rejected.size()
        << " unusable rows" << (odometry_.empty() ? "; no odometry" : "; with odometry")
        << (planar_ ? ", planar prior" : "");
    say(msg.str());
  }
  for (const RigCamera& c : rig_.cameras) state_.cameras.push_back(toQuatPose(c.T_base_camera));
  for (const MapTag& t : map_.tags()) state_.tags.push_back(toQuatPose(t.T_map_tag));
  state_.frames = groupIntoFrames(sightings_, &obs_, options_.frame_tolerance_ns);
  // Camera clocks (RigCamera::time_offset_s): a frame's odometry is taken at
  // its true capture time, stamp + time_offset_s (a frame of several
  // cameras: the mean of theirs). From here on a frame's stamp is that time.
  {
    bool any_offset = false;
    for (const RigCamera& c : rig_.cameras) any_offset = any_offset || c.time_offset_s != 0.0;
    if (any_offset)
      for (Frame& f : state_.frames) {
        double sum = 0.0;
        for (int oi : f.observations) sum += rig_.cameras[obs_[oi].camera].time_offset_s;
        if (!f.observations.empty()) f.stamp_ns += secondsToNs(sum / static_cast<double>(f.observations.size()));
      }
    if (any_offset) {  // back into stamp order (the links join consecutive frames), observations re-pointed
      std::vector<int> order(state_.frames.size());
      for (std::size_t f = 0; f < order.size(); ++f) order[f] = static_cast<int>(f);
      std::stable_sort(order.begin(), order.end(),
                       [&](int a, int b) { return state_.frames[a].stamp_ns < state_.frames[b].stamp_ns; });
      std::vector<Frame> sorted;
      for (int f : order) sorted.push_back(state_.frames[f]);
      state_.frames = std::move(sorted);
      for (std::size_t f = 0; f < state_.frames.size(); ++f)
        for (int oi : state_.frames[f].observations) obs_[oi].frame = static_cast<int>(f);
    }
  }
  const std::size_t unusable = result_.rejected.size();
  initialiseFrames();
  say(std::to_string(result_.rejected.size() - unusable) + " sightings dropped at initialisation (no pose)");

  FrameSelection sel = select(true);
  observable_ = sel.camera_observable;
  if (!sel.links.empty()) {
    handEyeStart(sel);
    if (planar_) {
      std::vector<int> used;
      for (std::size_t f = 0; f < state_.frames.size(); ++f)
        if (sel.frame_used[f]) used.push_back(static_cast<int>(f));
      const int moved = smoothStartWithOdometry(&state_, used, odometry_, secondsToNs(options_.max_odometry_gap_s),
                                                kSmoothingWindowS, options_.planar_z_m);
      say(std::to_string(moved) + " frame starts smoothed along the odometry");
      rejectBehindCamera(sel);
    }
    sel = select(true);
  }

  const bool map_priors = options_.map_prior_sigma_m > 0.0 && options_.map_prior_sigma_rad > 0.0;
  if (options_.refine_map && !map_priors) {
    std::vector<int> count(map_.size(), 0);
    for (int oi : sel.active) ++count[obs_[oi].tag];
    anchor_tag_ = static_cast<int>(std::max_element(count.begin(), count.end()) - count.begin());
    const MapTag& a = map_.tags()[anchor_tag_];
    result_.map_anchor = tagName(a.family, a.id);
  }

  // --refine-intrinsics: from here on those cameras' intrinsics are
  // parameters (what the drive shows of the image decides which).
  if (!options_.refine_intrinsics.empty()) prepareIntrinsics(sel);

  // The full problem, then the outlier rounds. With outliers still in, the
  // robust loss makes the last digits slow to come: the solves before a
  // change of the outlier set stop at 1e-5 of the cost, the final one at 1e-8.
  // The initial extrinsics may be centimetres and degrees off: every
  // sighting then starts far out in the robust loss's linear part, where
  // Gauss-Newton steps are short. So the first solve uses a scale as large
  // as the typical initial residual, the next ones the configured scale.
  outlier_.assign(obs_.size(), false);
  std::vector<double> initial_rms;
  for (int oi : sel.active) initial_rms.push_back(observationRms(rig_, map_, state_, obs_[oi]));
  std::nth_element(initial_rms.begin(), initial_rms.begin() + initial_rms.size() / 2, initial_rms.end());
  const double wide_scale_px = std::max(options_.loss_scale_px, initial_rms[initial_rms.size() / 2]);
  std::unique_ptr<CalibrationProblem> problem;
  if (wide_scale_px > 2.0 * options_.loss_scale_px && options_.loss != RobustLoss::kNone)
    problem = solveStage("solve (wide loss)", true, sel.active, sel.links, planar_, kCoarseTolerance, wide_scale_px);
  problem = solveStage("solve", true, sel.active, sel.links, planar_, kCoarseTolerance);
  // Pixels against odometry and priors: from here on the sightings are
  // weighted by the corner noise that the inliers' residuals show.
  auto reweight = [&]() {
    pixel_sigma_px_ = options_.pixel_sigma_px > 0.0 ? options_.pixel_sigma_px : estimatePixelSigma(sel);
    say("corner noise estimated from the residuals: " + std::to_string(pixel_sigma_px_).substr(0, 5) + " px");
  };
  for (int round = 0; round < options_.outlier_rounds && updateOutliers(sel); ++round) {
    sel = select(true);
    for (std::size_t c = 0; c < observable_.size(); ++c) observable_[c] = observable_[c] && sel.camera_observable[c];
    reweight();
    problem = solveStage("re-solve", true, sel.active, sel.links, planar_, kCoarseTolerance);
  }
  reweight();
  // The odometry noise from the links' residuals, as the corner noise from
  // the sightings' (calibration_odometry_noise.cc): twice, since the
  // re-solve with the new weights moves the residuals it was estimated from.
  if (options_.estimate_odometry_noise && !sel.links.empty()) {
    for (int round = 0; round < 2; ++round) {
      const double chi2_given = result_.odometry_chi2_per_dof;
      const bool changed = estimateOdometryNoise(sel);
      if (round > 0) result_.odometry_chi2_per_dof = chi2_given;  // keep the figure of the noise as given
      result_.odometry_noise_estimated = true;
      if (!changed) break;
      sel = select(true);  // the links again, with the new noise
      problem = solveStage("re-solve (odometry noise)", true, sel.active, sel.links, planar_, kCoarseTolerance);
      reweight();
    }
  }
  problem = solveStage("final", true, sel.active, sel.links, planar_, kFineTolerance);
  for (std::size_t oi = 0; oi < obs_.size(); ++oi) {
    if (!outlier_[oi]) continue;
    std::ostringstream why;
    why.precision(3);
    why << "outlier: RMS " << outlier_rms_[oi] << " px > " << outlier_threshold_px_ << " px";
    reject(obs_[oi].sighting, why.str(), outlier_rms_[oi]);
  }
  result_.final_cost = problem->finalCost();
  fillResult(sel, problem.get());
  checkSolution();
  return result_;
}

}  // namespace visualloc::calib

namespace visualloc {

CalibrationResult calibrateExtrinsics(const TagMap& map, const Rig& rig, const std::vector<Sighting>& sightings,
                                      const std::vector<StampedPose>& odometry, const CalibrationOptions& options) {
  calib::Calibrator calibrator(map, rig, sightings, odometry, options);
  return calibrator.run();
}

}  // namespace visualloc
