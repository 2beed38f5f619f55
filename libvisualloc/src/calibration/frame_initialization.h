// Internal: frames of the calibration and their initial poses, and the
// odometry increments between them.
#pragma once

#include <optional>
#include <vector>

#include "calibration/calibration_state.h"
#include "visualloc/calibration/extrinsic_calibration.h"
#include "visualloc/io/csv_files.h"

namespace visualloc::calib {

// Groups observations into frames: sorted by stamp, an observation joins the
// current frame when its stamp is within tolerance_ns of the frame's first
// stamp. Sets Observation::frame; frames come out in stamp order.
std::vector<Frame> groupIntoFrames(const std::vector<Sighting>& sightings,
                                   std::vector<Observation>* observations, TimeNs tolerance_ns);

// Both planar-ambiguity solutions T_camera_tag of one tag (OpenCV IPPE_SQUARE
// on the undistorted corners), best first, with their RMS reprojection error
// in raw pixels; empty when the corners are degenerate or the solve fails.
struct TagPoseGuess {
  Pose3 T_camera_tag = Pose3::Identity();
  double rms_px = 0.0;
};
std::vector<TagPoseGuess> tagPoseGuesses(const CameraModel& camera, const TagCornersPx& corners_px,
                                         double tag_size_m);

// Initial T_map_base of a frame from the per-tag poses, chained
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

// T_odom_base at `stamp`, interpolated between the two samples around it;
// nullopt outside the log or across a gap longer than max_gap_ns.
std::optional<Pose3> interpolateOdometry(const std::vector<StampedPose>& odometry, TimeNs stamp,
                                         TimeNs max_gap_ns);

// Links between consecutive frames (stamp order) whose odometry could be
// interpolated, with the noise of options.
std::vector<OdometryLink> buildOdometryLinks(const std::vector<Frame>& frames,
                                             const std::vector<StampedPose>& odometry,
                                             const CalibrationOptions& options);

}  // namespace visualloc::calib
