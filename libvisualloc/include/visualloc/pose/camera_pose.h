// The pose of ONE camera in the map from every mapped tag it sees
// in one image (used by `visualloc detect --map`). Free 6-DoF: no rig, no
// floor constraint (pose/joint_pose.h is the robot measurement).
//
// Maths. With T_camera_map = (R, t) the unknown and P_jk the map position of
// corner k of tag j (T_map_tag_j * tagCornerInTag(k)), each observed corner
// u_jk gives the residual
//   r_jk = pi(R * P_jk + t) - u_jk        [raw pixels, full camera model]
// minimised with Ceres (quaternion manifold).
// Consensus, so that a misdetected or moved tag does not drag the others:
// every IPPE candidate of every mapped tag implies a camera pose
// T_map_tag * inv(T_camera_tag); each is refined over all tags with a Cauchy
// loss (scale huber_px), and the tags whose RMS is then below max_tag_rms_px
// agree with it. The hypothesis with the most agreeing tags (ties: lowest
// error) wins, and the final solve (Huber loss) uses its agreeing tags only.
#pragma once

#include <string>
#include <vector>

#include "visualloc/camera/camera_model.h"
#include "visualloc/core/tag_geometry.h"
#include "visualloc/core/transform.h"
#include "visualloc/map/tag_map.h"

namespace visualloc {

struct CameraTagObservation {
  std::string family = "tag36h11";
  int tag_id = 0;
  TagCornersPx corners_px;  // raw pixels, our convention
};

struct CameraPoseOptions {
  double huber_px = 2.0;        // scale of the robust losses [px]
  double max_tag_rms_px = 3.0;  // a tag agrees with a pose when its RMS is below this
  int max_iterations = 50;
};

struct CameraPoseResult {
  bool valid = false;           // false: no mapped tag with a usable pose
  Pose3 T_map_camera = Pose3::Identity();
  double rms_px = 0.0;          // over the corners used, at the optimum
  int tags_used = 0;            // mapped tags whose corners entered the final solve
  std::vector<int> used;        // their indices into the observations (the other
                                // mapped tags disagreed: moved, or misdetected)
};

// Observations of tags not in the map are ignored (not an error).
CameraPoseResult solveCameraPose(const CameraModel& camera, const TagMap& map,
                                 const std::vector<CameraTagObservation>& observations,
                                 const CameraPoseOptions& options = {});

}  // namespace visualloc
