// The cameras on the robot: intrinsics and extrinsics T_base_camera (the
// camera's optical frame in base_link).
#pragma once

#include <string>
#include <vector>

#include "visualloc/camera/camera_model.h"
#include "visualloc/core/transform.h"

namespace visualloc {

struct RigCamera {
  std::string name;
  CameraModel model;
  Pose3 T_base_camera = Pose3::Identity();
};

struct Rig {
  std::string base_frame = "base_link";
  std::vector<RigCamera> cameras;

  // Index of the camera called `name`, or -1.
  int indexOf(const std::string& name) const;
  const RigCamera* find(const std::string& name) const;
};

}  // namespace visualloc
