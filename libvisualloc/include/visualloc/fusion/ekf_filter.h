// The default fusion (mode `ekf`): an extended Kalman filter on the planar
// robot pose (x, y, yaw) in the map, driven by wheel odometry.
//
// Motion model. Between odometry samples the robot moves by the increment
// d = inv(T_odom_base(t0)) * T_odom_base(t1) = (dx, dy, dyaw) in its own
// frame; x(t1) = x(t0) (+) d, with the random walk of core/odometry_noise.h:
// variances var_trans = a_tt^2 |d| + a_tr^2 |dyaw| (the a_tt part along the
// increment's chord only: a wheeled base does not slide sideways; the a_tr
// part and the floor in every direction) and var_rot = a_rr^2 |dyaw| +
// a_rt^2 |d|, plus a small floor per second (so covariance grows even when
// standing). The
// odometry's scale, turn-scale and yaw-drift errors are states too (random
// walks), corrected out of each increment before it is applied.
// Measurement. z = (x, y, yaw) from pose/joint_pose.h with its covariance R;
// H = I. Innovation nu = z (-) x (yaw wrapped), S = P + R,
// d2 = nu^T S^-1 nu; the update is applied only if d2 < gate_chi2 (3 dof).
// Delayed measurements. Images arrive late and out of order: the filter keeps
// a short, time-ordered history of odometry samples and measurements; a
// measurement older than the newest odometry is inserted at its stamp and
// everything after it is replayed. Measurements older than the history are
// dropped (counted).
// Relocalization. When `reloc_count` consecutive gated-out measurements, each
// from >= 2 agreeing tags, agree with each other (after odometry) within
// reloc_radius_m / reloc_angle_rad, the filter re-initialises from the newest;
// a lone tag never moves it that way. A lost filter (no initial pose)
// initialises from the first measurement with >= 2 tags.
// Doubt. A gated-out measurement (lone or multi-tag) says the prediction may
// be wrong (kidnapped, wrong start; or only a moved tag, a false decode):
// for doubt_s of robot time after it, inDoubt() is true and the localizer
// searches whole frames instead of the predicted regions (a prediction that
// is wrong looks where the tags are not, and the several-tag measurements
// that relocalize come late: kidnapped seed 1 from images, 0.53 s from two
// tags in view to back under 10 cm, 0.20 s with it). A relocalization or an
// operator's pose ends the doubt.
#pragma once

#include <deque>
#include <optional>

#include "visualloc/core/covariance.h"
#include "visualloc/core/odometry_noise.h"
#include "visualloc/core/time.h"
#include "visualloc/core/transform.h"

namespace visualloc {

struct EkfOptions {
  // The odometry's random walk, the four terms of core/odometry_noise.h
  // under the names the node reads (config/visualloc.yaml, ekf/a_*), with
  // its defaults (a warehouse AGV's wheel odometry); its systematic errors
  // are states (below).
  double a_tt = OdometryNoiseModel{}.distance_m_per_sqrt_m;     // a1: m per sqrt(m travelled) (1 sigma)
  double a_tr = OdometryNoiseModel{}.distance_m_per_sqrt_rad;   // a2: m per sqrt(rad turned)
  double a_rr = OdometryNoiseModel{}.heading_rad_per_sqrt_rad;  // a3: rad per sqrt(rad turned)
  double a_rt = OdometryNoiseModel{}.heading_rad_per_sqrt_m;    // a4: rad per sqrt(m travelled)
  OdometryNoiseModel odometryNoise() const { return {a_tt, a_tr, a_rr, a_rt}; }
  double floor_trans_m_per_sqrt_s = 0.0005;
  double floor_rot_rad_per_sqrt_s = 0.0001;
  double gate_chi2 = 16.27;   // 3 dof, 99.9 %
  // A lone tag constrains the pose weakly and non-linearly: it is used only
  // once the filter is this sure of its position (1 sigma, m); before that,
  // like a lost filter, only several agreeing tags move it.
  double lone_tag_max_sigma_m = 0.25;
  // Before that, use a lone tag whose planar flip was ruled out when it
  // passes the gate against the covariance scaled down to
  // lone_tag_max_sigma_m (PlanarMeasurement::unambiguous): halls with sparse
  // or small tags and fisheye rigs may offer lone tags only (randomized
  // worlds 1, 5, 6, 13, 21: 0.2-0.6 m RMSE without, 10-18 mm with). On by
  // default since the localizer publishes a fix only once it is sure
  // (LocalizerOptions::first_fix_max_sigma_m): what cost the false_positives
  // scenario's start 3.7 -> 22.6 cm was the fix of a lone tag published at
  // once (now 4.1 cm).
  bool lone_tags_while_unsure = true;
  int reloc_count = 3;
  double reloc_radius_m = 0.3;
  double reloc_angle_rad = 0.1;
  double doubt_s = 0.5;       // robot time after a gated measurement during which inDoubt() [s]
  double history_s = 3.0;     // how late a measurement may arrive
  double init_sigma_m = 1.0;  // covariance given to an operator's initial pose
  double init_sigma_rad = 0.35;
  // Online odometry calibration: wheel scale, turn scale and yaw drift are
  // states, learnt where tags are dense and used where they are sparse.
  bool estimate_odometry_errors = true;
  double scale_sigma = 0.02;        // prior 1 sigma of the distance scale error
  double turn_sigma = 0.03;         // ... of the turn scale error
  // ... of the yaw drift, rad per m: 0.17 deg/m, no narrower than the
  // spread of real AGVs' drift (the randomized worlds draw +-0.25 deg/m,
  // a std of 0.14 deg/m; issue #13's hall ~0.2 deg/m). At 0.002 (0.11
  // deg/m) a 0.25 deg/m drift was 2.2 sigma out and learnt slowly: gaps
  // between tags right after the first fix turned it into yaw error
  // (world 6's fisheye rig, yaw RMSE 0.146 -> 0.134 deg).
  double drift_sigma = 0.003;
  double odom_error_walk = 1e-4;    // random walk of each, per sqrt(m) or sqrt(rad)
};

struct PlanarMeasurement {
  TimeNs stamp_ns = 0;
  Pose2 z;
  Cov3 R = Cov3::Identity();
  int tags = 0;           // agreeing tags behind it
  // A lone tag whose planar flip was ruled out (pose/joint_pose.h: not
  // `ambiguous`): usable while the filter is still unsure of its position
  // (sparse halls, small tags and fisheye peripheries may offer lone tags
  // only), if it agrees with the filter as if the filter were sure to
  // lone_tag_max_sigma_m (its covariance scaled down to that for the gate),
  // so that a lone tag cannot move an operator's pose by more than about a
  // metre (a tag moved since the map was made).
  bool unambiguous = false;
};

enum class MeasurementOutcome { kApplied, kGated, kInitialized, kRelocalized, kTooOld, kIgnoredLost };
const char* measurementOutcomeName(MeasurementOutcome o);

using EkfCov = Eigen::Matrix<double, 6, 6>;  // (x, y, yaw, scale, turn, drift)

struct EkfState {
  TimeNs stamp_ns = 0;
  Pose2 x;                    // T_map_base
  Cov3 P = Cov3::Identity();  // covariance of x: (x, y, yaw)
  // The odometry's own errors, estimated along (EkfOptions::estimate_odometry_errors):
  // (distance scale error, turn scale error, yaw drift [rad per m]): the
  // odometry reports ds (1 + scale), dyaw (1 + turn) + drift |ds|.
  Eigen::Vector3d odom_error = Eigen::Vector3d::Zero();
  EkfCov P_full = EkfCov::Identity();  // (x, y, yaw, scale, turn, drift); P is its top-left block
};

class EkfFilter {
 public:
  explicit EkfFilter(const EkfOptions& options = {});

  // Odometry samples must come with increasing stamps (older or equal ones are ignored
  // and counted). T_odom_base's z, roll and pitch are ignored.
  void addOdometry(TimeNs stamp_ns, const Pose3& T_odom_base);
  // A measurement at its image stamp (may be older than the newest odometry).
  // mahalanobis2, if given, receives d2 of the innovation (NaN if not computed).
  MeasurementOutcome addMeasurement(const PlanarMeasurement& m, double* mahalanobis2 = nullptr);
  // Sets the pose (operator, rviz "2D Pose Estimate") at a stamp with a covariance.
  void setPose(TimeNs stamp_ns, const Pose2& T_map_base, const Cov3& P);

  bool initialized() const { return initialized_; }
  // The state at the newest odometry stamp (nullopt while lost).
  std::optional<EkfState> current() const;
  // The pose at stamp_ns by the newest state and the odometry between its
  // stamp and stamp_ns (interpolated in the history; before it, held at its
  // start; newer than the newest odometry, extrapolated at the last
  // increment's rate for at most 0.2 s). Nullopt while lost.
  std::optional<Pose2> poseAt(TimeNs stamp_ns) const;
  // The state after the last event stamped <= stamp_ns (an odometry
  // sample's stamp: the state there, with every measurement stamped up to it
  // that has been added so far); nullopt while lost there or when stamp_ns is
  // older than the history (history_s).
  std::optional<EkfState> stateAt(TimeNs stamp_ns) const;
  // The odometry pose at the newest stamp (for T_map_odom).
  std::optional<Pose2> currentOdometry() const;

  int droppedTooOld() const { return dropped_too_old_; }
  int relocalizations() const { return relocalizations_; }
  int rejectedOdometry() const { return rejected_odometry_; }
  int consecutiveGated() const { return static_cast<int>(gated_streak_.size()); }
  // A measurement was gated out within doubt_s before stamp_ns (or after it:
  // another camera's newer image), or several-tag ones are being gated in a
  // row, and no relocalization or operator pose came since (header comment).
  bool inDoubt(TimeNs stamp_ns) const;

 private:
  // One step of the history: an odometry sample, a measurement, or a reset
  // (operator pose, initialisation, relocalization) whose state is fixed.
  struct Event {
    enum Kind { kOdometry, kMeasurement, kReset } kind = kOdometry;
    TimeNs stamp_ns = 0;
    Pose2 odom;                // odometry pose at this stamp (interpolated for non-odometry events)
    PlanarMeasurement meas;    // kMeasurement
    MeasurementOutcome outcome = MeasurementOutcome::kApplied;
    double d2 = 0.0;
    EkfState after;            // filter state after the event
    bool state_valid = false;
  };
  void predict(EkfState* s, const Pose2& odom_from, const Pose2& odom_to, TimeNs t_to) const;
  MeasurementOutcome update(EkfState* s, const PlanarMeasurement& m, double* d2);
  void replayFrom(std::size_t index);
  void trimHistory();
  // A fixed pose with covariance P, keeping the odometry-error estimate of `prev`.
  EkfState resetState(TimeNs stamp_ns, const Pose2& x, const Cov3& P, const EkfState* prev) const;
  std::size_t insertEvent(Event e);
  Pose2 odometryAt(TimeNs t) const;
  TimeNs newestOdometryStamp() const;

  EkfOptions options_;
  std::deque<Event> history_;  // time-ordered
  bool initialized_ = false;
  bool pending_odom_base_ = false;  // a reset arrived before any odometry
  std::deque<std::pair<PlanarMeasurement, Pose2>> gated_streak_;  // gated multi-tag measurements + odometry
  int dropped_too_old_ = 0;
  int rejected_odometry_ = 0;
  int relocalizations_ = 0;
  std::optional<TimeNs> last_gated_ns_;  // stamp of the newest gated measurement (doubt)
};

}  // namespace visualloc
