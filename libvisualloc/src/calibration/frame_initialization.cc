#include "calibration/frame_initialization.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>

#include <ceres/ceres.h>

#include "calibration/cost_functions.h"
#include "visualloc/pose/tag_pose.h"

namespace visualloc::calib {

namespace {
constexpr std::size_t kMaxConsensusTags = 6;  // candidates of consensusFramePose: the 6 largest tags
}  // namespace

std::vector<Frame> groupIntoFrames(const std::vector<Sighting>& sightings,
                                   std::vector<Observation>* observations, TimeNs tolerance_ns) {
  std::vector<int> order(observations->size());
  std::iota(order.begin(), order.end(), 0);
  auto stamp = [&](int i) { return sightings[(*observations)[i].sighting].stamp_ns; };
  std::stable_sort(order.begin(), order.end(), [&](int a, int b) { return stamp(a) < stamp(b); });
  std::vector<Frame> frames;
  for (int i : order) {
    const TimeNs t = stamp(i);
    if (frames.empty() || t - frames.back().stamp_ns > tolerance_ns) {
      frames.emplace_back();
      frames.back().stamp_ns = t;
    }
    frames.back().observations.push_back(i);
    (*observations)[i].frame = static_cast<int>(frames.size()) - 1;
  }
  return frames;
}

std::optional<Pose3> initialFramePose(const Rig& rig, const TagMap& map, const State& state,
                                      const Frame& frame, const std::vector<Observation>& observations,
                                      const std::vector<bool>& trusted, double cap_px, double* rms_px,
                                      std::vector<int>* pool) {
  bool has_trusted = false;
  for (int oi : frame.observations) has_trusted = has_trusted || trusted[observations[oi].camera];

  constexpr double kOthersCapPx = 200.0, kTieBreakWeight = 0.01;
  std::optional<Pose3> best;
  double best_score = std::numeric_limits<double>::infinity(), best_others = 0.0;
  for (int oi : frame.observations) {
    const Observation& o = observations[oi];
    if (has_trusted && !trusted[o.camera]) continue;
    const Pose3 T_map_tag = fromQuatPose(state.tags[o.tag]);
    const Pose3 T_base_camera = fromQuatPose(state.cameras[o.camera]);
    for (const TagPoseCandidate& g :
         solveTagPoseCandidates(rig.cameras[o.camera].model, o.corners_px, map.tags()[o.tag].size_m)) {
      const Pose3 T_map_base = T_map_tag * g.T_camera_tag.inverse() * T_base_camera.inverse();
      double sum = 0.0, sum_others = 0.0;
      int count = 0, count_others = 0;
      for (int sj : frame.observations) {
        const Observation& s = observations[sj];
        const bool scores = has_trusted ? trusted[s.camera] : s.camera == o.camera;
        if (scores) {
          const double r = std::min(observationRms(rig, map, state, s, T_map_base), cap_px);
          sum += r * r;
          ++count;
        } else {
          const double r = std::min(observationRms(rig, map, state, s, T_map_base), kOthersCapPx);
          sum_others += r * r;
          ++count_others;
        }
      }
      const double score = std::sqrt(sum / std::max(count, 1));
      // The other cameras (initial extrinsics, maybe centimetres off) only
      // break ties, e.g. between the two IPPE poses of one far tag: at most
      // kTieBreakWeight * kOthersCapPx = 2 px.
      const double others = count_others ? std::sqrt(sum_others / count_others) : 0.0;
      if (score + kTieBreakWeight * others < best_score + kTieBreakWeight * best_others) {
        best_others = others;
        best_score = score;
        best = T_map_base;
        pool->clear();
        for (int sj : frame.observations) {
          const Observation& s = observations[sj];
          if (has_trusted ? trusted[s.camera] : s.camera == o.camera) pool->push_back(sj);
        }
      }
    }
  }
  *rms_px = best_score;
  return best;
}

Pose3 refineFramePose(const Rig& rig, const TagMap& map, const State& state,
                      const std::vector<Observation>& observations, const std::vector<int>& subset,
                      const Pose3& T_map_base, double loss_scale_px) {
  for (int oi : subset)
    if (!std::isfinite(observationRms(rig, map, state, observations[oi], T_map_base))) return T_map_base;
  std::vector<QuatPose> cameras = state.cameras;  // held constant
  FramePose pose = toFramePose(T_map_base);
  ceres::Problem::Options problem_options;
  problem_options.loss_function_ownership = ceres::DO_NOT_TAKE_OWNERSHIP;
  ceres::Problem problem(problem_options);
  ceres::CauchyLoss loss(2.0 * loss_scale_px);  // on a sighting's 8 residuals: |r| = 2 RMS
  for (int oi : subset) {
    const Observation& o = observations[oi];
    const Pose3 T_map_tag = fromQuatPose(state.tags[o.tag]);
    const auto corners_tag = tagCornersInTag(map.tags()[o.tag].size_m);
    std::array<Eigen::Vector3d, 4> corners_map;
    for (int k = 0; k < 4; ++k) corners_map[k] = T_map_tag * corners_tag[k];
    problem.AddResidualBlock(FixedTagCost::Create(&rig.cameras[o.camera].model, corners_map, o.corners_px), &loss,
                             cameras[o.camera].q, cameras[o.camera].t, pose.x);
  }
  for (QuatPose& c : cameras) {
    if (!problem.HasParameterBlock(c.q)) continue;
    problem.SetParameterBlockConstant(c.q);
    problem.SetParameterBlockConstant(c.t);
  }
  ceres::Solver::Options options;
  options.linear_solver_type = ceres::DENSE_QR;
  options.max_num_iterations = 20;
  options.logging_type = ceres::SILENT;
  ceres::Solver::Summary summary;
  ceres::Solve(options, &problem, &summary);
  return summary.IsSolutionUsable() ? fromFramePose(pose) : T_map_base;
}

double cappedRms(const Rig& rig, const TagMap& map, const State& state, const std::vector<Observation>& observations,
                 const std::vector<int>& subset, const Pose3& T_map_base, double cap_px) {
  double sum = 0.0;
  for (int oi : subset) sum += std::pow(std::min(observationRms(rig, map, state, observations[oi], T_map_base), cap_px), 2);
  return subset.empty() ? 0.0 : std::sqrt(sum / subset.size());
}

std::optional<Pose3> consensusFramePose(const Rig& rig, const TagMap& map, const State& state,
                                        const std::vector<Observation>& observations,
                                        const std::vector<int>& subset, double threshold_px, double* score) {
  // Candidates from the largest tags only (their IPPE poses are the best,
  // and a frame of a calibration grid holds dozens).
  std::vector<std::pair<double, int>> by_size;
  for (int oi : subset) {
    const TagCornersPx& c = observations[oi].corners_px;
    by_size.push_back({-((c[0] - c[2]).norm() + (c[1] - c[3]).norm()), oi});
  }
  std::sort(by_size.begin(), by_size.end());
  if (by_size.size() > kMaxConsensusTags) by_size.resize(kMaxConsensusTags);
  std::optional<Pose3> best;
  *score = std::numeric_limits<double>::infinity();
  for (const auto& [neg_size, oi] : by_size) {
    const Observation& o = observations[oi];
    const Pose3 T_map_tag = fromQuatPose(state.tags[o.tag]);
    const Pose3 T_camera_base = fromQuatPose(state.cameras[o.camera]).inverse();
    for (const TagPoseCandidate& g :
         solveTagPoseCandidates(rig.cameras[o.camera].model, o.corners_px, map.tags()[o.tag].size_m)) {
      const Pose3 start = T_map_tag * g.T_camera_tag.inverse() * T_camera_base;
      // Refine on the sightings this pose already agrees with (generously:
      // one tag's pose extrapolates poorly), then on its new inliers.
      Pose3 pose = start;
      for (double gate : {4.0 * threshold_px, threshold_px}) {
        std::vector<int> inliers;
        for (int sj : subset)
          if (observationRms(rig, map, state, observations[sj], pose) <= gate) inliers.push_back(sj);
        if (inliers.empty()) break;
        pose = refineFramePose(rig, map, state, observations, inliers, pose, 0.5 * threshold_px);
      }
      const double s = cappedRms(rig, map, state, observations, subset, pose, threshold_px);
      if (s < *score) {
        *score = s;
        best = pose;
      }
    }
  }
  return best;
}

std::optional<Pose3> interpolateOdometry(const std::vector<StampedPose>& odometry, TimeNs stamp,
                                         TimeNs max_gap_ns) {
  if (odometry.empty() || stamp < odometry.front().stamp_ns || stamp > odometry.back().stamp_ns)
    return std::nullopt;
  const auto it = std::lower_bound(odometry.begin(), odometry.end(), stamp,
                                   [](const StampedPose& p, TimeNs t) { return p.stamp_ns < t; });
  if (it->stamp_ns == stamp) return it->pose;
  const StampedPose& b = *it;
  const StampedPose& a = *(it - 1);
  if (b.stamp_ns - a.stamp_ns > max_gap_ns) return std::nullopt;
  const double s = static_cast<double>(stamp - a.stamp_ns) / static_cast<double>(b.stamp_ns - a.stamp_ns);
  return interpolate(a.pose, b.pose, s);
}

int smoothStartWithOdometry(State* state, const std::vector<int>& frames, const std::vector<StampedPose>& odometry,
                            TimeNs max_gap_ns, double window_s, double z_m) {
  struct Sample {
    int frame;
    TimeNs stamp;
    Pose2 odom;    // T_odom_base
    Pose2 vision;  // T_map_base from the frame's own sightings
  };
  std::vector<Sample> samples;
  for (int f : frames) {
    const Frame& frame = state->frames[f];
    const std::optional<Pose3> odo = interpolateOdometry(odometry, frame.stamp_ns, max_gap_ns);
    if (odo) samples.push_back({f, frame.stamp_ns, toPose2(*odo), toPose2(fromFramePose(frame.pose))});
  }
  auto median = [](std::vector<double>* v) {
    std::nth_element(v->begin(), v->begin() + v->size() / 2, v->end());
    return (*v)[v->size() / 2];
  };
  const TimeNs window_ns = secondsToNs(window_s);
  std::vector<Pose2> smoothed(samples.size());
  std::size_t lo = 0, hi = 0;
  for (std::size_t i = 0; i < samples.size(); ++i) {
    while (samples[lo].stamp < samples[i].stamp - window_ns) ++lo;
    while (hi < samples.size() && samples[hi].stamp <= samples[i].stamp + window_ns) ++hi;
    // Each neighbour k predicts frame i: its vision pose carried by the
    // odometry step k -> i. Yaw first (median of the predictions, relative
    // to frame i's own), then the positions with each neighbour's heading
    // made consistent with that yaw.
    std::vector<Pose2> steps;
    std::vector<double> dyaw;
    for (std::size_t k = lo; k < hi; ++k) {
      steps.push_back(between(samples[k].odom, samples[i].odom));
      dyaw.push_back(wrapAngle(samples[k].vision.yaw + steps.back().yaw - samples[i].vision.yaw));
    }
    const double yaw = wrapAngle(samples[i].vision.yaw + median(&dyaw));
    std::vector<double> xs, ys;
    for (std::size_t k = lo; k < hi; ++k) {
      const Pose2& step = steps[k - lo];
      const Pose2 predicted = compose(Pose2{samples[k].vision.x, samples[k].vision.y, wrapAngle(yaw - step.yaw)}, step);
      xs.push_back(predicted.x);
      ys.push_back(predicted.y);
    }
    smoothed[i] = Pose2{median(&xs), median(&ys), yaw};
  }
  for (std::size_t i = 0; i < samples.size(); ++i) {
    Pose3 T = toPose3(smoothed[i]);
    T.translation().z() = z_m;
    state->frames[samples[i].frame].pose = toFramePose(T);
  }
  return static_cast<int>(samples.size());
}

}  // namespace visualloc::calib
