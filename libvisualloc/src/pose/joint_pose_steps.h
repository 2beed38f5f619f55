// Internal: the named steps of solveJointPose (visualloc/pose/joint_pose.h),
// in the order it runs them:
//   1. prepareObservations   per tag: IPPE candidates, plausibility, the
//                            robot-pose hypotheses each candidate implies
//                            (joint_pose_hypotheses.cc)
//   2. findConsensus         the hypothesis most tags agree with
//                            (joint_pose_hypotheses.cc)
//   3. refine                the Ceres solve over (x, y, yaw) and its
//                            covariance (joint_pose_refine.cc); used by
//      trackingFastPath      one solve with the prior while tracking,
//      refineDroppingOutliers the joint solve, worst tag dropped while one
//                            disagrees,
//      resolveLoneTag        a lone tag's flip ambiguity,
//      relinearizeAtPrior    the equivalent measurement at the MAP point
//                            (joint_pose.cc).
// Frames: map (the tag map's), base_link (the robot, on the floor: planar
// T_map_base = (x, y, yaw)), each camera's optical frame (T_base_camera of the
// rig). Units: metres, radians, raw (distorted) pixels.
#pragma once

#include <optional>
#include <utility>
#include <vector>

#include "visualloc/camera/rig.h"
#include "visualloc/core/covariance.h"
#include "visualloc/core/transform.h"
#include "visualloc/map/tag_map.h"
#include "visualloc/pose/joint_pose.h"

namespace visualloc::joint_pose_detail {

// The predicted robot pose and its covariance (x, y, yaw; m^2, rad^2).
using Prior = std::optional<std::pair<Pose2, Cov3>>;

// One robot-pose hypothesis implied by one IPPE candidate of one tag.
struct Hypothesis {
  int obs = 0;               // index into the observations
  Pose2 pose;                // T_map_base it implies
  double rms_px = 0.0;       // the candidate's own reprojection RMS [px]
  Pose3 T_camera_tag;        // the candidate
};

// What step 1 learnt about one observation.
struct ObservationData {
  const MapTag* tag = nullptr;          // null: not in the map
  const RigCamera* camera = nullptr;    // null: camera index out of the rig
  std::vector<Hypothesis> plausible;    // 0..2, best reprojection first; empty: not usable
  Eigen::Vector3d centre_base = Eigen::Vector3d::Zero();  // tag centre seen in base_link [m]
  Eigen::Vector3d centre_map = Eigen::Vector3d::Zero();   // tag centre in the map [m]
  double range = 0.0;                                     // camera to tag [m]
};

// Step 1. For each observation: looks its tag up in the map, solves both IPPE
// candidates, rejects it (verdict in `uses[i]`: kNoPose for a bad camera
// index or no candidate, kNotInMap, kTooFar beyond max_range_m, kImplausible
// when its centre is off its mapped height or no candidate gives a yaw) and
// otherwise records the hypotheses its candidates imply. `uses` is resized to
// one TagUse per observation (observation_index, and for a tag with
// candidates the best candidate's T_camera_tag, RMS and distance).
std::vector<ObservationData> prepareObservations(const TagMap& map, const Rig& rig,
                                                 const std::vector<TagObservation>& observations,
                                                 const JointPoseOptions& o, std::vector<TagUse>& uses);

// Step 2's outcome: every hypothesis tried, and the winner with its tags.
struct Consensus {
  std::vector<Pose2> hypotheses;  // empty: no usable tag
  std::size_t best = 0;           // index of the winner in `hypotheses`
  std::vector<int> members;       // observations agreeing with the winner (ascending)
  std::vector<int> usable;        // observations with a plausible hypothesis
};

// Step 2. Hypotheses from every pair of usable tags at least 0.5 m apart
// (yaw from the line between their centres) and from each candidate's normal;
// a tag agrees with a hypothesis when its mapped centre lands within
// consensus_tol_m + consensus_tol_per_m * range (+ 0.1 per metre from the
// robot for single-tag hypotheses, whose yaw is rough). Most agreeing tags
// wins; ties: nearest the prior (Mahalanobis), else the least disagreement.
Consensus findConsensus(const std::vector<ObservationData>& data, const Prior& prior,
                        const JointPoseOptions& o);

// The squared Mahalanobis distance of `p` from the prior (its covariance
// plus 1e-4 on the diagonal); 0 without a prior.
double priorDistance2(const Pose2& p, const Prior& prior);

// Step 3's result: one Ceres fit over (x, y, yaw). When !ok, nothing else in
// it is meaningful.
struct RefineResult {
  bool ok = false;                  // false: Ceres failed, or singular without a prior, or not finite
  Pose2 pose;                       // T_map_base at the optimum
  Cov3 cov = Cov3::Identity();      // of the reprojection residuals alone [m^2, rad^2]
  double cost_px2 = 0.0;            // sum of squared pixel residuals
  Eigen::Matrix3d information = Eigen::Matrix3d::Zero();  // J^T J of the reprojection residuals (scaled)
  int corners = 0;
  std::vector<double> tag_rms_px;   // per member, same order as `members`
};

// Step 3. Ceres: minimises the reprojection error of every corner of the
// `members` over (x, y, yaw), from `start` (20 iterations, dense QR). With
// `prior`, the prior is a residual too (the MAP estimate); the covariance
// returned is still that of the reprojection residuals alone, at the optimum,
// with the noise level pooled from sigma and the residuals
// (reprojectionCovariance).
RefineResult refine(const std::vector<ObservationData>& data, const std::vector<TagObservation>& obs,
                    const std::vector<int>& members, const Pose2& start, const JointPoseOptions& o,
                    const std::pair<Pose2, Cov3>* prior = nullptr);

// The measurement equivalent to a MAP fit with the prior:
// z = x_map + Lm^-1 Lp (x_map - x_prior), R = Lm^-1 (Lm: the tags'
// information, floored at 1e-6 per direction; Lp: the prior's).
RefineResult equivalentMeasurement(const RefineResult& map_fit, const std::pair<Pose2, Cov3>& prior);

}  // namespace visualloc::joint_pose_detail
