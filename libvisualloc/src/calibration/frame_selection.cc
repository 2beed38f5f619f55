#include "calibration/frame_selection.h"

#include <numeric>
#include <set>

#include "calibration/frame_initialization.h"
#include "calibration/odometry_links.h"

namespace visualloc::calib {

namespace {

int findRoot(std::vector<int>* parent, int i) {
  while ((*parent)[i] != i) i = (*parent)[i] = (*parent)[(*parent)[i]];
  return i;
}

}  // namespace

FrameSelection selectFrames(const State& state, const std::vector<Observation>& observations,
                            const std::vector<bool>& alive, const std::vector<bool>& fixed,
                            const std::vector<StampedPose>& odometry, bool planar_prior,
                            const CalibrationOptions& options) {
  const std::size_t n_frames = state.frames.size();
  const std::size_t n_cameras = state.cameras.size();
  FrameSelection sel;

  // Frames with live observations, and the odometry links among them.
  std::vector<int> live_frames;
  std::vector<Frame> live;  // stamps only, for the links
  for (std::size_t f = 0; f < n_frames; ++f) {
    bool any = false;
    for (int oi : state.frames[f].observations) any = any || alive[oi];
    if (!any) continue;
    live_frames.push_back(static_cast<int>(f));
    live.emplace_back();
    live.back().stamp_ns = state.frames[f].stamp_ns;
  }
  std::vector<OdometryLink> links = buildOdometryLinks(live, odometry, options);
  std::vector<bool> linked(n_frames, false);
  for (OdometryLink& l : links) {
    l.frame_i = live_frames[l.frame_i];
    l.frame_j = live_frames[l.frame_j];
    linked[l.frame_i] = linked[l.frame_j] = true;
  }

  // Informative frames.
  std::vector<bool> informative(n_frames, false);
  for (int f : live_frames) {
    std::set<int> cameras, tags;
    bool has_free_camera = false;
    for (int oi : state.frames[f].observations) {
      if (!alive[oi]) continue;
      cameras.insert(observations[oi].camera);
      tags.insert(observations[oi].tag);
      has_free_camera = has_free_camera || !fixed[observations[oi].camera];
    }
    if (linked[f] || planar_prior)
      informative[f] = true;
    else
      informative[f] = (cameras.size() >= 2 && has_free_camera) || (options.refine_map && tags.size() >= 2);
  }

  // Observability of the cameras through shared frames (union-find).
  sel.camera_observable.assign(n_cameras, true);
  if (links.empty() && !planar_prior) {
    std::vector<int> parent(n_cameras);
    std::iota(parent.begin(), parent.end(), 0);
    for (int f : live_frames) {
      if (!informative[f]) continue;
      int first = -1;
      for (int oi : state.frames[f].observations) {
        if (!alive[oi]) continue;
        const int c = observations[oi].camera;
        if (first < 0) first = c;
        parent[findRoot(&parent, c)] = findRoot(&parent, first);
      }
    }
    std::vector<bool> anchored_root(n_cameras, false);
    for (std::size_t c = 0; c < n_cameras; ++c)
      if (fixed[c]) anchored_root[findRoot(&parent, static_cast<int>(c))] = true;
    for (std::size_t c = 0; c < n_cameras; ++c)
      sel.camera_observable[c] = anchored_root[findRoot(&parent, static_cast<int>(c))];
    // A frame holding an unobservable camera floats with it: drop it.
    for (int f : live_frames) {
      for (int oi : state.frames[f].observations)
        if (alive[oi] && !sel.camera_observable[observations[oi].camera]) informative[f] = false;
    }
  }

  sel.frame_used.assign(n_frames, false);
  for (int f : live_frames) {
    if (!informative[f]) {
      ++sel.frames_uninformative;
      continue;
    }
    sel.frame_used[f] = true;
    ++sel.frames_used;
    for (int oi : state.frames[f].observations)
      if (alive[oi]) sel.active.push_back(oi);
  }
  for (const OdometryLink& l : links)
    if (sel.frame_used[l.frame_i] && sel.frame_used[l.frame_j]) sel.links.push_back(l);
  return sel;
}

}  // namespace visualloc::calib
