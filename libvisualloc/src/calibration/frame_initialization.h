// Internal: frames of the calibration and their initial poses, and the
// odometry increments between them.
#pragma once

#include <optional>
#include <vector>

#include "calibration/calibration_state.h"
#include "visualloc/calibration/extrinsic_calibration.h"
#include "visualloc/core/sighting.h"
#include "visualloc/core/stamped_pose.h"

namespace visualloc::calib {

// Groups observations into frames: sorted by stamp, an observation joins the
// current frame when its stamp is within tolerance_ns of the frame's first
// stamp. Sets Observation::frame; frames come out in stamp order.
std::vector<Frame> groupIntoFrames(const std::vector<Sighting>& sightings,
                                   std::vector<Observation>* observations, TimeNs tolerance_ns);

// Initial T_map_base of a frame from the per-tag poses (both IPPE solutions
// of each tag, pose/tag_pose.h), chained
// T_map_tag * inv(T_camera_tag) * inv(T_base_camera) through the current
// extrinsics and map. When the frame holds sightings of a camera in
// `trusted` (the fixed ones), only those propose and score; otherwise each
// camera proposes and scores on its own sightings (its extrinsic error then
// cancels). The candidate with the lowest RMS over its scoring sightings
// (each capped at cap_px, so one bad tag does not veto) wins; the other
// cameras' sightings break near-ties (up to 2 px), e.g. between the two
// IPPE poses of a lone far tag. Returns the
// pose, writes that RMS and the scoring observations (`pool`); nullopt when
// no tag gives a pose.
std::optional<Pose3> initialFramePose(const Rig& rig, const TagMap& map, const State& state,
                                      const Frame& frame, const std::vector<Observation>& observations,
                                      const std::vector<bool>& trusted, double cap_px, double* rms_px,
                                      std::vector<int>* pool);

// T_map_base refined on the observations `subset` (indices into
// observations) with the state's extrinsics and map held, under a Cauchy
// loss of scale loss_scale_px on each sighting (a wrong tag barely pulls).
// Returns the start pose unchanged if a corner is behind its camera there.
Pose3 refineFramePose(const Rig& rig, const TagMap& map, const State& state,
                      const std::vector<Observation>& observations, const std::vector<int>& subset,
                      const Pose3& T_map_base, double loss_scale_px);

// The consensus pose of one frame: the per-tag poses of the 6 largest tags of
// `subset` (both IPPE solutions, through the state's extrinsics) refined on the sightings it
// agrees with (RMS <= threshold_px) and scored by the RMS over `subset` with
// each sighting capped at threshold_px: inliers count, an outlier costs the
// cap. Returns the best pose and its score; nullopt if no tag gives a pose.
std::optional<Pose3> consensusFramePose(const Rig& rig, const TagMap& map, const State& state,
                                        const std::vector<Observation>& observations,
                                        const std::vector<int>& subset, double threshold_px, double* score);

// Capped RMS of `subset` with the robot at T_map_base (consensusFramePose's score).
double cappedRms(const Rig& rig, const TagMap& map, const State& state, const std::vector<Observation>& observations,
                 const std::vector<int>& subset, const Pose3& T_map_base, double cap_px);

// T_odom_base at `stamp`, interpolated between the two samples around it;
// nullopt outside the log or across a gap longer than max_gap_ns.
std::optional<Pose3> interpolateOdometry(const std::vector<StampedPose>& odometry, TimeNs stamp,
                                         TimeNs max_gap_ns);

// With odometry and base_link on the floor: replaces the start pose of every
// frame in `frames` (state indices, stamp order) that the odometry covers by
// M * T_odom_base(t), where M = T_map_odom is the median, over the frames
// within +-window_s, of (vision pose) * inv(T_odom_base) in x, y and yaw.
// Single-frame vision poses (a lone far tag) scatter by decimetres, the
// odometry drifts by millimetres over a few seconds: the smoothed starts
// agree with the odometry links, so the joint solve starts consistent. The
// result is planar (z = z_m, no roll or pitch). Returns the frames moved.
int smoothStartWithOdometry(State* state, const std::vector<int>& frames, const std::vector<StampedPose>& odometry,
                            TimeNs max_gap_ns, double window_s, double z_m);

}  // namespace visualloc::calib
