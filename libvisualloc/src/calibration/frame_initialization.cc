#include "calibration/frame_initialization.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>

#include <opencv2/calib3d.hpp>
#include <opencv2/core.hpp>

namespace visualloc::calib {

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

std::vector<TagPoseGuess> tagPoseGuesses(const CameraModel& camera, const TagCornersPx& corners_px,
                                         double tag_size_m) {
  for (const auto& c : corners_px)
    if (!std::isfinite(c.x()) || !std::isfinite(c.y())) return {};
  // OpenCV's IPPE_SQUARE wants the corners (-,+), (+,+), (+,-), (-,-): our
  // corners k = 3, 2, 1, 0 (core/tag_geometry.h). Solved in normalized
  // coordinates (K = I, no distortion) after undistortion.
  const int kOrder[4] = {3, 2, 1, 0};
  const auto corners_tag = tagCornersInTag(tag_size_m);
  std::vector<Eigen::Vector2d> raw(4);
  for (int i = 0; i < 4; ++i) raw[i] = corners_px[kOrder[i]];
  const std::vector<Eigen::Vector2d> normalized = camera.undistortToNormalized(raw);
  std::vector<cv::Point3d> object(4);
  std::vector<cv::Point2d> image(4);
  for (int i = 0; i < 4; ++i) {
    const Eigen::Vector3d& p = corners_tag[kOrder[i]];
    object[i] = cv::Point3d(p.x(), p.y(), p.z());
    if (!std::isfinite(normalized[i].x()) || !std::isfinite(normalized[i].y())) return {};
    image[i] = cv::Point2d(normalized[i].x(), normalized[i].y());
  }
  std::vector<cv::Mat> rvecs, tvecs;
  int n = 0;
  try {
    n = cv::solvePnPGeneric(object, image, cv::Matx33d::eye(), cv::noArray(), rvecs, tvecs, false,
                            cv::SOLVEPNP_IPPE_SQUARE);
  } catch (const cv::Exception&) {
    return {};  // degenerate corners (e.g. collinear)
  }
  std::vector<TagPoseGuess> out;
  for (int s = 0; s < n; ++s) {
    cv::Mat R;
    cv::Rodrigues(rvecs[s], R);
    Pose3 T = Pose3::Identity();
    for (int r = 0; r < 3; ++r) {
      for (int c = 0; c < 3; ++c) T.linear()(r, c) = R.at<double>(r, c);
      T.translation()[r] = tvecs[s].at<double>(r);
    }
    if (!T.matrix().allFinite() || T.translation().z() <= 0.0) continue;
    double sum = 0.0;
    bool ok = true;
    for (int k = 0; k < 4 && ok; ++k) {
      Eigen::Vector2d px;
      ok = camera.project(T * corners_tag[k], &px);
      if (ok) sum += (px - corners_px[k]).squaredNorm();
    }
    if (ok) out.push_back({T, std::sqrt(sum / 4.0)});
  }
  std::sort(out.begin(), out.end(), [](const TagPoseGuess& a, const TagPoseGuess& b) { return a.rms_px < b.rms_px; });
  return out;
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
    for (const TagPoseGuess& g : tagPoseGuesses(rig.cameras[o.camera].model, o.corners_px, map.tags()[o.tag].size_m)) {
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

std::vector<OdometryLink> buildOdometryLinks(const std::vector<Frame>& frames,
                                             const std::vector<StampedPose>& odometry,
                                             const CalibrationOptions& options) {
  std::vector<OdometryLink> links;
  if (odometry.empty()) return links;
  const TimeNs max_gap_ns = secondsToNs(options.max_odometry_gap_s);
  std::optional<Pose3> previous;
  int previous_frame = -1;
  for (std::size_t f = 0; f < frames.size(); ++f) {
    const std::optional<Pose3> T_odom_base = interpolateOdometry(odometry, frames[f].stamp_ns, max_gap_ns);
    if (!T_odom_base) {
      previous.reset();  // the chain breaks at a gap
      continue;
    }
    if (previous) {
      // Only link across time covered by odometry samples without a gap.
      const TimeNs t0 = frames[previous_frame].stamp_ns, t1 = frames[f].stamp_ns;
      auto first = std::lower_bound(odometry.begin(), odometry.end(), t0,
                                    [](const StampedPose& p, TimeNs t) { return p.stamp_ns < t; });
      bool gap = false;
      TimeNs last = t0;
      for (auto it = first; it != odometry.end() && it->stamp_ns <= t1; ++it) {
        gap = gap || it->stamp_ns - last > max_gap_ns;
        last = it->stamp_ns;
      }
      gap = gap || t1 - last > max_gap_ns;
      if (!gap) {
        OdometryLink l;
        l.frame_i = previous_frame;
        l.frame_j = static_cast<int>(f);
        l.increment = previous->inverse() * *T_odom_base;
        const double dist = l.increment.translation().norm();
        const double angle = Eigen::AngleAxisd(l.increment.linear()).angle();
        l.sigma_m = options.odom_min_sigma_m + options.odom_sigma_per_m * dist;
        l.sigma_rad = options.odom_min_sigma_rad + options.odom_sigma_rad_per_rad * angle +
                      options.odom_sigma_rad_per_m * dist;
        links.push_back(l);
      }
    }
    previous = T_odom_base;
    previous_frame = static_cast<int>(f);
  }
  return links;
}

}  // namespace visualloc::calib
