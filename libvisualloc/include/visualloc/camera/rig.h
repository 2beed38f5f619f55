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
  // Optional (rig.yaml `intrinsics_sigma`): standard deviations of the
  // intrinsics in the order fx, fy, cx, cy [px], then the distortion
  // coefficients (unitless), i.e. 4 + the model's coefficient count values,
  // each >= 0. Empty = not known. The calibration propagates it into the
  // extrinsics' uncertainty (calibration/extrinsic_calibration.h).
  std::vector<double> intrinsics_sigma;
  // Offset of this camera's stamps against the odometry clock [s]
  // (rig.yaml `time_offset_s`, default 0; `visualloc calibrate
  // --estimate-time-offset` estimates it):
  //   true capture time (odometry clock) = stamp + time_offset_s
  double time_offset_s = 0.0;
};

// The intrinsic with index k in the intrinsics_sigma order (fx, fy, cx, cy,
// coefficients...) moved by `delta`. Throws InputError when the result is
// not a usable camera (CameraModel).
CameraModel perturbIntrinsic(const CameraModel& model, int k, double delta);

struct Rig {
  std::string base_frame = "base_link";
  std::vector<RigCamera> cameras;

  // Index of the camera called `name`, or -1.
  int indexOf(const std::string& name) const;
  const RigCamera* find(const std::string& name) const;
};

}  // namespace visualloc
