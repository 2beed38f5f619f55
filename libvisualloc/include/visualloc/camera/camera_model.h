// A pinhole camera with plumb_bob or equidistant distortion (camera/distortion.h).
//
// Frames: points are in the camera's optical frame (z forward, x right,
// y down), metres. Pixels: the centre of pixel (0,0) is at (0,0), as in
// OpenCV and ROS CameraInfo. Image size in pixels.
#pragma once

#include <string>
#include <vector>

#include <Eigen/Core>

#include "visualloc/camera/distortion.h"

namespace visualloc {

struct CameraIntrinsics {
  int width_px = 0;
  int height_px = 0;
  double fx = 0, fy = 0, cx = 0, cy = 0;  // pixels
  DistortionModel model = DistortionModel::kNone;
  std::vector<double> coefficients;  // distortionCoefficientCount(model) values
};

// Parses "plumb_bob" / "equidistant" / "none" (also "fisheye" as an alias of
// equidistant, "radtan" of plumb_bob); returns false on an unknown name.
bool parseDistortionModel(const std::string& name, DistortionModel* model);
std::string distortionModelName(DistortionModel m);

class CameraModel {
 public:
  CameraModel() = default;
  // Throws InputError (no file) when the intrinsics are unusable: non-positive
  // size or focal length, wrong coefficient count, non-finite values.
  explicit CameraModel(const CameraIntrinsics& intrinsics);

  const CameraIntrinsics& intrinsics() const { return k_; }
  int width() const { return k_.width_px; }
  int height() const { return k_.height_px; }

  // Projects p_cam [m] to pixels. Returns false (and leaves px untouched) when
  // the point is not in front of the camera (z <= 1e-6 m). J_px_p, if given,
  // receives d(px)/d(p_cam) (2x3). Points outside the image still project.
  bool project(const Eigen::Vector3d& p_cam, Eigen::Vector2d* px,
               Eigen::Matrix<double, 2, 3>* J_px_p = nullptr) const;

  // Templated projection for Ceres autodiff: p_cam[3] -> px[2]. The caller
  // guarantees p_cam[2] > 0.
  template <typename T>
  void projectT(const T* p_cam, T* px) const {
    const T x = p_cam[0] / p_cam[2];
    const T y = p_cam[1] / p_cam[2];
    T xd, yd;
    distortNormalized(k_.model, k_.coefficients.data(), x, y, &xd, &yd);
    px[0] = T(k_.fx) * xd + T(k_.cx);
    px[1] = T(k_.fy) * yd + T(k_.cy);
  }

  // Removes the distortion of a pixel: returns undistorted normalized
  // coordinates (X/Z, Y/Z). Uses OpenCV (undistortPoints / fisheye::undistortPoints).
  Eigen::Vector2d undistortToNormalized(const Eigen::Vector2d& px) const;
  std::vector<Eigen::Vector2d> undistortToNormalized(const std::vector<Eigen::Vector2d>& px) const;

  // True if px lies in the image, at least margin_px from its border.
  bool inImage(const Eigen::Vector2d& px, double margin_px = 0.0) const;

  // Unit ray in the optical frame through the given pixel.
  Eigen::Vector3d rayThroughPixel(const Eigen::Vector2d& px) const;

 private:
  CameraIntrinsics k_;
};

}  // namespace visualloc
