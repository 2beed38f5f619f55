// The figures of an extrinsic calibration: residuals, changes, standard
// deviations, observability warnings (calibrator.h).
#include <algorithm>
#include <cmath>
#include <sstream>

#include "calibration/calibrator.h"
#include "calibration/calibration_covariance.h"

namespace visualloc::calib {

void Calibrator::fillResult(const FrameSelection& sel, CalibrationProblem* problem) {
  const std::size_t n_cameras = rig_.cameras.size();
  // Residuals over the used sightings, after, and before: the initial rig
  // (and map) through the refined frame poses, i.e. how far the initial
  // extrinsics are from explaining the calibrated trajectory.
  State before = state_;
  before.intrinsics.clear();  // the rig's intrinsics, as given
  for (std::size_t c = 0; c < rig_.cameras.size(); ++c) before.cameras[c] = toQuatPose(rig_.cameras[c].T_base_camera);
  for (std::size_t t = 0; t < map_.size(); ++t) before.tags[t] = toQuatPose(map_.tags()[t].T_map_tag);
  std::vector<double> sq_before(n_cameras, 0.0), sq_after(n_cameras, 0.0);
  std::vector<int> used(n_cameras, 0);
  for (int oi : sel.active) {
    const Observation& o = obs_[oi];
    const double b = std::min(observationRms(rig_, map_, before, o), 1000.0);
    const double a = observationRms(rig_, map_, state_, o);
    sq_before[o.camera] += b * b;
    sq_after[o.camera] += a * a;
    ++used[o.camera];
  }
  result_.pixel_sigma_px = pixel_sigma_px_;

  ExtrinsicCovariance cov;
  IntrinsicsCovariance intrinsics_cov;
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
    // The honest part (calibration_uncertainty.cc): what the per-corner
    // independent noise of the formal covariance cannot show.
    if (!result_.intrinsics.empty())
      intrinsics_cov = computeIntrinsicsCovariance(problem, &state_, std::max(1, options_.num_threads));
    if (cov.computed) {
      has_bootstrap_ = bootstrapCovariance(sel, &bootstrap_cov_);
      has_intrinsics_ = intrinsicsCovariance(sel, &intrinsics_cov_);
    }
  }
  if (!result_.intrinsics.empty()) fillIntrinsics(intrinsics_cov, has_bootstrap_, bootstrap_intrinsics_cov_);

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
      if (used[c] + rejected[c] == 0) {
        // It saw no mapped tag at all: nothing to calibrate it from.
        result_.warnings.push_back(
            "camera " + cc.name +
            ": not observable: no sighting of a mapped tag in the whole log; left at its initial extrinsics. Check "
            "that it looks at the tags (pitched at the ceiling or the floor? tags too small for it at the distances "
            "driven?) and that its name in rig.yaml is the one in the sightings, then drive so that it sees tags "
            "(nearer them, turning on the spot where it faces them), or hold it fixed at a measured mount (--fix)");
      } else {
        result_.warnings.push_back("camera " + cc.name +
                                   ": not observable from these data (no usable sighting shares a frame with a fixed "
                                   "camera, and no odometry): left at its initial extrinsics");
      }
    }
    if (estimated && cov.computed) {
      cc.has_stddev = true;
      // honest var = max(formal, bootstrap) + intrinsics, per DOF
      const Eigen::Matrix<double, 6, 1> formal_var = cov.covariance[c].diagonal();
      Eigen::Matrix<double, 6, 1> var = formal_var;
      cc.formal_stddev = formal_var.cwiseSqrt();
      if (has_bootstrap_) {
        cc.has_bootstrap = true;
        cc.bootstrap_stddev = bootstrap_cov_[c].diagonal().cwiseSqrt();
        var = var.cwiseMax(bootstrap_cov_[c].diagonal());
      }
      if (has_intrinsics_) {
        cc.has_intrinsics = true;
        cc.intrinsics_stddev = intrinsics_cov_[c].diagonal().cwiseSqrt();
        var += intrinsics_cov_[c].diagonal();
      }
      cc.stddev = var.cwiseSqrt();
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
      const Eigen::Matrix<double, 6, 1> sd = cov.with_weak_prior[c].diagonal().cwiseSqrt();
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
    const bool none_fixed = std::find(fixed_.begin(), fixed_.end(), true) == fixed_.end();
    if (none_fixed && cc.has_stddev && cc.observable &&
        std::max(cc.stddev[0], cc.stddev[1]) > options_.drive_hint_stddev_m) {
      std::ostringstream msg;
      msg.precision(2);
      msg << std::fixed << "camera " << cc.name << ": with no camera fixed its position on the robot is known to "
          << cc.stddev[0] * 1e3 << " / " << cc.stddev[1] * 1e3
          << " mm (1 sigma, x / y): few turns on the spot in view of tags; turn on the spot a few times where "
             "tags are seen, or hold a camera fixed (--fix)";
      result_.warnings.push_back(msg.str());
    }
    if (cc.has_stddev && cc.observable &&
        (cc.stddev.head<3>().maxCoeff() > options_.precision_hint_stddev_m ||
         cc.stddev.tail<3>().maxCoeff() > options_.precision_hint_stddev_rad)) {
      std::ostringstream msg;
      msg.precision(2);
      msg << std::fixed << "camera " << cc.name << ": known to " << cc.stddev.head<3>().maxCoeff() * 1e3 << " mm / "
          << cc.stddev.tail<3>().maxCoeff() * 180.0 / M_PI << " deg only (largest 1 sigma) from " << cc.sightings_used
          << " sightings: 3 sigma exceeds a rig's 3 mm / 0.1 deg, too few or too far; record more of it (longer, "
          << "nearer the tags" << (none_fixed ? ", turning on the spot in view of them" : "") << ")";
      result_.warnings.push_back(msg.str());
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
  result_.odometry_noise = options_.odometryNoise();
  result_.solve_time_s = std::chrono::duration<double>(Clock::now() - start_).count();
}

}  // namespace visualloc::calib
