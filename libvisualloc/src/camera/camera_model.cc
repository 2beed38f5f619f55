#include "visualloc/camera/camera_model.h"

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
}

bool CameraModel::project(const Eigen::Vector3d& p, Eigen::Vector2d* px,
                          Eigen::Matrix<double, 2, 3>* J_px_p) const {
  if (!(p.z() > 1e-6)) return false;
  if (J_px_p == nullptr) {
    projectT(p.data(), px->data());
    return true;
  }
  // Exact Jacobian: the distortion is differentiated by forward-mode
  // automatic differentiation (ceres::Jet through the templated model in
  // camera/distortion.h), chained with the pinhole part analytically.
  using Jet2 = ceres::Jet<double, 2>;
  const double x = p.x() / p.z(), y = p.y() / p.z();
  const Jet2 xj(x, 0), yj(y, 1);
  Jet2 xd, yd;
  distortNormalized(k_.model, k_.coefficients.data(), xj, yj, &xd, &yd);
  Eigen::Matrix2d J_d_n;
  J_d_n.row(0) = xd.v.transpose();
  J_d_n.row(1) = yd.v.transpose();
  Eigen::Matrix<double, 2, 3> J_n_p;
  J_n_p << 1.0 / p.z(), 0.0, -x / p.z(), 0.0, 1.0 / p.z(), -y / p.z();
  const Eigen::Matrix2d J_px_d = Eigen::Vector2d(k_.fx, k_.fy).asDiagonal();
  *J_px_p = J_px_d * J_d_n * J_n_p;
  *px = Eigen::Vector2d(k_.fx * xd.a + k_.cx, k_.fy * yd.a + k_.cy);
  return true;
}

std::vector<Eigen::Vector2d> CameraModel::undistortToNormalized(const std::vector<Eigen::Vector2d>& px) const {
  std::vector<Eigen::Vector2d> out(px.size());
  if (px.empty()) return out;
  std::vector<cv::Point2d> in(px.size()), und;
  for (std::size_t i = 0; i < px.size(); ++i) in[i] = cv::Point2d(px[i].x(), px[i].y());
  const cv::Matx33d K(k_.fx, 0, k_.cx, 0, k_.fy, k_.cy, 0, 0, 1);
  if (k_.model == DistortionModel::kEquidistant) {
    cv::fisheye::undistortPoints(in, und, K, cv::Mat(k_.coefficients), cv::noArray(), cv::noArray(),
                                 cv::TermCriteria(cv::TermCriteria::COUNT + cv::TermCriteria::EPS, 20, 1e-10));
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
  const Eigen::Vector2d n = undistortToNormalized(px);
  return Eigen::Vector3d(n.x(), n.y(), 1.0).normalized();
}

}  // namespace visualloc
