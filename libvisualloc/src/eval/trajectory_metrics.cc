#include "visualloc/eval/trajectory_metrics.h"

#include <algorithm>
#include <cmath>

#include "visualloc/core/error.h"

namespace visualloc {

std::optional<Pose3> interpolatePoses(const std::vector<StampedPose>& poses, TimeNs stamp, double max_step_m) {
  if (poses.empty() || stamp < poses.front().stamp_ns || stamp > poses.back().stamp_ns) return std::nullopt;
  auto it = std::lower_bound(poses.begin(), poses.end(), stamp,
                             [](const StampedPose& p, TimeNs t) { return p.stamp_ns < t; });
  if (it->stamp_ns == stamp) return it->pose;
  const StampedPose& b = *it;
  const StampedPose& a = *std::prev(it);
  if ((b.pose.translation() - a.pose.translation()).head<2>().norm() > max_step_m) return std::nullopt;
  const double s = static_cast<double>(stamp - a.stamp_ns) / static_cast<double>(b.stamp_ns - a.stamp_ns);
  return interpolate(a.pose, b.pose, s);
}

std::optional<TimeNs> detectTruthJump(const std::vector<StampedPose>& truth, double step_m) {
  for (std::size_t i = 1; i < truth.size(); ++i)
    if ((truth[i].pose.translation() - truth[i - 1].pose.translation()).head<2>().norm() > step_m)
      return truth[i].stamp_ns;
  return std::nullopt;
}

std::vector<StampedPose> alignOdometryAtStart(const std::vector<StampedPose>& odometry,
                                              const std::vector<StampedPose>& truth) {
  std::vector<StampedPose> out;
  if (truth.empty() || odometry.empty()) return out;
  // The first truth stamp the odometry covers.
  std::optional<Pose3> odo0;
  TimeNs t0 = 0;
  Pose3 truth0 = Pose3::Identity();
  for (const auto& t : truth) {
    odo0 = interpolatePoses(odometry, t.stamp_ns);
    if (odo0) {
      t0 = t.stamp_ns;
      truth0 = t.pose;
      break;
    }
  }
  if (!odo0) return out;
  // Planar alignment: the robot's z, roll and pitch carry no information here.
  const Pose3 T_map_odom = toPose3(toPose2(truth0)) * toPose3(toPose2(*odo0)).inverse();
  for (const auto& o : odometry)
    if (o.stamp_ns >= t0) out.push_back(StampedPose{o.stamp_ns, T_map_odom * o.pose});
  return out;
}

namespace {

// What counts as a jump of the truth: a step longer than step_m and than
// ten times the median step (so that a sparse truth, say 1 Hz at 1 m/s,
// is not taken for a series of jumps).
double jumpStep(const std::vector<StampedPose>& truth, double step_m) {
  std::vector<double> steps;
  for (std::size_t i = 1; i < truth.size(); ++i)
    steps.push_back((truth[i].pose.translation() - truth[i - 1].pose.translation()).head<2>().norm());
  if (steps.empty()) return step_m;
  std::nth_element(steps.begin(), steps.begin() + steps.size() / 2, steps.end());
  return std::max(step_m, 10.0 * steps[steps.size() / 2]);
}

}  // namespace

TrajectoryMetrics evaluateTrajectory(const std::vector<StampedPose>& truth, const std::vector<StampedPose>& estimates,
                                     const EvaluationOptions& opt_in) {
  if (truth.size() < 2) throw InputError("the ground truth needs at least 2 poses");
  EvaluationOptions opt = opt_in;
  opt.jump_step_m = jumpStep(truth, opt_in.jump_step_m);
  TrajectoryMetrics m;
  const TimeNs skip_until = truth.front().stamp_ns + secondsToNs(opt.skip_s);
  double sum_p2 = 0.0, sum_p = 0.0, sum_y2 = 0.0;
  for (const auto& e : estimates) {
    if (e.stamp_ns < skip_until) {
      ++m.n_unmatched;
      continue;
    }
    const auto T = interpolatePoses(truth, e.stamp_ns, opt.jump_step_m);
    if (!T) {
      ++m.n_unmatched;
      continue;
    }
    PoseError err;
    err.stamp_ns = e.stamp_ns;
    err.position_m = (e.pose.translation() - T->translation()).head<2>().norm();
    err.yaw_rad = wrapAngle(yawOf(e.pose.linear()) - yawOf(T->linear()));
    sum_p2 += err.position_m * err.position_m;
    sum_p += err.position_m;
    sum_y2 += err.yaw_rad * err.yaw_rad;
    if (err.position_m > m.pos_max_m || m.errors.empty()) {
      m.pos_max_m = err.position_m;
      m.pos_max_stamp_ns = err.stamp_ns;
    }
    m.yaw_max_deg = std::max(m.yaw_max_deg, std::fabs(err.yaw_rad) * 180.0 / M_PI);
    m.errors.push_back(err);
  }
  m.n = m.errors.size();
  if (m.n == 0)
    throw InputError("no estimate falls within the ground truth's time span (" + std::to_string(estimates.size()) +
                     " estimates, truth " + std::to_string(truth.front().stamp_ns) + " .. " +
                     std::to_string(truth.back().stamp_ns) + " ns)");
  m.pos_rmse_m = std::sqrt(sum_p2 / m.n);
  m.pos_mean_m = sum_p / m.n;
  m.yaw_rmse_deg = std::sqrt(sum_y2 / m.n) * 180.0 / M_PI;

  if (opt.jump_at_ns) {
    m.jump_ns = opt.jump_at_ns;
    m.jump_source = "given";
  } else if (const auto j = detectTruthJump(truth, opt.jump_step_m)) {
    m.jump_ns = j;
    m.jump_source = "truth";
  } else if (m.errors.front().position_m > opt.bad_start_error_m) {
    m.jump_ns = m.errors.front().stamp_ns;
    m.jump_source = "start";
  }
  if (m.jump_ns) {
    const TimeNs hold = secondsToNs(opt.converge_hold_s);
    // The first run of errors under the threshold that lasts hold_s (or
    // reaches the end of the data) after the jump.
    std::optional<TimeNs> candidate;
    for (std::size_t i = 0; i < m.errors.size(); ++i) {
      const PoseError& e = m.errors[i];
      if (e.stamp_ns < *m.jump_ns) continue;
      if (e.position_m >= opt.converge_threshold_m) {
        candidate.reset();
        continue;
      }
      if (!candidate) candidate = e.stamp_ns;
      if (e.stamp_ns - *candidate >= hold) break;  // held long enough
    }
    if (candidate) m.converge_s = nsToSeconds(*candidate - *m.jump_ns);
  }
  return m;
}

}  // namespace visualloc
