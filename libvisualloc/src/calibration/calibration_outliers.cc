// Outlier rounds and the corner noise of an extrinsic calibration (calibrator.h).
#include <algorithm>
#include <cmath>
#include <sstream>

#include "calibration/calibrator.h"
#include "calibration/frame_initialization.h"

namespace visualloc::calib {

// One round of the outlier test at the current solution. Sightings above
// the threshold become outliers worst first: in each frame, only those at
// least half as bad as its worst inlier (one wrong tag drags its frame's
// pose, and with it the frame's good tags, above the threshold). Outliers
// of earlier rounds that now fit are readmitted. Returns whether the set
// changed.
bool Calibrator::updateOutliers(const FrameSelection& sel) {
  std::vector<double> inlier_rms;
  std::vector<double> worst_in_frame(state_.frames.size(), 0.0);
  outlier_rms_.resize(obs_.size(), 0.0);  // outliers in frames no longer used keep their last value
  for (std::size_t f = 0; f < state_.frames.size(); ++f) {
    if (!sel.frame_used[f]) continue;
    for (int oi : state_.frames[f].observations) {
      if (!alive_[oi]) continue;
      outlier_rms_[oi] = observationRms(rig_, map_, state_, obs_[oi]);
      if (outlier_[oi]) continue;
      inlier_rms.push_back(outlier_rms_[oi]);
      worst_in_frame[f] = std::max(worst_in_frame[f], outlier_rms_[oi]);
    }
  }
  if (inlier_rms.empty()) return false;
  std::nth_element(inlier_rms.begin(), inlier_rms.begin() + inlier_rms.size() / 2, inlier_rms.end());
  outlier_threshold_px_ = std::max(options_.outlier_min_px, options_.outlier_k * inlier_rms[inlier_rms.size() / 2]);
  // A frame with a sighting above the threshold may have been dragged there
  // by one wrong tag (often the nearest, most influential one): its pose is
  // replaced by the frame's consensus pose if that fits better, so that the
  // test below blames the right sighting.
  int added = 0, readmitted = 0, restarted = 0;
  for (std::size_t f = 0; f < state_.frames.size(); ++f) {
    if (!sel.frame_used[f]) continue;
    std::vector<int> live;  // outliers included: they may be readmitted
    double worst = 0.0;
    for (int oi : state_.frames[f].observations) {
      if (!alive_[oi]) continue;
      live.push_back(oi);
      worst = std::max(worst, outlier_rms_[oi]);
    }
    if (worst <= outlier_threshold_px_) continue;
    const Pose3 current = fromFramePose(state_.frames[f].pose);
    double score = 0.0;
    const std::optional<Pose3> pose = consensusFramePose(rig_, map_, state_, obs_, live, outlier_threshold_px_, &score);
    if (!pose || !(score < cappedRms(rig_, map_, state_, obs_, live, current, outlier_threshold_px_) - 1e-9)) continue;
    bool in_front = true;
    for (int oi : live) in_front = in_front && std::isfinite(observationRms(rig_, map_, state_, obs_[oi], *pose));
    if (!in_front) continue;  // the problem cannot hold a sighting behind its camera
    state_.frames[f].pose = toFramePose(*pose);
    ++restarted;
    worst_in_frame[f] = 0.0;
    for (int oi : live) {
      outlier_rms_[oi] = observationRms(rig_, map_, state_, obs_[oi]);
      if (!outlier_[oi]) worst_in_frame[f] = std::max(worst_in_frame[f], outlier_rms_[oi]);
    }
  }
  for (std::size_t f = 0; f < state_.frames.size(); ++f) {
    if (!sel.frame_used[f]) continue;
    for (int oi : state_.frames[f].observations) {
      if (!alive_[oi]) continue;
      const double r = outlier_rms_[oi];
      if (outlier_[oi] && r <= outlier_threshold_px_) {
        outlier_[oi] = false;
        ++readmitted;
      } else if (!outlier_[oi] && r > outlier_threshold_px_ && r >= 0.5 * worst_in_frame[f]) {
        outlier_[oi] = true;
        ++added;
      }
    }
  }
  if (added + readmitted > 0)
    say(std::to_string(added) + " sightings set aside as outliers, " + std::to_string(readmitted) +
        " readmitted (threshold " + std::to_string(outlier_threshold_px_).substr(0, 5) + " px); " +
        std::to_string(restarted) + " frames restarted");
  return added + readmitted > 0;
}

// Corner noise [px per coordinate] from the residuals of the used sightings:
// sqrt(sum |e|^2 / (2 corners - n)), n the parameters the pixels absorb: 6 per
// free frame, 3 per frame tied by odometry (its height, roll and pitch are
// the planar prior's, the rest largely the odometry's), 6 per estimated camera.
double Calibrator::estimatePixelSigma(const FrameSelection& sel) const {
  double sum = 0.0;
  std::vector<bool> linked(state_.frames.size(), false);
  for (const OdometryLink& l : sel.links) linked[l.frame_i] = linked[l.frame_j] = true;
  for (int oi : sel.active) sum += 4.0 * std::pow(observationRms(rig_, map_, state_, obs_[oi]), 2);
  int n = 0;
  for (std::size_t f = 0; f < state_.frames.size(); ++f)
    if (sel.frame_used[f]) n += linked[f] ? 3 : 6;
  for (std::size_t c = 0; c < rig_.cameras.size(); ++c) n += (!fixed_[c] && observable_[c]) ? 6 : 0;
  const double dof = std::max(8.0 * sel.active.size() - n, 1.0 * sel.active.size());
  return std::max(std::sqrt(sum / dof), kMinPixelSigmaPx);
}

}  // namespace visualloc::calib
