// Lens distortion, templated so that Ceres can differentiate through it.
//
// Both models map undistorted normalized coordinates (x, y) = (X/Z, Y/Z) of a
// point in the camera's optical frame (z forward, x right, y down) to
// distorted normalized coordinates; pixels are then u = fx*xd + cx,
// v = fy*yd + cy, with the centre of pixel (0,0) at (0,0) (OpenCV, ROS).
//   plumb_bob  (OpenCV's default model), coefficients k1 k2 p1 p2 [k3]:
//     r2 = x^2+y^2, radial = 1 + k1 r2 + k2 r2^2 + k3 r2^3
//     xd = x radial + 2 p1 x y + p2 (r2 + 2x^2),  yd = y radial + p1 (r2 + 2y^2) + 2 p2 x y
//   equidistant (OpenCV's fisheye model), coefficients k1 k2 k3 k4:
//     r = sqrt(r2), theta = atan(r),
//     theta_d = theta (1 + k1 theta^2 + k2 theta^4 + k3 theta^6 + k4 theta^8)
//     (xd, yd) = (theta_d / r) (x, y)   ((x, y) itself as r -> 0)
#pragma once

#include <cmath>

namespace visualloc {

enum class DistortionModel { kNone, kPlumbBob, kEquidistant };

// Number of coefficients a model takes in this project's files.
inline int distortionCoefficientCount(DistortionModel m) {
  switch (m) {
    case DistortionModel::kNone: return 0;
    case DistortionModel::kPlumbBob: return 5;
    case DistortionModel::kEquidistant: return 4;
  }
  return 0;
}

// coeffs points to distortionCoefficientCount(model) values: constants
// (C = double) or, when the calibration estimates them, Ceres parameters
// (C = T).
template <typename T, typename C>
void distortNormalized(DistortionModel model, const C* coeffs, const T& x, const T& y, T* xd,
                       T* yd) {
  using std::atan;
  using std::sqrt;
  if (model == DistortionModel::kPlumbBob) {
    const C k1 = coeffs[0], k2 = coeffs[1], p1 = coeffs[2], p2 = coeffs[3], k3 = coeffs[4];
    const T r2 = x * x + y * y;
    const T radial = T(1.0) + r2 * (T(k1) + r2 * (T(k2) + r2 * T(k3)));
    *xd = x * radial + T(2.0) * T(p1) * x * y + T(p2) * (r2 + T(2.0) * x * x);
    *yd = y * radial + T(p1) * (r2 + T(2.0) * y * y) + T(2.0) * T(p2) * x * y;
  } else if (model == DistortionModel::kEquidistant) {
    const C k1 = coeffs[0], k2 = coeffs[1], k3 = coeffs[2], k4 = coeffs[3];
    const T r2 = x * x + y * y;
    if (r2 < T(1e-16)) {  // on the axis the model is the identity (limit r -> 0)
      *xd = x;
      *yd = y;
      return;
    }
    const T r = sqrt(r2);
    const T th = atan(r);
    const T th2 = th * th;
    const T th_d = th * (T(1.0) + th2 * (T(k1) + th2 * (T(k2) + th2 * (T(k3) + th2 * T(k4)))));
    const T scale = th_d / r;
    *xd = x * scale;
    *yd = y * scale;
  } else {
    *xd = x;
    *yd = y;
  }
}

}  // namespace visualloc
