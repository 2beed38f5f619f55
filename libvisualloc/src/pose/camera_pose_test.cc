// Camera pose from all mapped tags of one image, against a known camera pose;
// corners projected independently by OpenCV.
#include "visualloc/pose/camera_pose.h"

#include <algorithm>
#include <random>

#include <gtest/gtest.h>
#include <opencv2/calib3d.hpp>

namespace visualloc {
namespace {

CameraModel plumbBobCamera() {  // EuRoC cam0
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

// A wall at x = 3 m in the map with three tags facing -x (towards the
// origin), 1-1.6 m high.
TagMap wallMap() {
  TagMap map;
  map.default_size_m = 0.2;
  // The columns are the tag axes in the map: seen from the origin (looking
  // along +x), right is map -y, up is map z, and the face points to -x.
  Eigen::Matrix3d R_facing_minus_x;
  R_facing_minus_x.col(0) = Eigen::Vector3d(0, -1, 0);  // right
  R_facing_minus_x.col(1) = Eigen::Vector3d(0, 0, 1);   // up
  R_facing_minus_x.col(2) = Eigen::Vector3d(-1, 0, 0);  // out of the face
  EXPECT_NEAR(R_facing_minus_x.determinant(), 1.0, 1e-12);
  int id = 0;
  for (const Eigen::Vector3d& p : {Eigen::Vector3d(3, -0.8, 1.0), Eigen::Vector3d(3, 0.1, 1.6),
                                   Eigen::Vector3d(3, 0.9, 1.2)}) {
    MapTag t;
    t.id = id++;
    t.size_m = 0.2;
    t.T_map_tag = Pose3::Identity();
    t.T_map_tag.linear() = R_facing_minus_x;
    t.T_map_tag.translation() = p;
    EXPECT_TRUE(map.add(t));
  }
  return map;
}

// The camera at 1.2 m height looking along +x (optical z = map x, optical x = map -y, optical y = map -z),
// yawed and pitched a little.
Pose3 trueCamera() {
  Eigen::Matrix3d R_map_optical;
  R_map_optical.col(0) = Eigen::Vector3d(0, -1, 0);
  R_map_optical.col(1) = Eigen::Vector3d(0, 0, -1);
  R_map_optical.col(2) = Eigen::Vector3d(1, 0, 0);
  Pose3 T = Pose3::Identity();
  T.linear() = Eigen::AngleAxisd(0.12, Eigen::Vector3d::UnitZ()).toRotationMatrix() *
               Eigen::AngleAxisd(-0.05, Eigen::Vector3d::UnitY()).toRotationMatrix() * R_map_optical;
  T.translation() = Eigen::Vector3d(0.4, 0.1, 1.2);
  return T;
}

std::vector<CameraTagObservation> observe(const CameraModel& cam, const TagMap& map, const Pose3& T_map_camera,
                                          double noise_px, unsigned seed) {
  std::mt19937 rng(seed);
  std::normal_distribution<double> noise(0.0, noise_px > 0 ? noise_px : 1.0);
  const auto& in = cam.intrinsics();
  const cv::Matx33d K(in.fx, 0, in.cx, 0, in.fy, in.cy, 0, 0, 1);
  std::vector<CameraTagObservation> out;
  for (const auto& tag : map.tags()) {
    std::vector<cv::Point3d> obj;
    for (int k = 0; k < 4; ++k) {
      const Eigen::Vector3d p = T_map_camera.inverse() * tag.T_map_tag * tagCornerInTag(k, tag.size_m);
      obj.emplace_back(p.x(), p.y(), p.z());
    }
    std::vector<cv::Point2d> img;
    cv::projectPoints(obj, cv::Vec3d(0, 0, 0), cv::Vec3d(0, 0, 0), K, in.coefficients, img);
    CameraTagObservation o;
    o.tag_id = tag.id;
    for (int k = 0; k < 4; ++k) {
      o.corners_px[k] = Eigen::Vector2d(img[k].x, img[k].y);
      if (noise_px > 0) {
        // One by one, y first: a function's arguments are evaluated in an
        // unspecified order (gcc right to left, clang left to right).
        const double ny = noise(rng);
        const double nx = noise(rng);
        o.corners_px[k] += Eigen::Vector2d(nx, ny);
      }
      EXPECT_TRUE(cam.inImage(o.corners_px[k])) << "test scene: tag " << tag.id << " out of view";
    }
    out.push_back(o);
  }
  return out;
}

TEST(CameraPose, NoiselessRecoversTheCamera) {
  const CameraModel cam = plumbBobCamera();
  const TagMap map = wallMap();
  const Pose3 truth = trueCamera();
  const auto res = solveCameraPose(cam, map, observe(cam, map, truth, 0.0, 1));
  ASSERT_TRUE(res.valid);
  EXPECT_EQ(res.tags_used, 3);
  EXPECT_LT((res.T_map_camera.translation() - truth.translation()).norm(), 1e-6);
  EXPECT_LT(rotationAngleBetween(res.T_map_camera.linear(), truth.linear()), 1e-6);
  EXPECT_LT(res.rms_px, 1e-6);
}

// With 0.3 px of noise the result is the least-squares optimum of the pixel
// error over all corners: the same as OpenCV's iterative solvePnP (LM) on the
// same corners, started from the truth. (The optimum itself is a few cm off
// the truth here: three 35 px tags at 2.6 m leave rotation and sideways
// translation weakly separated.)
TEST(CameraPose, NoisyCornersGiveTheLeastSquaresOptimum) {
  const CameraModel cam = plumbBobCamera();
  const TagMap map = wallMap();
  const Pose3 truth = trueCamera();
  const auto& in = cam.intrinsics();
  const cv::Matx33d K(in.fx, 0, in.cx, 0, in.fy, in.cy, 0, 0, 1);
  double max_dt = 0, max_dr = 0;
  for (unsigned seed = 1; seed <= 20; ++seed) {
    const auto obs = observe(cam, map, truth, 0.3, seed);
    const auto res = solveCameraPose(cam, map, obs);
    ASSERT_TRUE(res.valid);
    EXPECT_EQ(res.tags_used, 3);
    EXPECT_LT(res.rms_px, 0.6);
    // OpenCV's reference optimum.
    std::vector<cv::Point3d> obj;
    std::vector<cv::Point2d> img;
    for (const auto& o : obs) {
      const MapTag* tag = map.find(o.family, o.tag_id);
      for (int k = 0; k < 4; ++k) {
        const Eigen::Vector3d p = tag->T_map_tag * tagCornerInTag(k, tag->size_m);
        obj.emplace_back(p.x(), p.y(), p.z());
        img.emplace_back(o.corners_px[k].x(), o.corners_px[k].y());
      }
    }
    const Pose3 T_cm0 = truth.inverse();
    cv::Matx33d R0;
    for (int r = 0; r < 3; ++r)
      for (int c = 0; c < 3; ++c) R0(r, c) = T_cm0.linear()(r, c);
    cv::Vec3d rvec, tvec(T_cm0.translation().x(), T_cm0.translation().y(), T_cm0.translation().z());
    cv::Rodrigues(R0, rvec);
    ASSERT_TRUE(cv::solvePnP(obj, img, K, in.coefficients, rvec, tvec, true, cv::SOLVEPNP_ITERATIVE));
    cv::Matx33d Rcv;
    cv::Rodrigues(rvec, Rcv);
    Pose3 T_cm = Pose3::Identity();
    for (int r = 0; r < 3; ++r)
      for (int c = 0; c < 3; ++c) T_cm.linear()(r, c) = Rcv(r, c);
    T_cm.translation() = Eigen::Vector3d(tvec[0], tvec[1], tvec[2]);
    const Pose3 ref = T_cm.inverse();
    const double dt = (res.T_map_camera.translation() - ref.translation()).norm();
    const double dr = rotationAngleBetween(res.T_map_camera.linear(), ref.linear());
    EXPECT_LT(dt, 1e-3) << seed;
    EXPECT_LT(dr, 0.02 * M_PI / 180) << seed;
    max_dt = std::max(max_dt, dt);
    max_dr = std::max(max_dr, dr);
    // And it is near the truth, as far as this geometry allows.
    EXPECT_LT((res.T_map_camera.translation() - truth.translation()).norm(), 0.10) << seed;
    EXPECT_LT(rotationAngleBetween(res.T_map_camera.linear(), truth.linear()), 2.0 * M_PI / 180) << seed;
  }
  std::printf("[ figures  ] camera pose vs cv::solvePnP optimum: max %.2e m, %.2e deg\n", max_dt,
              max_dr * 180 / M_PI);
}

TEST(CameraPose, UnmappedTagsAreIgnoredAndNoMappedTagIsInvalid) {
  const CameraModel cam = plumbBobCamera();
  const TagMap map = wallMap();
  auto obs = observe(cam, map, trueCamera(), 0.0, 1);
  obs[1].tag_id = 99;  // not in the map
  obs[2].family = "tag25h9";
  auto res = solveCameraPose(cam, map, obs);
  ASSERT_TRUE(res.valid);
  EXPECT_EQ(res.tags_used, 1);
  ASSERT_EQ(res.used.size(), 1u);
  EXPECT_EQ(res.used[0], 0);
  EXPECT_LT((res.T_map_camera.translation() - trueCamera().translation()).norm(), 1e-6);
  obs[0].tag_id = 98;
  EXPECT_FALSE(solveCameraPose(cam, map, obs).valid);
  EXPECT_FALSE(solveCameraPose(cam, map, {}).valid);
}

// One tag moved by 30 cm since the map was made: it disagrees with the two
// others and is left out; the camera is where they say.
TEST(CameraPose, OneMovedTagDoesNotDragTheSolution) {
  const CameraModel cam = plumbBobCamera();
  const TagMap map = wallMap();
  const Pose3 truth = trueCamera();
  TagMap moved;
  for (auto t : map.tags()) {
    if (t.id == 2) t.T_map_tag.translation() += Eigen::Vector3d(0, 0.3, 0);
    moved.add(t);
  }
  const auto obs = observe(cam, moved, truth, 0.2, 3);  // the world has the tag moved
  const auto res = solveCameraPose(cam, map, obs);     // the map does not know
  ASSERT_TRUE(res.valid);
  EXPECT_EQ(res.tags_used, 2);
  EXPECT_EQ(std::count(res.used.begin(), res.used.end(), 2), 0) << "the moved tag is left out";
  EXPECT_LT((res.T_map_camera.translation() - truth.translation()).norm(), 0.05);
  EXPECT_LT(rotationAngleBetween(res.T_map_camera.linear(), truth.linear()), 1.0 * M_PI / 180);
}

}  // namespace
}  // namespace visualloc
