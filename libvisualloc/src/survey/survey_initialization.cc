#include "survey/survey_initialization.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <optional>

#include "calibration/frame_initialization.h"
#include "visualloc/pose/tag_pose.h"

namespace visualloc::survey {

double edgePx(const TagCornersPx& c) {
  double e = 0.0;
  for (int k = 0; k < 4; ++k) e += (c[(k + 1) % 4] - c[k]).norm();
  return 0.25 * e;
}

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
constexpr double kCloserFactor = 1.5;      // a sighting this much larger re-places its tag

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
                            TimeNs max_gap_ns, TimeNs replace_within_ns, bool planar, double planar_z_m,
                            State* state) {
  InitResult init;
  init.frame_posed.assign(state->frames.size(), false);
  init.tag_placed.assign(map.size(), false);
  std::vector<std::vector<int>> history(map.size());  // a tag's first sightings in posed frames
  const std::vector<bool> all_trusted(rig.cameras.size(), true);
  bool any_posed = false;
  std::vector<int> placer(map.size(), -1);     // the frame that placed each tag
  std::vector<double> placed_edge(map.size(), 0.0);  // the mean edge [px] of the sighting that placed it
  std::vector<TimeNs> first_ns(map.size(), 0);       // the stamp of the frame that first placed it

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

      // With odometry, frames follow it alone from the frame before: from
      // one frame to the next it drifts by millimetres, while a frame posed
      // on the few (often far, lone) tags in view is off by centimetres and
      // degrees, and each such error would be handed on to the tags placed
      // from it. The drift is the solve's to remove (the surveyor's growing
      // windows). Without it (or across a gap), the best per-tag pose of the
      // placed tags, refined on them; the very first frame is the origin.
      std::optional<Pose3> best;
      if (!odometry.empty() && last_posed >= 0) {
        const auto a = calib::interpolateOdometry(odometry, state->frames[last_posed].stamp_ns, max_gap_ns);
        const auto b = calib::interpolateOdometry(odometry, frame.stamp_ns, max_gap_ns);
        if (a && b) best = fromFramePose(state->frames[last_posed].pose) * a->inverse() * *b;
      }
      if (!best && !placed.observations.empty()) {
        double rms = 0.0;
        std::vector<int> pool;
        const std::optional<Pose3> v = calib::initialFramePose(rig, map, *state, placed, observations, all_trusted,
                                                               kScoreCapPx, &rms, &pool);
        if (v) best = calib::refineFramePose(rig, map, *state, observations, placed.observations, *v, kRefineLossPx);
      }
      if (!best && !any_posed) best = Pose3::Identity();
      if (!best) continue;
      if (planar) {
        // base_link on the floor: a lone tag tilts a frame's pose slightly,
        // and the odometry would carry the tilt on to every tag after it.
        Pose3 flat = toPose3(toPose2(*best));
        flat.translation().z() = planar_z_m;
        best = flat;
      }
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
          placer[o.tag] = static_cast<int>(f);
          placed_edge[o.tag] = edgePx(o.corners_px);
          first_ns[o.tag] = frame.stamp_ns;
          h.push_back(oi);
          continue;
        }
        // A closer view places a tag better than the far one that placed
        // it, when it comes soon after: random world 3's tag 15, placed at
        // t = 0 from a 55 px view, was put 4 m off by a 180 px view at t =
        // 120 s through a frame carried by metres of raw odometry drift,
        // and the first window (0-40 s, 273 sightings of it) never recovered.
        const double edge = edgePx(o.corners_px);
        if (edge >= kCloserFactor * placed_edge[o.tag] && frame.stamp_ns - first_ns[o.tag] <= replace_within_ns) {
          const std::vector<Pose3> c = tagCandidates(rig, map, *state, o);
          if (!c.empty()) {
            state->tags[o.tag] = toQuatPose(c.front());
            placed_edge[o.tag] = edge;
            placer[o.tag] = static_cast<int>(f);
          }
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
