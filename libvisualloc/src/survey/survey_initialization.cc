#include "survey/survey_initialization.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <optional>

#include "calibration/frame_initialization.h"
#include "visualloc/pose/tag_pose.h"

namespace visualloc::survey {

namespace {

using calib::fromFramePose;
using calib::fromQuatPose;
using calib::Observation;
using calib::State;
using calib::toFramePose;
using calib::toQuatPose;

constexpr double kScoreCapPx = 20.0;       // a sighting's RMS counts at most this when scoring a pose
constexpr double kRefineLossPx = 2.0;      // Cauchy scale of a frame's refinement
constexpr double kReplaceGatePx = 8.0;     // a placed tag that fits a later sighting worse is re-examined
constexpr std::size_t kReplaceWindow = 8;  // from its first sightings only

// T_map_tag candidates of one observation through its frame's pose.
std::vector<Pose3> tagCandidates(const Rig& rig, const TagMap& map, const State& state, const Observation& o) {
  std::vector<Pose3> out;
  const Pose3 T_map_camera = fromFramePose(state.frames[o.frame].pose) * fromQuatPose(state.cameras[o.camera]);
  for (const TagPoseCandidate& g : solveTagPoseCandidates(rig.cameras[o.camera].model, o.corners_px,
                                                          map.tags()[o.tag].size_m))
    out.push_back(T_map_camera * g.T_camera_tag);
  return out;
}

// Median (upper) of the capped RMS of `history` with the tag at T_map_tag.
double tagScore(const Rig& rig, const TagMap& map, State* state, const std::vector<Observation>& observations,
                const std::vector<int>& history, int tag, const Pose3& T_map_tag) {
  const calib::QuatPose saved = state->tags[tag];
  state->tags[tag] = toQuatPose(T_map_tag);
  std::vector<double> r;
  for (int oi : history) r.push_back(std::min(calib::observationRms(rig, map, *state, observations[oi]), 1e3));
  state->tags[tag] = saved;
  std::nth_element(r.begin(), r.begin() + r.size() / 2, r.end());
  return r[r.size() / 2];
}

}  // namespace

InitResult initialiseSurvey(const Rig& rig, const TagMap& map, const std::vector<Observation>& observations,
                            const std::vector<bool>& alive, const std::vector<StampedPose>& odometry,
                            TimeNs max_gap_ns, State* state) {
  InitResult init;
  init.frame_posed.assign(state->frames.size(), false);
  init.tag_placed.assign(map.size(), false);
  std::vector<std::vector<int>> history(map.size());  // a tag's first sightings in posed frames
  const std::vector<bool> all_trusted(rig.cameras.size(), true);
  bool any_posed = false;

  for (int pass = 0; pass < 3; ++pass) {
    bool changed = false;
    int last_posed = -1;
    for (std::size_t f = 0; f < state->frames.size(); ++f) {
      calib::Frame& frame = state->frames[f];
      if (init.frame_posed[f]) {
        last_posed = static_cast<int>(f);
        continue;
      }
      calib::Frame placed;  // the frame's live sightings of placed tags
      placed.stamp_ns = frame.stamp_ns;
      bool has_live = false;
      for (int oi : frame.observations) {
        if (!alive[oi]) continue;
        has_live = true;
        if (init.tag_placed[observations[oi].tag]) placed.observations.push_back(oi);
      }
      if (!has_live) continue;

      // Candidates: the odometry's prediction from the last posed frame, and
      // the best per-tag pose of the placed tags, each refined on them.
      std::vector<Pose3> candidates;
      if (!odometry.empty() && last_posed >= 0) {
        const auto a = calib::interpolateOdometry(odometry, state->frames[last_posed].stamp_ns, max_gap_ns);
        const auto b = calib::interpolateOdometry(odometry, frame.stamp_ns, max_gap_ns);
        if (a && b) candidates.push_back(fromFramePose(state->frames[last_posed].pose) * a->inverse() * *b);
      }
      if (!placed.observations.empty()) {
        double rms = 0.0;
        std::vector<int> pool;
        const std::optional<Pose3> v = calib::initialFramePose(rig, map, *state, placed, observations, all_trusted,
                                                               kScoreCapPx, &rms, &pool);
        if (v) candidates.push_back(*v);
      }
      std::optional<Pose3> best;
      if (placed.observations.empty()) {
        if (!candidates.empty()) best = candidates.front();       // odometry only
        else if (!any_posed) best = Pose3::Identity();            // the first frame: the local origin
      } else {
        double best_score = std::numeric_limits<double>::infinity();
        for (const Pose3& c : candidates) {
          const Pose3 refined =
              calib::refineFramePose(rig, map, *state, observations, placed.observations, c, kRefineLossPx);
          const double s = calib::cappedRms(rig, map, *state, observations, placed.observations, refined, kScoreCapPx);
          if (s < best_score) {
            best_score = s;
            best = refined;
          }
        }
      }
      if (!best) continue;
      frame.pose = toFramePose(*best);
      init.frame_posed[f] = true;
      any_posed = changed = true;
      last_posed = static_cast<int>(f);

      // Tags: new ones placed from this frame, young ones checked against it.
      for (int oi : frame.observations) {
        if (!alive[oi]) continue;
        const Observation& o = observations[oi];
        std::vector<int>& h = history[o.tag];
        if (!init.tag_placed[o.tag]) {
          const std::vector<Pose3> c = tagCandidates(rig, map, *state, o);
          if (c.empty()) continue;
          state->tags[o.tag] = toQuatPose(c.front());  // the lower reprojection error first
          init.tag_placed[o.tag] = true;
          h.push_back(oi);
          continue;
        }
        if (h.size() >= kReplaceWindow || std::find(h.begin(), h.end(), oi) != h.end()) continue;
        h.push_back(oi);
        if (calib::observationRms(rig, map, *state, o) <= kReplaceGatePx) continue;
        // It disagrees: every candidate of its first sightings, scored on all of them.
        const Pose3 current = fromQuatPose(state->tags[o.tag]);
        Pose3 best_tag = current;
        double best_score = tagScore(rig, map, state, observations, h, o.tag, current);
        for (int hj : h)
          for (const Pose3& c : tagCandidates(rig, map, *state, observations[hj])) {
            const double s = tagScore(rig, map, state, observations, h, o.tag, c);
            if (s < best_score - 1e-9) {
              best_score = s;
              best_tag = c;
            }
          }
        if (!best_tag.isApprox(current)) {
          state->tags[o.tag] = toQuatPose(best_tag);
          ++init.replaced;
        }
      }
    }
    if (!changed) break;
  }
  return init;
}

}  // namespace visualloc::survey
