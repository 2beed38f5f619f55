#include "visualloc/camera/camera_model.h"

#include <algorithm>
#include <cmath>

#include <ceres/jet.h>
#include <opencv2/calib3d.hpp>

#include "visualloc/core/error.h"

namespace visualloc {

bool parseDistortionModel(const std::string& name, DistortionModel* model) {
  if (name == "plumb_bob" || name == "radtan") {
    *model = DistortionModel::kPlumbBob;
  } else if (name == "equidistant" || name == "fisheye") {
    *model = DistortionModel::kEquidistant;
  } else if (name == "none") {
    *model = DistortionModel::kNone;
  } else {
    return false;
  }
  return true;
}

std::string distortionModelName(DistortionModel m) {
  switch (m) {
    case DistortionModel::kPlumbBob: return "plumb_bob";
    case DistortionModel::kEquidistant: return "equidistant";
    case DistortionModel::kNone: return "none";
  }
  return "none";
}

CameraModel::CameraModel(const CameraIntrinsics& k) : k_(k) {
  if (k_.width_px <= 0 || k_.height_px <= 0)
    throw InputError("camera image size must be positive, got " + std::to_string(k_.width_px) +
                     "x" + std::to_string(k_.height_px));
  if (!(std::isfinite(k_.fx) && std::isfinite(k_.fy) && std::isfinite(k_.cx) && std::isfinite(k_.cy)) ||
      k_.fx <= 0 || k_.fy <= 0)
    throw InputError("camera focal lengths must be finite and positive, principal point finite");
  // plumb_bob may be given with 4 coefficients (k3 = 0), as some tools write it.
  if (k_.model == DistortionModel::kPlumbBob && k_.coefficients.size() == 4) k_.coefficients.push_back(0.0);
  const auto want = static_cast<std::size_t>(distortionCoefficientCount(k_.model));
  if (k_.coefficients.size() != want)
    throw InputError("distortion model " + distortionModelName(k_.model) + " takes " +
                     std::to_string(want) + " coefficients, got " +
                     std::to_string(k_.coefficients.size()));
  for (double c : k_.coefficients)
    if (!std::isfinite(c)) throw InputError("distortion coefficients must be finite");
  if (k_.model == DistortionModel::kEquidistant) {
    // The domain ends where theta_d(theta) stops increasing (beyond it two
    // angles share a pixel), or at 175 deg.
    const double limit = 175.0 * M_PI / 180.0;
    max_theta_rad_ = limit;
    for (double th = 1e-3; th < limit; th += 1e-3)
      if (equidistantSlope(th) <= 1e-3) {
        max_theta_rad_ = th;
        break;
      }
  }
}

double CameraModel::equidistantThetaD(double th) const {
  const double* c = k_.coefficients.data();
  const double t2 = th * th;
  return th * (1.0 + t2 * (c[0] + t2 * (c[1] + t2 * (c[2] + t2 * c[3]))));
}

double CameraModel::equidistantSlope(double th) const {
  const double* c = k_.coefficients.data();
  const double t2 = th * th;
  return 1.0 + t2 * (3.0 * c[0] + t2 * (5.0 * c[1] + t2 * (7.0 * c[2] + t2 * 9.0 * c[3])));
}

double CameraModel::equidistantTheta(double th_d) const {
  // Newton from theta = theta_d (the distortion is mild), kept in the domain.
  double th = std::min(th_d, max_theta_rad_);
  for (int i = 0; i < 30; ++i) {
    const double step = (equidistantThetaD(th) - th_d) / std::max(equidistantSlope(th), 1e-3);
    th = std::clamp(th - step, 0.0, max_theta_rad_);
    if (std::fabs(step) < 1e-13) break;
  }
  return std::fabs(equidistantThetaD(th) - th_d) < 1e-9 ? th : std::nan("");
}

bool CameraModel::project(const Eigen::Vector3d& p, Eigen::Vector2d* px,
                          Eigen::Matrix<double, 2, 3>* J_px_p) const {
  if (!canProject(p)) return false;
  if (J_px_p == nullptr) {
    projectT(p.data(), px->data());
    return true;
  }
  // Exact Jacobian by forward-mode automatic differentiation (ceres::Jet)
  // through the templated model.
  using Jet3 = ceres::Jet<double, 3>;
  const Jet3 pj[3] = {Jet3(p.x(), 0), Jet3(p.y(), 1), Jet3(p.z(), 2)};
  Jet3 out[2];
  projectT(pj, out);
  J_px_p->row(0) = out[0].v.transpose();
  J_px_p->row(1) = out[1].v.transpose();
  *px = Eigen::Vector2d(out[0].a, out[1].a);
  return true;
}

std::vector<Eigen::Vector2d> CameraModel::undistortToNormalized(const std::vector<Eigen::Vector2d>& px) const {
  std::vector<Eigen::Vector2d> out(px.size());
  if (px.empty()) return out;
  std::vector<cv::Point2d> in(px.size()), und;
  for (std::size_t i = 0; i < px.size(); ++i) in[i] = cv::Point2d(px[i].x(), px[i].y());
  const cv::Matx33d K(k_.fx, 0, k_.cx, 0, k_.fy, k_.cy, 0, 0, 1);
  if (k_.model == DistortionModel::kEquidistant) {
    // Not cv::fisheye::undistortPoints: it returns tan(theta) of angles
    // beyond 90 deg (a point mirrored through the centre) instead of failing.
    for (std::size_t i = 0; i < px.size(); ++i) {
      const Eigen::Vector3d ray = rayThroughPixel(px[i]);
      out[i] = ray.z() > 1e-9 ? Eigen::Vector2d(ray.x() / ray.z(), ray.y() / ray.z())
                              : Eigen::Vector2d(std::nan(""), std::nan(""));
    }
    return out;
  } else if (k_.model == DistortionModel::kPlumbBob) {
    cv::undistortPoints(in, und, K, cv::Mat(k_.coefficients), cv::noArray(), cv::noArray(),
                        cv::TermCriteria(cv::TermCriteria::COUNT + cv::TermCriteria::EPS, 20, 1e-10));
  } else {
    cv::undistortPoints(in, und, K, cv::noArray());
  }
  for (std::size_t i = 0; i < px.size(); ++i) out[i] = Eigen::Vector2d(und[i].x, und[i].y);
  return out;
}

Eigen::Vector2d CameraModel::undistortToNormalized(const Eigen::Vector2d& px) const {
  return undistortToNormalized(std::vector<Eigen::Vector2d>{px}).front();
}

bool CameraModel::inImage(const Eigen::Vector2d& px, double margin_px) const {
  // Pixel centres run from 0 to width-1; the image area spans [-0.5, width-0.5).
  return px.x() >= -0.5 + margin_px && px.y() >= -0.5 + margin_px &&
         px.x() < k_.width_px - 0.5 - margin_px && px.y() < k_.height_px - 0.5 - margin_px;
}

Eigen::Vector3d CameraModel::rayThroughPixel(const Eigen::Vector2d& px) const {
  if (k_.model != DistortionModel::kEquidistant) {
    const Eigen::Vector2d n = undistortToNormalized(px);
    return Eigen::Vector3d(n.x(), n.y(), 1.0).normalized();
  }
  // theta_d = |distorted normalized|, theta from it, the ray at theta off
  // the axis in the pixel's direction (valid beyond 90 deg: z < 0).
  const Eigen::Vector2d d((px.x() - k_.cx) / k_.fx, (px.y() - k_.cy) / k_.fy);
  const double th_d = d.norm();
  if (th_d < 1e-12) return Eigen::Vector3d::UnitZ();
  const double th = equidistantTheta(th_d);
  if (!std::isfinite(th)) return Eigen::Vector3d::Constant(std::nan(""));
  const Eigen::Vector2d dir = d / th_d;
  return Eigen::Vector3d(std::sin(th) * dir.x(), std::sin(th) * dir.y(), std::cos(th));
}

std::vector<Eigen::Vector3d> CameraModel::raysThroughPixels(const std::vector<Eigen::Vector2d>& px) const {
  std::vector<Eigen::Vector3d> out(px.size());
  if (k_.model == DistortionModel::kEquidistant) {
    for (std::size_t i = 0; i < px.size(); ++i) out[i] = rayThroughPixel(px[i]);
    return out;
  }
  const std::vector<Eigen::Vector2d> n = undistortToNormalized(px);
  for (std::size_t i = 0; i < px.size(); ++i) out[i] = Eigen::Vector3d(n[i].x(), n[i].y(), 1.0).normalized();
  return out;
}

}  // namespace visualloc
