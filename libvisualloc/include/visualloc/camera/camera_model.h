// A pinhole camera with plumb_bob or equidistant distortion (camera/distortion.h).
//
// Frames: points are in the camera's optical frame (z forward, x right,
// y down), metres. Pixels: the centre of pixel (0,0) is at (0,0), as in
// OpenCV and ROS CameraInfo. Image size in pixels.
#pragma once

#include <cmath>
#include <cstddef>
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
  // the point is outside the model's domain (canProject). J_px_p, if given,
  // receives d(px)/d(p_cam) (2x3). Points outside the image still project.
  bool project(const Eigen::Vector3d& p_cam, Eigen::Vector2d* px,
               Eigen::Matrix<double, 2, 3>* J_px_p = nullptr) const;

  // The model's domain: pinhole / plumb_bob need z > 1e-6 m (in front of
  // the camera); equidistant needs the angle theta between the point and
  // the optical axis below maxThetaRad() (up to ~175 deg: a fisheye sees
  // points beside and behind its centre plane). Costs return false (a step
  // Ceres rejects) only outside it.
  template <typename T>
  bool canProjectT(const T* p_cam) const {
    if (k_.model != DistortionModel::kEquidistant) return p_cam[2] > T(1e-6);
    using std::atan2;
    using std::sqrt;
    const T r2 = p_cam[0] * p_cam[0] + p_cam[1] * p_cam[1];
    if (!(r2 + p_cam[2] * p_cam[2] > T(1e-18))) return false;  // the centre itself
    if (!(r2 > T(1e-18))) return p_cam[2] > T(0.0);             // on the axis
    return atan2(sqrt(r2), p_cam[2]) < T(max_theta_rad_);
  }
  bool canProject(const Eigen::Vector3d& p_cam) const { return canProjectT(p_cam.data()); }
  // Largest angle off the optical axis [rad] the model projects: pi/2 for
  // pinhole / plumb_bob, for equidistant where theta_d(theta) stops
  // increasing, at most 175 deg.
  double maxThetaRad() const { return max_theta_rad_; }

  // Templated projection for Ceres autodiff: p_cam[3] -> px[2]. The caller
  // guarantees canProjectT(p_cam). The model's own intrinsics, through
  // projectWithIntrinsics (one implementation).
  template <typename T>
  void projectT(const T* p_cam, T* px) const {
    double intrinsics[kMaxIntrinsics];
    packIntrinsics(k_, intrinsics);
    projectWithIntrinsics(k_.model, intrinsics, p_cam, px);
  }

  // Intrinsics as one array, the order of rig.yaml's intrinsics_sigma:
  // [fx, fy, cx, cy (px), distortion coefficients...]; 4 + the model's
  // coefficient count values, at most kMaxIntrinsics.
  static constexpr int kMaxIntrinsics = 9;
  static void packIntrinsics(const CameraIntrinsics& k, double* out) {
    out[0] = k.fx;
    out[1] = k.fy;
    out[2] = k.cx;
    out[3] = k.cy;
    for (std::size_t i = 0; i < k.coefficients.size(); ++i) out[4 + i] = k.coefficients[i];
  }

  // The projection with the intrinsics given as an array (packIntrinsics
  // order), constants (C = double) or Ceres parameters (C = T: the
  // calibration's --refine-intrinsics). p_cam[3] in the optical frame [m]
  // -> px[2]; the caller guarantees the model's domain (canProjectT).
  // Equidistant is evaluated from the angle theta = atan2(|(x, y)|, z),
  // never through x/z, y/z, so that it holds up to and beyond 90 deg off
  // the axis.
  template <typename T, typename C>
  static void projectWithIntrinsics(DistortionModel model, const C* intrinsics, const T* p_cam, T* px) {
    T xd, yd;
    const C* c = intrinsics + 4;
    if (model == DistortionModel::kEquidistant) {
      using std::atan2;
      using std::sqrt;
      const T r2 = p_cam[0] * p_cam[0] + p_cam[1] * p_cam[1];
      if (!(r2 > T(1e-18) * p_cam[2] * p_cam[2])) {  // on the axis: the identity (limit r -> 0)
        xd = p_cam[0] / p_cam[2];
        yd = p_cam[1] / p_cam[2];
      } else {
        const T r = sqrt(r2);
        const T th = atan2(r, p_cam[2]);
        const T th2 = th * th;
        const T th_d = th * (T(1.0) + th2 * (T(c[0]) + th2 * (T(c[1]) + th2 * (T(c[2]) + th2 * T(c[3])))));
        xd = p_cam[0] * th_d / r;
        yd = p_cam[1] * th_d / r;
      }
    } else {
      const T x = p_cam[0] / p_cam[2];
      const T y = p_cam[1] / p_cam[2];
      distortNormalized(model, c, x, y, &xd, &yd);
    }
    px[0] = T(intrinsics[0]) * xd + T(intrinsics[2]);
    px[1] = T(intrinsics[1]) * yd + T(intrinsics[3]);
  }

  // Removes the distortion of a pixel: returns undistorted normalized
  // coordinates (X/Z, Y/Z). Uses OpenCV (undistortPoints) for plumb_bob; for
  // equidistant the model is inverted here (Newton on theta_d(theta)), and a
  // pixel whose ray is 90 deg or more off the axis (no X/Z exists) gives
  // NaN: use rayThroughPixel there.
  Eigen::Vector2d undistortToNormalized(const Eigen::Vector2d& px) const;
  std::vector<Eigen::Vector2d> undistortToNormalized(const std::vector<Eigen::Vector2d>& px) const;

  // Unit ray in the optical frame through the given pixel; valid for every
  // model over its whole domain (equidistant: beyond 90 deg, z < 0). NaN for
  // an equidistant pixel beyond maxThetaRad().
  Eigen::Vector3d rayThroughPixel(const Eigen::Vector2d& px) const;
  std::vector<Eigen::Vector3d> raysThroughPixels(const std::vector<Eigen::Vector2d>& px) const;

  // True if px lies in the image, at least margin_px from its border.
  bool inImage(const Eigen::Vector2d& px, double margin_px = 0.0) const;

 private:
  CameraIntrinsics k_;
  double max_theta_rad_ = 0.5 * M_PI;
  // Equidistant: theta_d(theta), its derivative, and its inverse (NaN when
  // theta_d is beyond the domain).
  double equidistantThetaD(double theta) const;
  double equidistantSlope(double theta) const;
  double equidistantTheta(double theta_d) const;
};

}  // namespace visualloc
