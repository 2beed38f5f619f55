// Extrinsic calibration of the rig from logged tag sightings (Ceres).
//
// The maths. Unknowns: T_base_camera of every camera that is not held fixed,
// one robot pose T_map_base per frame, with odometry its systematic errors,
// and with refine_map the tag poses T_map_tag. A frame is the set of
// sightings with the same stamp (cameras that are not synchronised give one
// frame per stamp). For corner k of a tag seen by camera c in frame f:
//   p_camera = inv(T_base_camera_c) * inv(T_map_base_f) * T_map_tag * corner_k
//   r = project_c(p_camera) - observed_px            (RAW pixels, 2 values)
// through the camera's own distortion model, under a robust loss (Huber or
// Cauchy, scale in px) on each sighting's four corners together, weighted by
// 1 / sigma_px^2, sigma_px the corner noise estimated from the inliers'
// residuals (so that pixels, odometry and priors weigh what they are worth).
// With odometry (T_odom_base), frames i -> j are tied by the increment
// D = inv(T_odom_base(t_i)) * T_odom_base(t_j) (interpolated at the stamps),
// corrected step by step (the odometry's own samples) for its scale, yaw
// drift and yaw scale (estimated; a yaw error made turning on the spot turns
// what is driven after it):
//   r = sqrt_info * Log(inv(D_corrected) * inv(T_map_base_i) * T_map_base_j)
// with the covariance of a random walk (CalibrationOptions: variance linear
// in distance and angle, per odometry step) propagated through the steps
// (odometry_links.h); sideways small: wheels do not slide.
// A planar prior (base_link on the floor) adds per frame
// r = (z - z0, R02, R12) / sigma: what makes the height, roll and pitch of the
// cameras observable for a robot that only drives on the floor. With
// refine_map each tag has a prior around its surveyed pose.
//
// What the data determine: the cameras' poses relative to each other come
// from the sightings; where base_link sits among them comes from a fixed
// camera, or else from the odometry (its centre of rotation: x from the
// sideways constraint in turns, y from turns too: exactly from turns on
// the spot, where the origin stays put; from arcs only as well as the
// odometry measures the distance driven in them) and the floor (height,
// roll, pitch). Without odometry a camera is calibrated only
// through frames it shares with a fixed camera.
//
// Start: frames from the best per-tag IPPE pose of the fixed (or each
// frame's own) camera, refined per frame; with odometry, each camera's
// extrinsic from its own motion against the odometry (hand-eye) and the
// frames smoothed along the odometry. Outlier rounds restart a frame from
// its consensus pose when a wrong tag has dragged it.
//
// Gauge: the map fixes the world frame (with refine_map, the priors on the
// surveyed tag poses do, or one tag held fixed). The base frame is fixed by a
// camera held fixed, or by odometry / the planar prior; without any of these
// the problem has no unique answer and calibrateExtrinsics throws InputError.
//
// Frames: pixels with the centre of pixel (0,0) at (0,0); transforms T_a_b
// map b into a; covariances ordered (x, y, z, rot_x, rot_y, rot_z) with the
// rotation a small rotation about the BASE frame's axes (core/covariance.h).
#pragma once

#include <cmath>
#include <functional>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "visualloc/camera/rig.h"
#include "visualloc/core/odometry_noise.h"
#include "visualloc/core/sighting.h"
#include "visualloc/core/stamped_pose.h"
#include "visualloc/core/time.h"
#include "visualloc/core/transform.h"
#include "visualloc/map/tag_map.h"

namespace visualloc {

enum class RobustLoss { kHuber, kCauchy, kNone };
// "huber" / "cauchy" / "none"; false on an unknown name.
bool parseRobustLoss(const std::string& name, RobustLoss* loss);

// When to add the planar prior: kAuto = when odometry is given.
enum class PlanarPrior { kAuto, kOn, kOff };

// One line of progress while solving (for a CLI to print).
struct CalibrationProgress {
  std::string stage;      // "initial rig", "solve", "re-solve", "covariance"
  int iteration = 0;      // Ceres iteration within the stage
  double cost = 0.0;      // Ceres cost (robustified, 0.5 * sum r^2)
  double elapsed_s = 0.0;
  std::string message;    // free text for non-iteration events
};

struct CalibrationOptions {
  std::vector<std::string> fixed_cameras;  // held at their rig values (names must exist)
  bool refine_map = false;                 // also refine the tag poses (a survey)
  // refine_map: the surveyed map is a measurement, each tag pose with these
  // standard deviations (the priors also fix the world gauge). With either
  // <= 0 there is no prior and the most-seen tag is held fixed instead.
  double map_prior_sigma_m = 0.05;
  double map_prior_sigma_rad = 0.05;
  RobustLoss loss = RobustLoss::kHuber;
  // Robust loss scale [px], on each sighting's RMS corner error (a sighting's
  // 8 residuals form one robustified block).
  double loss_scale_px = 1.0;

  // Frames: sightings whose stamps lie within this of a frame's first stamp
  // join it (0 = equal stamps only).
  TimeNs frame_tolerance_ns = 0;
  // A frame is initialised from its best per-tag pose (IPPE); it is dropped
  // when even that reprojects worse than this (RMS over the frame, px).
  double max_initial_rms_px = 20.0;
  // Fewer usable frames than this is an error (too few to calibrate).
  int min_frames = 3;

  // Outliers: after a solve, sightings whose RMS corner residual exceeds
  // max(outlier_min_px, outlier_k * median inlier RMS) are set aside (worst
  // first: in each frame those at least half as bad as its worst), earlier
  // outliers that fit again are readmitted, and the problem is solved again;
  // up to outlier_rounds times while the set changes.
  double outlier_min_px = 3.0;
  double outlier_k = 5.0;
  int outlier_rounds = 4;

  // Odometry noise (used when odometry is given), the random walk of
  // core/odometry_noise.h (the model the EKF and the simulator use): the
  // VARIANCE of an increment grows linearly with the distance travelled
  // |t| [m] and the angle turned |a| [rad] (wheel odometry integrates
  // independent encoder errors), so each standard deviation is
  //   forward  sqrt(min_sigma_m^2 + sigma_per_sqrt_m^2 |t| + sigma_m_per_sqrt_rad^2 |a|)
  //   sideways sqrt(min_lateral_sigma_m^2 + lateral_sigma_per_sqrt_m^2 |t|)
  //   rotation sqrt(min_sigma_rad^2 + sigma_rad_per_sqrt_rad^2 |a|
  //                 + sigma_rad_per_sqrt_m^2 |t|)
  // These are a start, not trusted: with estimate_odometry_noise the
  // calibration scales them (and the floors) to what its odometry residuals
  // show and solves again (CalibrationResult::odometry_noise).
  // The floors stand for the interpolation between odometry samples and
  // stamp jitter; they are per increment (frame to frame), so they must stay
  // small: n increments add up to sqrt(n) floors. The systematic errors
  // (scale, yaw drift, yaw scale) are not noise: they are estimated (below).
  // Odometry is interpolated at the frame stamps; an increment across a gap
  // between odometry samples longer than max_odometry_gap_s (or outside the
  // log) is not used.
  double odom_sigma_per_sqrt_m = OdometryNoiseModel{}.distance_m_per_sqrt_m;          // a1 [m / sqrt(m)]
  double odom_sigma_m_per_sqrt_rad = OdometryNoiseModel{}.distance_m_per_sqrt_rad;    // a2 [m / sqrt(rad)]
  double odom_sigma_rad_per_sqrt_rad = OdometryNoiseModel{}.heading_rad_per_sqrt_rad;  // a3 [rad / sqrt(rad)]
  double odom_sigma_rad_per_sqrt_m = OdometryNoiseModel{}.heading_rad_per_sqrt_m;      // a4 [rad / sqrt(m)]
  double odom_min_sigma_m = 0.0002;        // forward floor
  // Sideways (and up): a wheeled base does not slide, so the lateral motion
  // it reports is ~exact; this is what places base_link's origin (the
  // centre of rotation) forward/back among the cameras.
  double odom_lateral_sigma_per_sqrt_m = 0.001;
  double odom_min_lateral_sigma_m = 0.0001;
  double odom_min_sigma_rad = 0.0002;
  // The four terms above as the shared model.
  OdometryNoiseModel odometryNoise() const {
    return {odom_sigma_per_sqrt_m, odom_sigma_m_per_sqrt_rad, odom_sigma_rad_per_sqrt_rad, odom_sigma_rad_per_sqrt_m};
  }
  // After a solve, estimate the four terms from the odometry residuals over
  // spans of 1 m and 4 m (variance component estimation, each term within
  // odom_noise_max_factor of the larger of its given value and the default;
  // a term the drive does not show keeps its given value; the sideways rate
  // is not estimated) and solve again, twice: as the pixel noise is
  // estimated from the sightings' residuals (calibration_odometry_noise.cc).
  bool estimate_odometry_noise = true;
  double odom_noise_max_factor = 30.0;
  double max_odometry_gap_s = 0.5;
  // Estimate the systematic odometry errors with the extrinsics: translation
  // scale s, yaw drift b [rad/m], yaw scale k (t_C = s t_D, yaw_C = yaw_D +
  // b |t_D| + (k - 1) yaw_D), with weak priors around [1, 0, 1]. Without it a
  // 0.5 % wheel scale error biases the lateral extrinsics by millimetres.
  bool estimate_odometry_bias = true;

  PlanarPrior planar_prior = PlanarPrior::kAuto;
  double planar_z_m = 0.0;        // height of base_link above the map's z = 0 floor
  double planar_sigma_z_m = 0.01;
  double planar_sigma_tilt_rad = 0.01;

  // A weak prior around the initial extrinsics (residual in units of sigma,
  // against the sightings' pixels: ~1e-7 of their weight in any direction
  // they observe) keeps a direction the data leave free at its initial value
  // instead of letting it drift; 0 disables it.
  double extrinsic_prior_sigma_m = 1.0;
  double extrinsic_prior_sigma_rad = 1.0;

  // A camera DOF whose standard deviation exceeds these is reported as not
  // observable from the data.
  double unobservable_stddev_m = 0.02;
  double unobservable_stddev_rad = 0.0175;  // 1 deg
  // With no camera fixed, a camera whose x or y (base frame) standard
  // deviation exceeds this gets a warning that says how to drive: turns on
  // the spot place base_link among the cameras (README).
  double drive_hint_stddev_m = 0.002;
  // An estimated camera whose largest position / rotation standard deviation
  // exceeds these gets a warning that it is not known to what a rig needs
  // (3 sigma: 4.5 mm / 0.15 deg): the data are too few, record more.
  double precision_hint_stddev_m = 0.0015;
  double precision_hint_stddev_rad = 0.05 * M_PI / 180.0;

  // Guards: a solution that explains the sightings worse than the initial
  // rig does (residual RMS after > before, with the frame poses of the
  // solution), whose corner noise estimate exceeds max_pixel_sigma_px (a
  // detector's is 0.1-1 px: the model does not fit the data), or that moves
  // a camera by more than max_camera_move_m / max_camera_move_rad from its
  // initial extrinsics has diverged: CalibrationResult::errors says what
  // to check, and the result must not be used.
  double max_pixel_sigma_px = 3.0;
  double max_camera_move_m = 0.5;
  double max_camera_move_rad = 30.0 * M_PI / 180.0;

  // Honest uncertainty (calibration_uncertainty.cc). The solver's
  // covariance treats every corner as independent noise; real detector
  // errors are correlated within a tag and a frame (blur, lighting, rolling
  // shutter), so it is far too small on real data. With
  // bootstrap_replicates > 0, a frame-block bootstrap: that many replicates
  // draw the used frames with replacement (frame f drawn n times weighs its
  // sightings n times; a frame not drawn keeps only its odometry links and
  // planar prior), each re-solved with Ceres from the solution; the spread
  // of the extrinsics over the replicates is their covariance. Deterministic:
  // replicate b draws with std::mt19937_64(bootstrap_seed + b). Fewer than
  // half the replicates usable: no bootstrap (a warning). The odometry
  // links are not resampled (their noise is estimated from their residuals).
  int bootstrap_replicates = 0;
  // > 0: weight the sightings with this corner noise [px] instead of the
  // one estimated from their residuals (time-offset search: costs of
  // different offsets must be comparable).
  double pixel_sigma_px = 0.0;
  unsigned long long bootstrap_seed = 1;
  // A camera whose rig.yaml gives intrinsics_sigma has that uncertainty
  // propagated into every estimated extrinsic: one re-solve per intrinsic
  // with it moved by its sigma (independent errors, linearised), always on.

  // --refine-intrinsics: these cameras' intrinsics (fx, fy, cx, cy and the
  // distortion coefficients of their model) are estimated with the
  // extrinsics and the frame poses, through the same raw-pixel costs (names
  // must exist in the rig). Empty: intrinsics constant, as rig.yaml gives
  // them. Observability, before solving, from the sightings of the camera
  // (calibration_intrinsics.cc): the fraction of the cells of an 8 x 6 grid
  // over the image holding a corner, and the largest distance of a corner
  // from the principal point as a fraction of the half-diagonal. Fewer
  // cells than intrinsics_min_cells (or fewer sightings than
  // intrinsics_min_sightings), or a half of the image about the principal
  // point (left, right, above, below) holding under intrinsics_min_half of
  // the corners (they do not surround the centre), refuses that camera's intrinsics (held, a warning
  // says what to record); fewer cells than intrinsics_warn_cells warns.
  // Distortion terms the radius reached cannot determine are held at their
  // rig values: k1 needs intrinsics_radius_k1, k2 (equidistant k2) ..._k2,
  // plumb_bob's k3 / equidistant's k3, k4 ..._k3 of the half-diagonal; the
  // tangential p1, p2 need intrinsics_warn_cells.
  std::vector<std::string> refine_intrinsics;
  double intrinsics_min_cells = 0.2;
  double intrinsics_warn_cells = 0.5;
  int intrinsics_min_sightings = 30;
  double intrinsics_min_half = 0.03;
  double intrinsics_radius_k1 = 0.4;
  double intrinsics_radius_k2 = 0.6;
  double intrinsics_radius_k3 = 0.85;
  // After solving: an estimated intrinsic whose standard deviation moves a
  // pixel at the largest radius seen by more than this is reported as not
  // determined (a warning); |correlation| of a focal length with the
  // camera's position along its optical axis above intrinsics_warn_correlation
  // is reported (focal length and distance trade off).
  double intrinsics_undetermined_px = 1.0;
  double intrinsics_warn_correlation = 0.9;
  // Guard: a focal length changed by more than this fraction, or a centre
  // moved by more than this fraction of the image width, is an error.
  double max_intrinsics_change = 0.2;

  int max_iterations = 100;
  int num_threads = 2;
  bool compute_covariance = true;
  std::function<void(const CalibrationProgress&)> progress;  // may be empty
  int progress_every_n_iterations = 5;
};

// A sighting the calibration did not use, and why.
struct RejectedSighting {
  std::size_t index = 0;  // into the sightings given
  TimeNs stamp_ns = 0;
  std::string camera;
  std::string family;
  int tag_id = 0;
  std::string reason;     // e.g. "tag not in the map", "outlier: RMS 7.2 px > 3.0 px"
  double rms_px = 0.0;    // residual RMS when the reason is an outlier, else 0
};

struct CameraCalibration {
  std::string name;
  bool fixed = false;
  bool observable = true;           // false: held at its initial value (see warnings)
  Pose3 T_base_camera_initial = Pose3::Identity();
  Pose3 T_base_camera = Pose3::Identity();
  double dpos_m = 0.0;              // |t_refined - t_initial|
  double drot_rad = 0.0;            // angle of R_initial^T R_refined
  // Standard deviations (x, y, z [m], rot_x, rot_y, rot_z [rad], base frame)
  // from the solver's covariance, the sightings weighted by the corner noise
  // estimated from their residuals. Valid when has_stddev (the covariance
  // could be computed).
  // stddev is the HONEST figure, what warnings and the JSON's std_* use:
  //   var = max(formal var, bootstrap var) + intrinsics var   (per DOF)
  // formal_stddev is the solver's alone (per-corner independent noise).
  bool has_stddev = false;
  Eigen::Matrix<double, 6, 1> stddev = Eigen::Matrix<double, 6, 1>::Zero();
  Eigen::Matrix<double, 6, 1> formal_stddev = Eigen::Matrix<double, 6, 1>::Zero();
  bool has_bootstrap = false;   // bootstrap_stddev valid
  Eigen::Matrix<double, 6, 1> bootstrap_stddev = Eigen::Matrix<double, 6, 1>::Zero();
  bool has_intrinsics = false;  // intrinsics_stddev valid (some camera gave intrinsics_sigma)
  Eigen::Matrix<double, 6, 1> intrinsics_stddev = Eigen::Matrix<double, 6, 1>::Zero();
  int sightings_used = 0;
  int sightings_rejected = 0;
  // RMS corner residual [px] over the used sightings: before = the initial
  // rig (and map) through the calibrated frame poses, i.e. how far the
  // initial extrinsics are from explaining the calibrated trajectory (a
  // sighting behind the camera counts as 1000 px); after = the solution.
  double rms_before_px = 0.0;
  double rms_after_px = 0.0;
};

// One camera's --refine-intrinsics: the coverage that decided it, and the
// estimate. Values in the order fx, fy, cx, cy [px], then the distortion
// coefficients of the model (unitless), as rig.yaml's intrinsics_sigma.
struct IntrinsicsCalibration {
  std::string camera;
  bool refined = false;          // false: refused (refused_reason says why and what to record)
  std::string refused_reason;
  // Coverage of the image by the sightings' corners (before solving).
  int sightings = 0;
  double cell_fraction = 0.0;    // of the 8 x 6 cells of the image holding a corner
  double radius_fraction = 0.0;  // largest corner distance from (cx, cy) / half-diagonal
  double depth_min_m = 0.0, depth_max_m = 0.0;  // tag centre along the optical axis, at the start
  double max_view_angle_deg = 0.0;              // largest angle between a tag's normal and the line of sight
  double min_half_fraction = 0.0;  // of the corners in the emptiest half of the image about (cx, cy)
  std::vector<std::string> names;  // "fx", "fy", "cx", "cy", "k1", ...
  std::vector<double> initial;     // rig.yaml's
  std::vector<double> value;       // the estimate (= initial when held or refused)
  std::vector<bool> held;          // held at rig.yaml's value (the data cannot determine it)
  // Standard deviations: stddev the honest one (max of formal and bootstrap
  // variance), formal the solver's covariance; 0 for held values.
  bool has_stddev = false;
  std::vector<double> stddev, formal_stddev, bootstrap_stddev;
  bool has_bootstrap = false;
  // Correlation of fx (and fy) with the camera's position along its optical
  // axis (base frame): near +-1, focal length and distance trade off.
  double fx_depth_correlation = 0.0, fy_depth_correlation = 0.0;
};

struct CalibrationResult {
  Rig rig;                // the refined rig (intrinsics refined only with refine_intrinsics)
  std::vector<IntrinsicsCalibration> intrinsics;  // one per refine_intrinsics camera, rig order
  TagMap map;             // the refined map when refine_map, else the input map
  std::vector<CameraCalibration> cameras;  // in rig order
  std::vector<RejectedSighting> rejected;
  std::vector<StampedPose> frame_poses;    // T_map_base of every used frame
  std::vector<std::string> warnings;       // observability, dropped cameras, ...

  int frames_total = 0;          // distinct frames in the log
  int frames_used = 0;
  int frames_dropped = 0;        // no usable sighting / no pose could be found
  int frames_uninformative = 0;  // constrain no unknown (e.g. one fixed camera, map fixed)
  int sightings_total = 0;
  int sightings_used = 0;
  int sightings_rejected = 0;
  int sightings_unused = 0;      // valid, but in frames that constrain nothing
  int odometry_links = 0;        // odometry increments used
  // Estimated odometry errors (estimate_odometry_bias): scale, rad/m, yaw scale.
  double odometry_scale = 1.0;
  double odometry_yaw_drift_rad_per_m = 0.0;
  double odometry_yaw_scale = 1.0;
  // The odometry noise the final solve weighted the links with: the
  // options' terms, scaled to the link residuals with estimate_odometry_noise.
  OdometryNoiseModel odometry_noise;
  bool odometry_noise_estimated = false;
  // chi^2 per dof of the odometry links with the noise as given (before the
  // estimate): ~1 when the model was right, >> 1 when it was too confident.
  double odometry_chi2_per_dof = 0.0;
  bool planar_prior = false;
  std::string map_anchor;        // refine_map without priors: the tag held fixed ("tag36h11:5")

  double rms_before_px = 0.0;    // over all used sightings, as per camera
  double rms_after_px = 0.0;
  double pixel_sigma_px = 0.0;   // corner noise estimated from the residuals (weights the sightings)
  int bootstrap_replicates_used = 0;    // replicates whose re-solve was usable
  int bootstrap_replicates_failed = 0;
  int intrinsics_perturbed = 0;         // intrinsic parameters propagated (intrinsics_sigma > 0)
  // Non-empty: the solution diverged (the guards of CalibrationOptions);
  // each entry says what went wrong and what to check. Do not use it.
  std::vector<std::string> errors;
  double final_cost = 0.0;       // Ceres cost of the final solve (0.5 sum of robustified whitened r^2)
  int iterations = 0;            // Ceres iterations, all stages
  bool converged = false;        // last solve reported convergence
  double solve_time_s = 0.0;     // wall time of the whole calibration
};

// Runs the calibration. Sightings of cameras not in the rig, of tags not in
// the map, with non-finite or degenerate corners, duplicates, and outliers
// are rejected and listed, never fatal. Throws InputError when the problem
// cannot be posed: a fixed camera not in the rig, no gauge (no camera fixed,
// no odometry, no planar prior), fewer than min_frames usable frames. A
// solution that diverged is returned with CalibrationResult::errors set.
CalibrationResult calibrateExtrinsics(const TagMap& map, const Rig& rig,
                                      const std::vector<Sighting>& sightings,
                                      const std::vector<StampedPose>& odometry,
                                      const CalibrationOptions& options);

// A markdown report of a result (residuals, changes, standard deviations,
// frames and sightings, rejections, warnings). `title` heads it.
std::string calibrationReportMarkdown(const CalibrationResult& result, const std::string& title);

}  // namespace visualloc
