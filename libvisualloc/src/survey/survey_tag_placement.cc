// The survey's placing of single tags: the tail of a window carried by the
// odometry, a tag put in the best of its candidate poses, refined alone,
// re-examined, or dropped when seen too little (Surveyor, survey/surveyor.h).
#include <algorithm>
#include <functional>
#include <cmath>
#include <limits>
#include <vector>

#include "calibration/cost_functions.h"
#include "calibration/frame_initialization.h"
#include "core/ceres_compat.h"
#include "survey/survey_costs.h"
#include "survey/survey_initialization.h"
#include "survey/surveyor.h"
#include "visualloc/pose/tag_pose.h"

namespace visualloc::survey {

// After a window's solve: the frames after end_ns carried by the odometry
// from the last solved frame, and the tags no solved frame sees placed
// from their largest sighting (in the next window when they have one there)
// through those frames.
void Surveyor::seedTail(TimeNs end_ns) {
  const std::vector<int> a = active();
  int last = -1;
  std::vector<bool> solved_tag(work_.size(), false);
  for (int oi : a) {
    last = std::max(last, obs_[oi].frame);
    solved_tag[obs_[oi].tag] = true;
  }
  if (last < 0) return;
  const TimeNs gap = secondsToNs(options_.solver.max_odometry_gap_s);
  const auto odo_last = calib::interpolateOdometry(odometry_, state_.frames[last].stamp_ns, gap);
  if (!odo_last) return;
  // Frame to frame, each odometry step corrected by the systematic errors
  // (scale, yaw drift, yaw scale) the solved windows estimated
  // (correctOdometry, calibration/cost_functions.h): the raw odometry would
  // carry its full yaw drift into the tail (random world 3: -0.183 deg/m,
  // 10 deg over the 55 m before its first loop closes, metres off where the
  // loop closes). Across a gap in the odometry the rest keeps its start.
  Pose3 T_map_base = calib::fromFramePose(state_.frames[last].pose);
  Pose3 odo_prev = *odo_last;
  for (calib::Frame& f : state_.frames) {
    if (f.stamp_ns <= end_ns) continue;
    const auto odo = calib::interpolateOdometry(odometry_, f.stamp_ns, gap);
    if (!odo) break;
    const Pose3 D = odo_prev.inverse() * *odo;
    const double yaw = std::atan2(D.linear()(1, 0), D.linear()(0, 0));
    Eigen::Matrix3d R_C;
    Eigen::Vector3d t_C;
    calib::correctOdometry(state_.odometry_bias, D.linear(), D.translation(), D.translation().norm(), yaw, &R_C, &t_C);
    Pose3 C = Pose3::Identity();
    C.linear() = R_C;
    C.translation() = t_C;
    T_map_base = T_map_base * C;
    odo_prev = *odo;
    f.pose = calib::toFramePose(T_map_base);
  }
  // The largest sighting in the next window (end_ns, end_ns + kWindowS]
  // when the tag has one there, else its largest later one (placed again
  // after the next window anyway): a view further on comes through a frame
  // carried by more odometry drift than the next window starts from (the
  // start's rule, survey_initialization.h; random world 3).
  const TimeNs next_end = end_ns + secondsToNs(kWindowS);
  std::vector<std::vector<std::pair<double, int>>> views(work_.size());  // (mean edge [px], sighting)
  std::vector<bool> in_next(work_.size(), false);
  for (std::size_t oi = 0; oi < obs_.size(); ++oi) {
    const calib::Observation& o = obs_[oi];
    const TimeNs stamp = state_.frames[o.frame].stamp_ns;
    // Pending sightings too: behind their camera at the old start, which
    // placing the tag from the new frames is to fix.
    if (!alive_[oi] || solved_tag[o.tag] || stamp <= end_ns) continue;
    const bool next = stamp <= next_end;
    if (in_next[o.tag] && !next) continue;
    if (next && !in_next[o.tag]) views[o.tag].clear();
    in_next[o.tag] = in_next[o.tag] || next;
    views[o.tag].push_back({edgePx(o.corners_px), static_cast<int>(oi)});
  }
  // The largest view that gives a pose: the very largest is often a tag
  // cut by a fisheye's rim or beyond its field, which gives none (random
  // world 3's tags 6-13: none was ever placed by this, and they kept their
  // start poses from the raw odometry, 65-550 px off).
  for (std::size_t t = 0; t < work_.size(); ++t) {
    std::sort(views[t].begin(), views[t].end(), std::greater<>());
    for (const auto& [e, oi] : views[t]) {
      const calib::Observation& o = obs_[oi];
      const auto c = solveTagPoseCandidates(rig_.cameras[o.camera].model, o.corners_px, work_.tags()[t].size_m);
      if (c.empty()) continue;
      const Pose3 T_map_camera = calib::fromFramePose(state_.frames[o.frame].pose) * rig_.cameras[o.camera].T_base_camera;
      state_.tags[t] = calib::toQuatPose(T_map_camera * c.front().T_camera_tag);
      break;
    }
  }
  // A corner behind its camera cannot enter the problem: it waits
  // (pending_) for a later start that puts it in front.
  for (std::size_t oi = 0; oi < obs_.size(); ++oi)
    if (alive_[oi] && state_.frames[obs_[oi].frame].stamp_ns > end_ns)
      pending_[oi] = !std::isfinite(calib::observationRms(rig_, work_, state_, obs_[oi]));
}

// The pose of tag t that best explains `sightings` (indices into obs_, in
// posed frames): its current pose, or either IPPE candidate of one of its
// largest sightings through that sighting's frame, each refined alone on
// them; the candidate with the lowest score (the mean squared RMS [px^2],
// each sighting's capped at kPlacementScoreCapPx) replaces the current pose when it
// is clearly lower (kClearlyBetter times the current's). A far or grazing
// view's two candidates fit it alike, and a solve does not get from one to
// the other; the other views tell them apart. The lowest candidate, not the
// first one clearly better than the current: random world 1's tag 24 (190
// frames) had its first candidate (median 0.50 px against the current
// 0.72) taken and the other flip (0.42 px, the true one) then refused as
// not 0.8 times 0.50: it stayed 46.6 deg off. Returns whether the tag changed.
bool Surveyor::placeTag(int t, std::vector<int> sightings) {
  constexpr double kClearlyBetter = 0.8;
  const std::vector<int> scoring = scoringSightings(&sightings);
  const calib::QuatPose current = state_.tags[t];
  const double current_score = placementScore(scoring);
  double best = std::numeric_limits<double>::infinity();
  calib::QuatPose best_pose = current;
  forEachCandidate(t, sightings, scoring, [&](double s) {
    if (s < best) {
      best = s;
      best_pose = state_.tags[t];
    }
  });
  const bool change = best < kClearlyBetter * current_score;
  state_.tags[t] = change ? best_pose : current;
  return change;
}

// `sightings` sorted largest first (the tag's mean edge in pixels:
// the nearest, best-resolved views), and the first kScoreViews of them.
std::vector<int> Surveyor::scoringSightings(std::vector<int>* sightings) const {
  std::sort(sightings->begin(), sightings->end(),
            [&](int x, int y) { return edgePx(obs_[x].corners_px) > edgePx(obs_[y].corners_px); });
  return std::vector<int>(sightings->begin(), sightings->begin() + std::min(sightings->size(), kScoreViews));
}

// How well the tag's current pose explains `scoring`: the mean over those
// sightings of their squared RMS [px^2], each capped at kPlacementScoreCapPx (a
// sighting behind its camera counts as the cap).
double Surveyor::placementScore(const std::vector<int>& scoring) const {
  double sum = 0.0;
  for (int oi : scoring) {
    const double r = calib::observationRms(rig_, work_, state_, obs_[oi]);
    sum += std::isfinite(r) ? std::pow(std::min(r, kPlacementScoreCapPx), 2) : kPlacementScoreCapPx * kPlacementScoreCapPx;
  }
  return sum / static_cast<double>(std::max<std::size_t>(scoring.size(), 1));
}

// Each IPPE candidate of the kCandidateViews largest of `sightings` (sorted
// largest first), through its sighting's frame, put in state_.tags[t],
// refined alone on `scoring` (to its own minimum, as the solved pose is at
// its), then `visit(score)`. Leaves state_.tags[t] at the last candidate:
// the caller restores it.
void Surveyor::forEachCandidate(int t, const std::vector<int>& sightings, const std::vector<int>& scoring,
                                const std::function<void(double)>& visit) {
  for (std::size_t k = 0; k < std::min(sightings.size(), kCandidateViews); ++k) {
    const calib::Observation& o = obs_[sightings[k]];
    const Pose3 T_map_camera = calib::fromFramePose(state_.frames[o.frame].pose) * rig_.cameras[o.camera].T_base_camera;
    for (const TagPoseCandidate& c : solveTagPoseCandidates(rig_.cameras[o.camera].model, o.corners_px,
                                                            work_.tags()[t].size_m)) {
      state_.tags[t] = calib::toQuatPose(T_map_camera * c.T_camera_tag);
      refineTag(t, scoring);
      visit(placementScore(scoring));
    }
  }
}

// Tag t's pose refined on `sightings` with the frames and extrinsics held
// (a Cauchy loss: a wrong sighting barely pulls); left as it is when a
// corner is behind its camera or the solve fails.
void Surveyor::refineTag(int t, const std::vector<int>& sightings) {
  for (int oi : sightings)
    if (!std::isfinite(calib::observationRms(rig_, work_, state_, obs_[oi]))) return;
  calib::State held = state_;  // frames held: copies
  calib::QuatPose tag = state_.tags[t];
  ceres::Problem::Options po;
  po.loss_function_ownership = ceres::DO_NOT_TAKE_OWNERSHIP;
  ceres::Problem problem(po);
  ceres::CauchyLoss loss(2.0 * 2.0);  // a sighting's 8 residuals: |r| = 2 RMS; scale 2 px
  for (int oi : sightings) {
    const calib::Observation& o = obs_[oi];
    double* frame = held.frames[o.frame].pose.x;
    problem.AddResidualBlock(SurveyTagCost::Create(&rig_.cameras[o.camera].model, rig_.cameras[o.camera].T_base_camera,
                                                   work_.tags()[t].size_m, o.corners_px),
                             &loss, frame, tag.q, tag.t);
    problem.SetParameterBlockConstant(frame);
  }
  ceres_compat::setEigenQuaternion(&problem, tag.q);
  ceres::Solver::Options options;
  options.linear_solver_type = ceres::DENSE_QR;
  options.max_num_iterations = 15;
  options.logging_type = ceres::SILENT;
  ceres::Solver::Summary summary;
  ceres::Solve(options, &problem, &summary);
  if (summary.IsSolutionUsable()) state_.tags[t] = tag;
}

// `sightings` (indices into obs_) grouped by their work tag.
std::vector<std::vector<int>> Surveyor::sightingsByTag(const std::vector<int>& sightings) const {
  std::vector<std::vector<int>> by_tag(work_.size());
  for (int oi : sightings) by_tag[obs_[oi].tag].push_back(oi);
  return by_tag;
}

// Every tag re-examined against its sightings (placeTag); returns how many changed.
int Surveyor::repairTags() {
  // Outliers too, and tags dropped for want of inlier frames: a tag placed
  // wrong makes its sightings outliers, and a dropped tag is not solved.
  std::vector<std::vector<int>> by_tag(work_.size());
  for (std::size_t oi = 0; oi < obs_.size(); ++oi)
    if (alive_[oi]) by_tag[obs_[oi].tag].push_back(static_cast<int>(oi));
  int changed = 0;
  for (std::size_t t = 0; t < work_.size(); ++t)
    if (!by_tag[t].empty() && placeTag(static_cast<int>(t), by_tag[t])) ++changed;
  return changed;
}

// After a window's solve: the tags its sightings fit badly (median RMS
// over kWindowRepairPx; a placed tag fits at the corner noise, 0.2-0.5 px)
// re-examined on their sightings so far (placeTag), so that a tag stuck in
// the wrong one of its two planar poses is not built on by the windows
// after it. Not enough for random world 3: its tag 14 (41 sightings at
// 0-2 s by camera back2 while the robot turns on the spot) fits at a
// median 7.5 px after the first window and neither candidate fits better;
// its revisit at 111 s then drags the third window (0.64 -> 1.18 px) and
// the survey diverges (README "Surveying the map"). Returns how many changed.
int Surveyor::repairWindowTags() {
  const std::vector<std::vector<int>> by_tag = sightingsByTag(active());
  int changed = 0;
  for (std::size_t t = 0; t < work_.size(); ++t) {
    if (by_tag[t].empty()) continue;
    std::vector<double> r;
    for (int oi : by_tag[t]) r.push_back(calib::observationRms(rig_, work_, state_, obs_[oi]));
    if (median(r) > kWindowRepairPx && placeTag(static_cast<int>(t), by_tag[t])) ++changed;
  }
  return changed;
}

// A tag needs inlier sightings in options_.min_frames frames to be placed.
void Surveyor::dropThinTags() {
  std::vector<std::set<int>> frames(work_.size());
  for (std::size_t oi = 0; oi < obs_.size(); ++oi)
    if (alive_[oi] && !outlier_[oi]) frames[obs_[oi].tag].insert(obs_[oi].frame);
  for (std::size_t t = 0; t < work_.size(); ++t)
    tag_dropped_[t] = static_cast<int>(frames[t].size()) < options_.min_frames;
}

}  // namespace visualloc::survey
