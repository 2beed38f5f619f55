// How far estimates are from the ground truth.
//
// Each estimate (T_map_base at its stamp) is compared with the truth
// interpolated at that stamp (linear in position, slerp in rotation). The
// robot is planar: the position error is the distance in the map's x-y
// plane [m], the yaw error the wrapped difference of headings [rad].
// Estimates outside the truth's time span, or between two truth samples
// that are a jump apart (a kidnap), are not matched (counted apart).
//
// A jump: the time from which an estimator has to find the robot again: a
// kidnap (a step of the truth between consecutive samples longer than
// jump_step_m and ten times the median step), a bad start (the first matched error above bad_start_error_m),
// or a stamp given by the caller. The convergence time is from the jump to
// the first estimate after which the error stays under
// converge_threshold_m for converge_hold_s (or to the end of the data).
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "visualloc/core/stamped_pose.h"
#include "visualloc/core/time.h"
#include "visualloc/core/transform.h"

namespace visualloc {

struct EvaluationOptions {
  double skip_s = 0.0;  // ignore estimates in the first skip_s seconds after the truth starts
  std::optional<TimeNs> jump_at_ns;  // a known jump; when absent it is detected
  double converge_threshold_m = 0.10;
  double converge_hold_s = 1.0;
  double jump_step_m = 0.5;        // a truth step longer than this (and 10 x the median step) is a jump
  double bad_start_error_m = 1.0;  // a first error above this is a bad start
};

struct PoseError {
  TimeNs stamp_ns = 0;
  double position_m = 0.0;
  double yaw_rad = 0.0;  // estimate minus truth, wrapped to (-pi, pi]
};

struct TrajectoryMetrics {
  std::size_t n = 0;            // matched estimates
  std::size_t n_unmatched = 0;  // outside the truth, at a jump, or skipped
  double pos_rmse_m = 0.0;
  double pos_mean_m = 0.0;
  double pos_max_m = 0.0;
  TimeNs pos_max_stamp_ns = 0;
  double yaw_rmse_deg = 0.0;
  double yaw_max_deg = 0.0;
  std::optional<TimeNs> jump_ns;
  std::string jump_source;          // "given", "truth" (a kidnap), "start" (a bad start)
  std::optional<double> converge_s;  // set when there is a jump and the error came back down
  std::vector<PoseError> errors;    // one per matched estimate, by stamp
};

// Throws InputError when truth has fewer than 2 poses or no estimate can
// be matched. Both lists must be sorted by stamp (the CSV reader checks it).
TrajectoryMetrics evaluateTrajectory(const std::vector<StampedPose>& truth,
                                     const std::vector<StampedPose>& estimates,
                                     const EvaluationOptions& options = {});

// The truth at `stamp_ns`, or nothing outside its span or between two
// samples more than max_step_m apart.
std::optional<Pose3> interpolatePoses(const std::vector<StampedPose>& poses, TimeNs stamp_ns,
                                      double max_step_m = 1e300);

// The first stamp at which the truth steps more than step_m from the
// previous sample, if any.
std::optional<TimeNs> detectTruthJump(const std::vector<StampedPose>& truth, double step_m);

// Odometry (T_odom_base) expressed in the map so that it starts on the
// truth: T_map_base_odo(t) = T_map_base(t0) inv(T_odom_base(t0)) T_odom_base(t),
// t0 the first truth stamp (odometry interpolated there). Empty when they
// do not overlap.
std::vector<StampedPose> alignOdometryAtStart(const std::vector<StampedPose>& odometry,
                                              const std::vector<StampedPose>& truth);

}  // namespace visualloc
