// Pose of one tag in one camera: both solutions of the planar problem.
//
// A square seen by a camera has, in general, two poses that explain its
// corners almost equally well (the planar ambiguity); which one is right
// is decided later (pose/joint_pose.h) from the prior and the other tags.
// The corners are undistorted through the camera model and solved with
// OpenCV's solvePnPGeneric(SOLVEPNP_IPPE_SQUARE).
#pragma once

#include <vector>

#include "visualloc/camera/camera_model.h"
#include "visualloc/core/tag_geometry.h"
#include "visualloc/core/transform.h"

namespace visualloc {

struct TagPoseCandidate {
  Pose3 T_camera_tag = Pose3::Identity();  // tag frame in the camera's optical frame
  double reprojection_rms_px = 0.0;        // through the full camera model, raw pixels
};

// Up to two candidates, best (lowest reprojection error) first; empty if the
// corners are degenerate (collinear, not finite) or the solve fails.
// Candidates that put a corner behind the camera are dropped. Throws
// InputError when tag_size_m is not finite and > 0.
std::vector<TagPoseCandidate> solveTagPoseCandidates(const CameraModel& camera,
                                                     const TagCornersPx& corners_px,
                                                     double tag_size_m);

// RMS reprojection error [px] of a tag pose against observed corners:
// sqrt(mean over the 4 corners of |projected - observed|^2), through the full
// camera model; +infinity if a corner is behind the camera.
double tagReprojectionRms(const CameraModel& camera, const Pose3& T_camera_tag,
                          const TagCornersPx& corners_px, double tag_size_m);

}  // namespace visualloc
