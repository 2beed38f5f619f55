// The 3-D view geometry against values computed by hand: a pinhole frustum
// whose rays have round tangents, the doc/formats.md example tag on a wall, a
// camera mounted looking forward. Distorted cameras are checked by the
// property that matters for drawing: a rim point projects back onto the
// image border (CameraModel::project is itself tested against OpenCV).
#include "visualloc/viz/view_geometry.h"

#include <cmath>

#include <gtest/gtest.h>

#include "visualloc/core/error.h"

namespace visualloc {
namespace {

constexpr double kTol = 1e-9;

void expectNear(const Eigen::Vector3d& expected, const Eigen::Vector3d& actual, double tol, const char* what) {
  EXPECT_NEAR(expected.x(), actual.x(), tol) << what;
  EXPECT_NEAR(expected.y(), actual.y(), tol) << what;
  EXPECT_NEAR(expected.z(), actual.z(), tol) << what;
}

// 640x480, f = 400 px, principal point in the middle of the image: the image
// border is at normalized x = +-320/400 = +-0.8, y = +-240/400 = +-0.6.
CameraModel roundPinhole() {
  CameraIntrinsics k;
  k.width_px = 640;
  k.height_px = 480;
  k.fx = k.fy = 400.0;
  k.cx = 319.5;
  k.cy = 239.5;
  return CameraModel(k);
}

// The simulator-like camera with EuRoC's strong barrel distortion.
CameraModel barrelCamera() {
  CameraIntrinsics k;
  k.width_px = 752;
  k.height_px = 480;
  k.fx = 458.654;
  k.fy = 457.296;
  k.cx = 367.215;
  k.cy = 248.375;
  k.model = DistortionModel::kPlumbBob;
  k.coefficients = {-0.28340811, 0.07395907, 0.00019359, 1.76187114e-05, 0.0};
  return CameraModel(k);
}

// A fisheye (equidistant) with a 140 deg diagonal field of view.
CameraModel fisheyeCamera() {
  CameraIntrinsics k;
  k.width_px = 640;
  k.height_px = 480;
  k.fx = k.fy = 330.0;
  k.cx = 319.5;
  k.cy = 239.5;
  k.model = DistortionModel::kEquidistant;
  k.coefficients = {-0.01, 0.002, 0.0, 0.0};
  return CameraModel(k);
}

TEST(CameraFrustum, PinholeRimIsAtTheRaysThroughTheImageBorder) {
  const double L = 2.0;
  const ViewFrustum f = cameraFrustum(roundPinhole(), L);
  expectNear(Eigen::Vector3d::Zero(), f.apex, kTol, "apex");
  // Rays (x, y, 1) scaled to length L: corners have |(0.8, 0.6, 1)| = sqrt(2).
  const double c = L / std::sqrt(2.0), t = L / std::sqrt(1.36), r = L / std::sqrt(1.64);
  expectNear(c * Eigen::Vector3d(-0.8, -0.6, 1), f.rim[0], kTol, "top-left");
  expectNear(t * Eigen::Vector3d(0.0, -0.6, 1), f.rim[1], kTol, "top middle");
  expectNear(c * Eigen::Vector3d(0.8, -0.6, 1), f.rim[2], kTol, "top-right");
  expectNear(r * Eigen::Vector3d(0.8, 0.0, 1), f.rim[3], kTol, "right middle");
  expectNear(c * Eigen::Vector3d(0.8, 0.6, 1), f.rim[4], kTol, "bottom-right");
  expectNear(t * Eigen::Vector3d(0.0, 0.6, 1), f.rim[5], kTol, "bottom middle");
  expectNear(c * Eigen::Vector3d(-0.8, 0.6, 1), f.rim[6], kTol, "bottom-left");
  expectNear(r * Eigen::Vector3d(-0.8, 0.0, 1), f.rim[7], kTol, "left middle");
  // Horizontal field of view 2 atan(0.8) = 77.32 deg, vertical 2 atan(0.6) = 61.93 deg.
  const double hfov = std::acos(f.rim[3].normalized().dot(f.rim[7].normalized()));
  const double vfov = std::acos(f.rim[1].normalized().dot(f.rim[5].normalized()));
  EXPECT_NEAR(77.3196, hfov * 180.0 / M_PI, 1e-4);
  EXPECT_NEAR(61.9275, vfov * 180.0 / M_PI, 1e-4);
}

TEST(CameraFrustum, DistortedRimProjectsOntoTheImageBorder) {
  for (const CameraModel& model : {barrelCamera(), fisheyeCamera()}) {
    const double L = 1.5;
    const ViewFrustum f = cameraFrustum(model, L);
    const double x1 = model.width() - 0.5, y1 = model.height() - 0.5;
    const std::array<Eigen::Vector2d, 8> border = {
        Eigen::Vector2d(-0.5, -0.5), Eigen::Vector2d(0.5 * (x1 - 0.5), -0.5), Eigen::Vector2d(x1, -0.5),
        Eigen::Vector2d(x1, 0.5 * (y1 - 0.5)), Eigen::Vector2d(x1, y1), Eigen::Vector2d(0.5 * (x1 - 0.5), y1),
        Eigen::Vector2d(-0.5, y1), Eigen::Vector2d(-0.5, 0.5 * (y1 - 0.5))};
    for (int i = 0; i < ViewFrustum::kRimPoints; ++i) {
      EXPECT_NEAR(L, f.rim[i].norm(), 1e-9) << "rim " << i;
      Eigen::Vector2d px;
      ASSERT_TRUE(model.project(f.rim[i], &px)) << "rim " << i << " behind the camera";
      EXPECT_NEAR(border[i].x(), px.x(), 1e-3) << "rim " << i;
      EXPECT_NEAR(border[i].y(), px.y(), 1e-3) << "rim " << i;
    }
  }
}

TEST(CameraFrustum, BarrelDistortionWidensTheViewAtTheCorners) {
  // Same K without distortion: the distorted corners see further out.
  CameraIntrinsics k = barrelCamera().intrinsics();
  k.model = DistortionModel::kNone;
  k.coefficients.clear();
  const ViewFrustum distorted = cameraFrustum(barrelCamera(), 1.0);
  const ViewFrustum pinhole = cameraFrustum(CameraModel(k), 1.0);
  for (int i : ViewFrustum::kCornerIndices) {
    EXPECT_LT(distorted.rim[i].z(), pinhole.rim[i].z() - 0.01) << "corner " << i;
  }
}

TEST(CameraFrustum, RejectsBadLength) {
  EXPECT_THROW(cameraFrustum(roundPinhole(), 0.0), InputError);
  EXPECT_THROW(cameraFrustum(roundPinhole(), -1.0), InputError);
  EXPECT_THROW(cameraFrustum(roundPinhole(), std::nan("")), InputError);
}

// base_link x forward, y left, z up; a camera at (0.3, 0.1, 0.5) looking
// forward: optical x (right) = -y_base, y (down) = -z_base, z = +x_base.
Pose3 forwardCamera() {
  Pose3 T = Pose3::Identity();
  Eigen::Matrix3d R;
  R.col(0) = -Eigen::Vector3d::UnitY();
  R.col(1) = -Eigen::Vector3d::UnitZ();
  R.col(2) = Eigen::Vector3d::UnitX();
  T.linear() = R;
  T.translation() = Eigen::Vector3d(0.3, 0.1, 0.5);
  return T;
}

TEST(CameraFrustum, MovesWithTheExtrinsicsAndListsEdgesAndFaces) {
  const ViewFrustum f = transformFrustum(forwardCamera(), cameraFrustum(roundPinhole(), 2.0));
  expectNear(Eigen::Vector3d(0.3, 0.1, 0.5), f.apex, kTol, "apex");
  // Top-left of the image: left (+y) and up (+z) of the camera, ahead of it.
  const double c = 2.0 / std::sqrt(2.0);
  expectNear(Eigen::Vector3d(0.3 + c, 0.1 + 0.8 * c, 0.5 + 0.6 * c), f.rim[0], kTol, "top-left");

  const std::vector<Segment3> edges = frustumEdges(f);
  ASSERT_EQ(12u, edges.size());
  for (int e = 0; e < 4; ++e) {
    expectNear(f.apex, edges[e].first, kTol, "edge from apex");
    expectNear(f.rim[ViewFrustum::kCornerIndices[e]], edges[e].second, kTol, "edge to corner");
  }
  expectNear(f.rim[7], edges[11].first, kTol, "last rim edge");
  expectNear(f.rim[0], edges[11].second, kTol, "rim closes");

  // Every face's normal (right-hand rule) points away from the optical axis.
  const Eigen::Vector3d axis = Eigen::Vector3d::UnitX();
  for (const auto& tri : frustumFaces(f)) {
    const Eigen::Vector3d n = (tri[1] - tri[0]).cross(tri[2] - tri[0]);
    const Eigen::Vector3d centroid = (tri[0] + tri[1] + tri[2]) / 3.0 - f.apex;
    const Eigen::Vector3d outward = centroid - centroid.dot(axis) * axis;
    EXPECT_GT(n.dot(outward), 0.0);
  }
}

// doc/formats.md's example: tag 5 at (10, 2.5, 1.2), q = [0.5, 0.5, 0.5, 0.5]
// (120 deg about (1,1,1): x -> y, y -> z, z -> x): on a wall facing +x, its x
// axis along +y (right, seen from the front) and y axis up.
MapTag wallTag() {
  MapTag tag;
  tag.id = 5;
  tag.size_m = 0.2;
  tag.T_map_tag = makePose(std::array<double, 3>{10.0, 2.5, 1.2}, std::array<double, 4>{0.5, 0.5, 0.5, 0.5});
  return tag;
}

TEST(TagOutline, DesignExampleOnAWall) {
  const TagOutline o = tagOutlineInMap(wallTag());
  expectNear(Eigen::Vector3d(10.0, 2.5, 1.2), o.centre, kTol, "centre");
  expectNear(Eigen::Vector3d(0, 1, 0), o.x_axis, kTol, "x axis");
  expectNear(Eigen::Vector3d(0, 0, 1), o.y_axis, kTol, "y axis");
  expectNear(Eigen::Vector3d(1, 0, 0), o.z_axis, kTol, "z axis");
  expectNear(Eigen::Vector3d(10.0, 2.4, 1.1), o.corners[0], kTol, "corner 0 bottom-left");
  expectNear(Eigen::Vector3d(10.0, 2.6, 1.1), o.corners[1], kTol, "corner 1 bottom-right");
  expectNear(Eigen::Vector3d(10.0, 2.6, 1.3), o.corners[2], kTol, "corner 2 top-right");
  expectNear(Eigen::Vector3d(10.0, 2.4, 1.3), o.corners[3], kTol, "corner 3 top-left");

  const std::array<Segment3, 3> axes = tagAxes(o, 0.1);
  expectNear(Eigen::Vector3d(10.0, 2.6, 1.2), axes[0].second, kTol, "x axis tip");
  expectNear(Eigen::Vector3d(10.0, 2.5, 1.3), axes[1].second, kTol, "y axis tip");
  expectNear(Eigen::Vector3d(10.1, 2.5, 1.2), axes[2].second, kTol, "z axis tip");
  for (const Segment3& a : axes) expectNear(o.centre, a.first, kTol, "axis base");
}

TEST(TagOutline, RejectsBadSizes) {
  MapTag tag = wallTag();
  tag.size_m = 0.0;
  EXPECT_THROW(tagOutlineInMap(tag), InputError);
  tag.size_m = std::nan("");
  EXPECT_THROW(tagOutlineInMap(tag), InputError);
  EXPECT_THROW(tagAxes(tagOutlineInMap(wallTag()), -0.1), InputError);
}

TEST(RayToTag, FromTheOpticalCentreToTheTagCentre) {
  Pose3 T_camera_tag = Pose3::Identity();
  T_camera_tag.translation() = Eigen::Vector3d(0.2, -0.1, 3.0);  // right, up, ahead
  const Segment3 ray = rayFromCameraToTag(forwardCamera(), T_camera_tag);
  expectNear(Eigen::Vector3d(0.3, 0.1, 0.5), ray.first, kTol, "start");
  // 3 m ahead (+x), 0.2 m right (-y), 0.1 m up (+z).
  expectNear(Eigen::Vector3d(3.3, -0.1, 0.6), ray.second, kTol, "end");
}

// Corners of a tilted, off-axis tag seen by `model`, and the true centre.
TagCornersPx projectedCorners(const CameraModel& model, Eigen::Vector3d* centre_cam) {
  Pose3 T_camera_tag = Pose3::Identity();
  T_camera_tag.linear() = (Eigen::AngleAxisd(0.9, Eigen::Vector3d::UnitY()) *
                           Eigen::AngleAxisd(-0.4, Eigen::Vector3d::UnitX()))
                              .toRotationMatrix();
  T_camera_tag.translation() = Eigen::Vector3d(-0.5, 0.3, 1.4);
  *centre_cam = T_camera_tag.translation();
  TagCornersPx px;
  for (int k = 0; k < kTagCorners; ++k) {
    EXPECT_TRUE(model.project(T_camera_tag * tagCornerInTag(k, 0.3), &px[k]));
  }
  return px;
}

TEST(TagCentreDirection, IsTheRayToTheTrueCentreNotToTheMeanOfTheCorners) {
  for (const CameraModel& model : {roundPinhole(), barrelCamera(), fisheyeCamera()}) {
    Eigen::Vector3d centre;
    const TagCornersPx px = projectedCorners(model, &centre);
    const Eigen::Vector3d dir = tagCentreDirection(model, px);
    EXPECT_NEAR(0.0, std::acos(std::min(1.0, dir.dot(centre.normalized()))), 1e-6);
    // The mean of the corners is off by a visible amount for this tilted tag.
    const Eigen::Vector2d mean = 0.25 * (px[0] + px[1] + px[2] + px[3]);
    EXPECT_GT(std::acos(model.rayThroughPixel(mean).dot(centre.normalized())), 2e-3);
  }
}

TEST(TagCentreDirection, RejectsCornersOutOfOrder) {
  Eigen::Vector3d centre;
  TagCornersPx px = projectedCorners(roundPinhole(), &centre);
  std::swap(px[1], px[2]);  // a self-crossing "bow tie"
  EXPECT_THROW(tagCentreDirection(roundPinhole(), px), InputError);
  px.fill(Eigen::Vector2d(100, 100));
  EXPECT_THROW(tagCentreDirection(roundPinhole(), px), InputError);
}

}  // namespace
}  // namespace visualloc
