// The measurement: the robot pose T_map_base at one instant from every corner
// of every mapped tag seen, solved jointly.
//
// Maths. The robot is planar: T_map_base = (x, y, yaw) with z = roll = pitch
// = 0 (base_link on the floor). For each observed corner k of tag j in camera c
//   r = pi_c( inv(T_base_c) * inv(T_map_base(x, y, yaw)) * T_map_tag_j * P_k ) - u_jk
// in raw pixels through the camera's distortion model; we minimise
// sum |r|^2 / sigma_px^2 with Ceres (3 parameters). The covariance is
// (J^T J / sigma_px^2)^-1, scaled up by the residual's chi^2 per degree of
// freedom when the fit is worse than the noise model says.
//
// Initialisation and outliers. Each tag gives two IPPE candidates
// (pose/tag_pose.h). Their tag centres are accurate, their rotations are not
// (a few degrees far away, and the two differ by the planar flip). A tag whose
// centre is far off its mapped height is implausible. Robot-pose hypotheses
// come from every pair of tags (yaw from the line between their centres) and
// from each candidate's normal; the hypothesis that puts the most mapped tag
// centres within a range-dependent tolerance wins (ties: nearest the prior);
// tags outside it are rejected (false decodes, moved tags), and after the
// joint solve a tag whose own residual stays high is rejected and the rest
// re-solved.
// A lone tag is solved from both candidates; if both fit about as well and
// land apart, the prior decides and the covariance is inflated to cover both.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "visualloc/camera/rig.h"
#include "visualloc/core/covariance.h"
#include "visualloc/core/tag_geometry.h"
#include "visualloc/core/transform.h"
#include "visualloc/map/tag_map.h"

namespace visualloc {

// One tag seen by one camera: corners in raw pixels.
struct TagObservation {
  int camera_index = 0;  // into Rig::cameras
  std::string family = "tag36h11";
  int tag_id = 0;
  TagCornersPx corners_px;
};

struct JointPoseOptions {
  double pixel_sigma_px = 0.3;        // corner noise, 1 sigma (libapriltag at 640x480: ~0.2-0.3 px)
  double max_height_error_m = 0.25;   // tag centre height vs map (+5 % of range), plausibility
  double consensus_tol_m = 0.2;       // a tag agrees with a hypothesis within this...
  double consensus_tol_per_m = 0.05;  // ...plus this per metre of range
  double max_tag_rms_px = 3.0;        // a tag whose residual RMS exceeds this (and 4 sigma) is rejected
  double ambiguity_chi2 = 9.0;        // lone tag: fits within this chi^2 of the best are indistinguishable
  double max_range_m = 15.0;          // tags farther than this from the camera are not used
};

enum class TagVerdict { kUsed, kNotInMap, kNoPose, kImplausible, kOutlierCluster, kHighResidual, kTooFar };
const char* tagVerdictName(TagVerdict v);

struct TagUse {
  int observation_index = 0;
  TagVerdict verdict = TagVerdict::kUsed;
  double residual_rms_px = 0.0;   // at the joint optimum (for rejected tags: of its own best candidate)
  double distance_m = 0.0;        // camera to tag
  Pose3 T_camera_tag = Pose3::Identity();  // the candidate used (or best), for display
};

struct JointPoseResult {
  bool valid = false;
  Pose2 T_map_base;               // planar robot pose
  Cov3 covariance = Cov3::Identity();  // (x, y, yaw), m^2 and rad^2
  int tags_used = 0;
  bool ambiguous = false;         // a lone tag whose flip could not be ruled out
  double rms_px = 0.0;            // over the used corners
  std::vector<TagUse> tags;       // one per observation, same order
};

// prior: the predicted robot pose (and its covariance) used to choose among
// ambiguous candidates; std::nullopt when lost.
JointPoseResult solveJointPose(const TagMap& map, const Rig& rig,
                               const std::vector<TagObservation>& observations,
                               const std::optional<std::pair<Pose2, Cov3>>& prior,
                               const JointPoseOptions& options = {});

}  // namespace visualloc
