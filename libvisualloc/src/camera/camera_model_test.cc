// CameraModel against OpenCV as the reference implementation of both
// distortion models, plus the properties every caller relies on: the
// Jacobian, the undistortion round trip and rejecting points behind the camera.
#include "visualloc/camera/camera_model.h"

#include <cmath>
#include <random>
#include <vector>

#include <gtest/gtest.h>
#include <opencv2/calib3d.hpp>

#include "visualloc/core/error.h"

namespace visualloc {
namespace {

// EuRoC cam0 (plumb_bob, strong barrel distortion) with a small tangential
// part and a non-zero k3, so that every coefficient is exercised.
CameraIntrinsics plumbBobIntrinsics() {
  CameraIntrinsics k;
  k.width_px = 752;
  k.height_px = 480;
  k.fx = 458.654;
  k.fy = 457.296;
  k.cx = 367.215;
  k.cy = 248.375;
  k.model = DistortionModel::kPlumbBob;
  k.coefficients = {-0.28340811, 0.07395907, 0.00019359, 1.76187114e-05, 0.0021};
  return k;
}

// The tagslam cam0 fisheye (equidistant), 1280x1024, ~150 deg field of view.
CameraIntrinsics equidistantIntrinsics() {
  CameraIntrinsics k;
  k.width_px = 1280;
  k.height_px = 1024;
  k.fx = 470.338;
  k.fy = 470.294;
  k.cx = 620.702;
  k.cy = 534.861;
  k.model = DistortionModel::kEquidistant;
  k.coefficients = {-0.0177484, -0.00281825, 0.00696388, -0.0030704};
  return k;
}

CameraIntrinsics pinholeIntrinsics() {
  CameraIntrinsics k = plumbBobIntrinsics();
  k.model = DistortionModel::kNone;
  k.coefficients.clear();
  return k;
}

// Random points in front of the camera, 0.3..15 m deep, whose ray makes at
// most max_angle_rad with the optical axis.
std::vector<Eigen::Vector3d> randomPointsInFront(int n, double max_angle_rad, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> angle(0.0, max_angle_rad), azimuth(-M_PI, M_PI),
      depth(0.3, 15.0);
  std::vector<Eigen::Vector3d> pts;
  for (int i = 0; i < n; ++i) {
    const double th = angle(rng), az = azimuth(rng), d = depth(rng);
    const double r = std::tan(th);
    pts.emplace_back(r * std::cos(az) * d, r * std::sin(az) * d, d);
  }
  return pts;
}

cv::Matx33d cameraMatrix(const CameraIntrinsics& k) {
  return cv::Matx33d(k.fx, 0, k.cx, 0, k.fy, k.cy, 0, 0, 1);
}

std::vector<cv::Point3d> toCv(const std::vector<Eigen::Vector3d>& pts) {
  std::vector<cv::Point3d> out;
  for (const auto& p : pts) out.emplace_back(p.x(), p.y(), p.z());
  return out;
}

TEST(CameraModel, PlumbBobMatchesOpenCvProjectPoints) {
  const CameraModel cam(plumbBobIntrinsics());
  // Up to ~45 deg off axis: past the image corners of this camera.
  const auto pts = randomPointsInFront(400, 0.8, 1);
  std::vector<cv::Point2d> ref;
  cv::projectPoints(toCv(pts), cv::Vec3d(0, 0, 0), cv::Vec3d(0, 0, 0),
                    cameraMatrix(cam.intrinsics()), cam.intrinsics().coefficients, ref);
  double max_err = 0.0;
  for (std::size_t i = 0; i < pts.size(); ++i) {
    Eigen::Vector2d px;
    ASSERT_TRUE(cam.project(pts[i], &px));
    max_err = std::max(max_err, (px - Eigen::Vector2d(ref[i].x, ref[i].y)).norm());
  }
  EXPECT_LT(max_err, 1e-6) << "max |ours - cv::projectPoints| [px]";
}

TEST(CameraModel, EquidistantMatchesOpenCvFisheyeProjectPoints) {
  const CameraModel cam(equidistantIntrinsics());
  // Up to 75 deg off axis (the image spans about +-72 deg horizontally).
  const auto pts = randomPointsInFront(400, 75.0 * M_PI / 180.0, 2);
  std::vector<cv::Point2d> ref;
  cv::fisheye::projectPoints(toCv(pts), ref, cv::Vec3d(0, 0, 0), cv::Vec3d(0, 0, 0),
                             cameraMatrix(cam.intrinsics()), cam.intrinsics().coefficients);
  double max_err = 0.0;
  for (std::size_t i = 0; i < pts.size(); ++i) {
    Eigen::Vector2d px;
    ASSERT_TRUE(cam.project(pts[i], &px));
    max_err = std::max(max_err, (px - Eigen::Vector2d(ref[i].x, ref[i].y)).norm());
  }
  EXPECT_LT(max_err, 1e-6) << "max |ours - cv::fisheye::projectPoints| [px]";
}

TEST(CameraModel, EquidistantOnTheOpticalAxis) {
  const CameraModel cam(equidistantIntrinsics());
  Eigen::Vector2d px;
  ASSERT_TRUE(cam.project(Eigen::Vector3d(0, 0, 2.0), &px));
  EXPECT_NEAR(px.x(), cam.intrinsics().cx, 1e-12);
  EXPECT_NEAR(px.y(), cam.intrinsics().cy, 1e-12);
  Eigen::Matrix<double, 2, 3> J;
  ASSERT_TRUE(cam.project(Eigen::Vector3d(0, 0, 2.0), &px, &J));
  EXPECT_TRUE(J.allFinite());
  // On the axis the fisheye is a pinhole to first order: d(u)/d(X) = fx / Z.
  EXPECT_NEAR(J(0, 0), cam.intrinsics().fx / 2.0, 1e-3);
}

// Central differences of project() with a step relative to the depth.
Eigen::Matrix<double, 2, 3> numericJacobian(const CameraModel& cam, const Eigen::Vector3d& p) {
  Eigen::Matrix<double, 2, 3> J;
  const double h = 1e-6 * p.z();
  for (int c = 0; c < 3; ++c) {
    Eigen::Vector3d a = p, b = p;
    a[c] += h;
    b[c] -= h;
    Eigen::Vector2d pa, pb;
    EXPECT_TRUE(cam.project(a, &pa));
    EXPECT_TRUE(cam.project(b, &pb));
    J.col(c) = (pa - pb) / (2 * h);
  }
  return J;
}

void checkJacobian(const CameraModel& cam, double max_angle_rad) {
  const auto pts = randomPointsInFront(300, max_angle_rad, 3);
  double max_rel = 0.0;
  for (const auto& p : pts) {
    Eigen::Vector2d px, px_plain;
    Eigen::Matrix<double, 2, 3> J;
    ASSERT_TRUE(cam.project(p, &px, &J));
    ASSERT_TRUE(cam.project(p, &px_plain));
    EXPECT_NEAR((px - px_plain).norm(), 0.0, 1e-9) << "projection must not depend on J";
    const Eigen::Matrix<double, 2, 3> Jn = numericJacobian(cam, p);
    max_rel = std::max(max_rel, (J - Jn).norm() / Jn.norm());
  }
  EXPECT_LT(max_rel, 1e-6) << "max relative |J_px_p - finite differences|";
}

TEST(CameraModel, JacobianMatchesFiniteDifferencesPlumbBob) {
  checkJacobian(CameraModel(plumbBobIntrinsics()), 0.8);
}
TEST(CameraModel, JacobianMatchesFiniteDifferencesEquidistant) {
  checkJacobian(CameraModel(equidistantIntrinsics()), 75.0 * M_PI / 180.0);
}
TEST(CameraModel, JacobianMatchesFiniteDifferencesPinhole) {
  checkJacobian(CameraModel(pinholeIntrinsics()), 0.8);
}

// undistortToNormalized(project(p)) == (X/Z, Y/Z) for points that fall in the
// image, where the inverse is unique.
void checkRoundTrip(const CameraModel& cam, double max_angle_rad, double tol) {
  const auto pts = randomPointsInFront(400, max_angle_rad, 4);
  std::vector<Eigen::Vector2d> px;
  std::vector<Eigen::Vector2d> want;
  for (const auto& p : pts) {
    Eigen::Vector2d u;
    ASSERT_TRUE(cam.project(p, &u));
    if (!cam.inImage(u)) continue;
    px.push_back(u);
    want.emplace_back(p.x() / p.z(), p.y() / p.z());
  }
  ASSERT_GT(px.size(), 200u);
  const auto got = cam.undistortToNormalized(px);
  ASSERT_EQ(got.size(), px.size());
  double max_err = 0.0;
  for (std::size_t i = 0; i < px.size(); ++i) max_err = std::max(max_err, (got[i] - want[i]).norm());
  EXPECT_LT(max_err, tol) << "max |undistort(project(p)) - p/z| (normalized)";
  // The single-point overload agrees with the batch one.
  EXPECT_NEAR((cam.undistortToNormalized(px.front()) - got.front()).norm(), 0.0, 1e-15);
  // rayThroughPixel points at the original point.
  for (std::size_t i = 0; i < 10; ++i) {
    const Eigen::Vector3d ray = cam.rayThroughPixel(px[i]);
    EXPECT_NEAR(ray.norm(), 1.0, 1e-12);
    EXPECT_NEAR((ray - Eigen::Vector3d(want[i].x(), want[i].y(), 1.0).normalized()).norm(), 0.0, tol);
  }
}

// 1e-9 normalized is 5e-7 px at these focal lengths.
TEST(CameraModel, UndistortRoundTripPlumbBob) { checkRoundTrip(CameraModel(plumbBobIntrinsics()), 0.8, 1e-9); }
TEST(CameraModel, UndistortRoundTripEquidistant) {
  checkRoundTrip(CameraModel(equidistantIntrinsics()), 72.0 * M_PI / 180.0, 1e-9);
}
TEST(CameraModel, UndistortRoundTripPinhole) { checkRoundTrip(CameraModel(pinholeIntrinsics()), 0.8, 1e-12); }

TEST(CameraModel, PointsBehindOrOnTheCameraPlaneAreRejected) {
  for (const auto& k : {plumbBobIntrinsics(), equidistantIntrinsics(), pinholeIntrinsics()}) {
    const CameraModel cam(k);
    const bool fisheye = k.model == DistortionModel::kEquidistant;
    // A fisheye sees the camera plane (90 deg) but not 167 deg off its axis.
    for (const Eigen::Vector3d p : {Eigen::Vector3d(0.1, 0.2, -1.0), Eigen::Vector3d(0, 0, 0),
                                    fisheye ? Eigen::Vector3d(0.0, 0.0, -1.0) : Eigen::Vector3d(1.0, 0.0, 0.0),
                                    fisheye ? Eigen::Vector3d(1e-7, 0, -1.0) : Eigen::Vector3d(0, 0, 1e-7),
                                    Eigen::Vector3d(0, 0, std::nan(""))}) {
      Eigen::Vector2d px(-42.0, -43.0);
      Eigen::Matrix<double, 2, 3> J = Eigen::Matrix<double, 2, 3>::Constant(7.0);
      EXPECT_FALSE(cam.project(p, &px, &J)) << p.transpose();
      EXPECT_EQ(px, Eigen::Vector2d(-42.0, -43.0)) << "px must be left untouched";
      EXPECT_FALSE(cam.project(p, &px));
    }
  }
}

// A 180-190 deg equidistant lens: points up to 95 deg off the axis (z < 0)
// project from their angle, never through X/Z, and rayThroughPixel brings
// them back; the Jacobian holds there too.
TEST(CameraModel, EquidistantBeyondNinetyDegrees) {
  CameraIntrinsics k;
  k.width_px = k.height_px = 800;
  k.fx = k.fy = 400.0 / (M_PI / 2.0);
  k.cx = k.cy = 399.5;
  k.model = DistortionModel::kEquidistant;
  k.coefficients = {0.01, -0.003, 0.0005, 0.0};
  const CameraModel cam(k);
  EXPECT_GT(cam.maxThetaRad(), 120.0 * M_PI / 180.0);
  double max_err = 0.0, max_rel = 0.0;
  for (double th_deg = 1.0; th_deg <= 95.0; th_deg += 2.0)
    for (double az = -3.0; az < 3.2; az += 0.7) {
      const double th = th_deg * M_PI / 180.0;
      const Eigen::Vector3d p = 3.0 * Eigen::Vector3d(std::sin(th) * std::cos(az), std::sin(th) * std::sin(az),
                                                      std::cos(th));
      Eigen::Vector2d px;
      Eigen::Matrix<double, 2, 3> J;
      ASSERT_TRUE(cam.project(p, &px, &J)) << th_deg;
      // r = f theta_d(theta), independently.
      const double t2 = th * th;
      const double th_d = th * (1 + t2 * (0.01 + t2 * (-0.003 + t2 * 0.0005)));
      EXPECT_NEAR((px - Eigen::Vector2d(k.cx, k.cy)).norm(), k.fx * th_d, 1e-9) << th_deg;
      max_err = std::max(max_err, (cam.rayThroughPixel(px) - p.normalized()).norm());
      Eigen::Matrix<double, 2, 3> Jn;
      for (int c = 0; c < 3; ++c) {
        Eigen::Vector3d a = p, b = p;
        a[c] += 1e-6;
        b[c] -= 1e-6;
        Eigen::Vector2d pa, pb;
        ASSERT_TRUE(cam.project(a, &pa) && cam.project(b, &pb));
        Jn.col(c) = (pa - pb) / 2e-6;
      }
      max_rel = std::max(max_rel, (J - Jn).norm() / Jn.norm());
    }
  EXPECT_LT(max_err, 1e-9) << "max |rayThroughPixel(project(p)) - p/|p||";
  EXPECT_LT(max_rel, 1e-6) << "max relative |J - finite differences|";
  // No X/Z exists at or beyond 90 deg: undistortToNormalized says so.
  Eigen::Vector2d px;
  ASSERT_TRUE(cam.project(Eigen::Vector3d(1.0, 0.0, -0.05), &px));
  EXPECT_FALSE(cam.undistortToNormalized(px).allFinite());
  EXPECT_GT(cam.rayThroughPixel(px).x(), 0.99);
}

TEST(CameraModel, BadIntrinsicsThrow) {
  CameraIntrinsics k = plumbBobIntrinsics();
  k.fx = 0;
  EXPECT_THROW(CameraModel{k}, InputError);
  k = plumbBobIntrinsics();
  k.width_px = 0;
  EXPECT_THROW(CameraModel{k}, InputError);
  k = equidistantIntrinsics();
  k.coefficients.push_back(0.0);
  EXPECT_THROW(CameraModel{k}, InputError);
  k = plumbBobIntrinsics();
  k.coefficients[1] = std::nan("");
  EXPECT_THROW(CameraModel{k}, InputError);
  // plumb_bob with four coefficients means k3 = 0.
  k = plumbBobIntrinsics();
  k.coefficients.resize(4);
  EXPECT_EQ(CameraModel(k).intrinsics().coefficients.size(), 5u);
}

TEST(CameraModel, InImageUsesPixelCentreConvention) {
  const CameraModel cam(plumbBobIntrinsics());
  EXPECT_TRUE(cam.inImage(Eigen::Vector2d(-0.49, -0.49)));
  EXPECT_FALSE(cam.inImage(Eigen::Vector2d(-0.51, 10)));
  EXPECT_TRUE(cam.inImage(Eigen::Vector2d(751.49, 479.49)));
  EXPECT_FALSE(cam.inImage(Eigen::Vector2d(751.5, 10)));
  EXPECT_FALSE(cam.inImage(Eigen::Vector2d(5, 5), 6.0));
}

}  // namespace
}  // namespace visualloc
