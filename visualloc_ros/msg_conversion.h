// Conversions between the core's types and ROS messages: the one place for
// each ambiguity the two sides could disagree on.
//  - quaternion order: ROS messages store (x, y, z, w) as named fields; the
//    core converts through quaternionFromXyzw / quaternionToXyzw only;
//  - covariance order: ROS PoseWithCovariance is (x, y, z, rot_x, rot_y,
//    rot_z), row-major, translation first; the core's Cov6 uses the same order
//    (core/covariance.h), and planar (x, y, yaw) covariances go through
//    planarToCov6 / cov6ToPlanar;
//  - camera intrinsics: CameraInfo K is row-major 3x3 like rig.yaml's
//    camera_matrix; D follows distortion_model ("plumb_bob": k1 k2 p1 p2 k3,
//    "equidistant": k1..k4), pixel centres at integer coordinates on both sides.
#pragma once

#include <string>

#include <boost/array.hpp>
#include <geometry_msgs/Pose.h>
#include <geometry_msgs/Transform.h>
#include <sensor_msgs/CameraInfo.h>

#include "visualloc/ImageDetections.h"
#include "visualloc/camera/camera_model.h"
#include "visualloc/core/covariance.h"
#include "visualloc/core/transform.h"
#include "visualloc/localizer/localizer.h"

namespace visualloc_ros {

geometry_msgs::Pose toRosPose(const visualloc::Pose3& T);
geometry_msgs::Transform toRosTransform(const visualloc::Pose3& T);
// The quaternion is normalized; returns false (out untouched) when a value is
// not finite or the quaternion is (near) zero.
bool fromRosPose(const geometry_msgs::Pose& msg, visualloc::Pose3* out);
bool fromRosTransform(const geometry_msgs::Transform& msg, visualloc::Pose3* out);

// A planar (x, y, yaw) covariance as a ROS 6x6 row-major covariance; z, roll
// and pitch, which the planar robot does not estimate, get
// `unobserved_variance` on the diagonal (never zero: consumers such as
// robot_localization invert it).
boost::array<double, 36> toRosCovariance(const visualloc::Cov3& planar,
                                         double unobserved_variance = 1e-6);
visualloc::Cov3 planarFromRosCovariance(const boost::array<double, 36>& cov);

// The per-image report of the localizer as a message (header and camera set
// by the caller).
visualloc::ImageDetections toRosDetections(const visualloc::ImageReport& report);

// CameraInfo -> intrinsics. Returns false with a reason in *error when the
// message cannot be represented (unknown distortion model, wrong number of
// coefficients, zero size or focal length, binning or ROI in use).
bool fromRosCameraInfo(const sensor_msgs::CameraInfo& info, visualloc::CameraIntrinsics* out,
                       std::string* error);
// Intrinsics -> CameraInfo (R = identity, P = [K | 0]: a monocular camera).
sensor_msgs::CameraInfo toRosCameraInfo(const visualloc::CameraIntrinsics& k);

}  // namespace visualloc_ros
