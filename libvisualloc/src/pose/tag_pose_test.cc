// Per-tag IPPE pose against ground truth: corners projected by OpenCV's own
// projectPoints / fisheye::projectPoints from known tag poses.
#include "visualloc/pose/tag_pose.h"

#include <cmath>
#include <random>

#include <gtest/gtest.h>
#include <opencv2/calib3d.hpp>

#include "visualloc/core/error.h"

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

CameraModel equidistantCamera() {  // a 640x480 wide-angle lens, tagslam-like coefficients
  CameraIntrinsics k;
  k.width_px = 640;
  k.height_px = 480;
  k.fx = 300.0;
  k.fy = 300.2;
  k.cx = 321.5;
  k.cy = 238.7;
  k.model = DistortionModel::kEquidistant;
  k.coefficients = {-0.0177484, -0.00281825, 0.00696388, -0.0030704};
  return CameraModel(k);
}

// Independent projection of the tag's corners (our corner order, our tag frame).
TagCornersPx projectWithOpenCv(const CameraModel& cam, const Pose3& T_camera_tag, double size_m) {
  std::vector<cv::Point3d> obj;
  for (int k = 0; k < 4; ++k) {
    const Eigen::Vector3d p = T_camera_tag * tagCornerInTag(k, size_m);
    obj.emplace_back(p.x(), p.y(), p.z());
  }
  const auto& in = cam.intrinsics();
  const cv::Matx33d K(in.fx, 0, in.cx, 0, in.fy, in.cy, 0, 0, 1);
  std::vector<cv::Point2d> img;
  if (in.model == DistortionModel::kEquidistant)
    cv::fisheye::projectPoints(obj, img, cv::Vec3d(0, 0, 0), cv::Vec3d(0, 0, 0), K, in.coefficients);
  else
    cv::projectPoints(obj, cv::Vec3d(0, 0, 0), cv::Vec3d(0, 0, 0), K, in.coefficients, img);
  TagCornersPx c;
  for (int k = 0; k < 4; ++k) c[k] = Eigen::Vector2d(img[k].x, img[k].y);
  return c;
}

// A random tag pose facing the camera: 0.5..4 m away, anywhere in the central
// part of the view, tilted by up to 60 deg, any roll about its normal.
Pose3 randomTagPose(std::mt19937* rng) {
  std::uniform_real_distribution<double> depth(0.5, 4.0), lateral(-0.35, 0.35), tilt(0.0, 60.0 * M_PI / 180),
      angle(-M_PI, M_PI);
  const double z = depth(*rng);
  // Each draw its own statement, in gcc's order (the last argument first): a
  // function's arguments are evaluated in an unspecified order, and the
  // scene must not depend on the compiler.
  const double ty = lateral(*rng) * z;
  const double tx = lateral(*rng) * z;
  const Eigen::Vector3d t(tx, ty, z);
  // Facing the camera: tag z towards the camera (-optical z), tag y up (-optical y).
  Eigen::Matrix3d R_facing;
  R_facing << 1, 0, 0, 0, -1, 0, 0, 0, -1;
  const double axis_sin = std::sin(angle(*rng));
  const double axis_cos = std::cos(angle(*rng));
  const Eigen::Vector3d tilt_axis(axis_cos, axis_sin, 0.0);
  const double roll = angle(*rng);
  const double tilt_rad = tilt(*rng);
  const Eigen::Matrix3d R = R_facing * Eigen::AngleAxisd(tilt_rad, tilt_axis.normalized()).toRotationMatrix() *
                            Eigen::AngleAxisd(roll, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  Pose3 T = Pose3::Identity();
  T.linear() = R;
  T.translation() = t;
  return T;
}

struct PoseError {
  double translation_m;
  double rotation_rad;
};
PoseError poseError(const Pose3& a, const Pose3& b) {
  return {(a.translation() - b.translation()).norm(), rotationAngleBetween(a.linear(), b.linear())};
}

void checkNoiseless(const CameraModel& cam) {
  std::mt19937 rng(7);
  int solved = 0;
  for (int trial = 0; trial < 200; ++trial) {
    const Pose3 truth = randomTagPose(&rng);
    const double size = 0.16 + 0.01 * (trial % 5);
    const TagCornersPx corners = projectWithOpenCv(cam, truth, size);
    bool visible = true;
    for (const auto& c : corners) visible = visible && cam.inImage(c);
    if (!visible) continue;
    ++solved;
    const auto cands = solveTagPoseCandidates(cam, corners, size);
    ASSERT_FALSE(cands.empty());
    ASSERT_LE(cands.size(), 2u);
    if (cands.size() == 2) EXPECT_LE(cands[0].reprojection_rms_px, cands[1].reprojection_rms_px);
    const PoseError e = poseError(cands[0].T_camera_tag, truth);
    EXPECT_LT(e.translation_m, 1e-6) << "trial " << trial;
    EXPECT_LT(e.rotation_rad, 1e-6) << "trial " << trial;
    EXPECT_LT(cands[0].reprojection_rms_px, 1e-6);
    // The returned rms is what tagReprojectionRms says for that pose.
    EXPECT_NEAR(cands[0].reprojection_rms_px, tagReprojectionRms(cam, cands[0].T_camera_tag, corners, size), 1e-12);
  }
  EXPECT_GT(solved, 100);
}

TEST(TagPose, NoiselessPlumbBobRecoversTruth) { checkNoiseless(plumbBobCamera()); }
TEST(TagPose, NoiselessEquidistantRecoversTruth) { checkNoiseless(equidistantCamera()); }

// 0.2 px of corner noise (libapriltag's refined corners on a sharp image) on
// tags of at least 80 px across: the true pose is one of the two candidates
// (not necessarily the first: that is the planar ambiguity), within 8 deg and
// 2 % of the range. The tilt out of the image plane is seen only through
// perspective, so its error grows like noise / size_px * range / size (about
// 1 deg at 100 px, 2 m, 1 sigma; the tails of 1500 trials reach several times
// that). Smaller tags are worse: at 40 px and 0.5 px noise, up to 20 deg.
void checkNoisy(const CameraModel& cam) {
  std::mt19937 rng(11);
  std::normal_distribution<double> noise(0.0, 0.2);
  int solved = 0, first_is_true = 0;
  for (int trial = 0; trial < 1500; ++trial) {
    const Pose3 truth = randomTagPose(&rng);
    const double size = 0.2;
    TagCornersPx corners = projectWithOpenCv(cam, truth, size);
    bool visible = true;
    for (const auto& c : corners) visible = visible && cam.inImage(c, 2.0);
    if (!visible || (corners[0] - corners[2]).norm() < 80.0) continue;
    for (auto& c : corners) {
      const double ny = noise(rng);  // (one by one, y first: see randomTagPose)
      const double nx = noise(rng);
      c += Eigen::Vector2d(nx, ny);
    }
    ++solved;
    const auto cands = solveTagPoseCandidates(cam, corners, size);
    ASSERT_FALSE(cands.empty());
    double best_rot = 1e9;
    int best = -1;
    for (std::size_t i = 0; i < cands.size(); ++i) {
      const PoseError e = poseError(cands[i].T_camera_tag, truth);
      if (e.rotation_rad < best_rot) {
        best_rot = e.rotation_rad;
        best = static_cast<int>(i);
      }
    }
    const PoseError e = poseError(cands[best].T_camera_tag, truth);
    const double range = truth.translation().norm();
    EXPECT_LT(e.rotation_rad, 8.0 * M_PI / 180) << "trial " << trial << " range " << range;
    EXPECT_LT(e.translation_m, 0.02 * range) << "trial " << trial << " range " << range;
    // The candidate's error is of the size of the noise.
    EXPECT_LT(cands[best].reprojection_rms_px, 1.0);
    if (best == 0) ++first_is_true;
  }
  EXPECT_GT(solved, 100);
  EXPECT_GT(first_is_true, solved / 2) << "the better-scoring candidate is usually the true one";
}

TEST(TagPose, NoisyPlumbBobTruthIsACandidate) { checkNoisy(plumbBobCamera()); }
TEST(TagPose, NoisyEquidistantTruthIsACandidate) { checkNoisy(equidistantCamera()); }

// The second candidate is the mirror solution: it explains the corners almost
// as well for a distant, near-frontal tag, and is a distinct pose.
TEST(TagPose, TwoDistinctCandidatesForATiltedTag) {
  const CameraModel cam = plumbBobCamera();
  Pose3 truth = Pose3::Identity();
  Eigen::Matrix3d R_facing;
  R_facing << 1, 0, 0, 0, -1, 0, 0, 0, -1;
  truth.linear() = R_facing * Eigen::AngleAxisd(0.4, Eigen::Vector3d::UnitY()).toRotationMatrix();
  truth.translation() = Eigen::Vector3d(0.1, -0.05, 2.0);
  const auto cands = solveTagPoseCandidates(cam, projectWithOpenCv(cam, truth, 0.2), 0.2);
  ASSERT_EQ(cands.size(), 2u);
  EXPECT_LT(poseError(cands[0].T_camera_tag, truth).rotation_rad, 1e-6);
  EXPECT_GT(poseError(cands[1].T_camera_tag, truth).rotation_rad, 0.2);
  EXPECT_GT(cands[1].reprojection_rms_px, cands[0].reprojection_rms_px);
}

// Poses whose rotation is a half turn, where OpenCV's rotation-to-Rodrigues
// conversion inside IPPE breaks down: a level camera facing a vertical tag
// (frontal or yawed: R = Rx(pi) Ry(a), exactly 180 deg in our tag frame) and
// a camera upside down in front of a tag (a half turn about the optical axis
// in OpenCV's marker frame). Each must still give the exact pose.
TEST(TagPose, HalfTurnRotationsAreSolved) {
  Eigen::Matrix3d R_facing;
  R_facing << 1, 0, 0, 0, -1, 0, 0, 0, -1;
  std::vector<Eigen::Matrix3d> rotations;
  for (double yaw : {0.0, 0.3, -0.7, 1.1})
    rotations.push_back(R_facing * Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitY()).toRotationMatrix());
  for (double yaw : {0.0, 0.4})
    rotations.push_back(Eigen::AngleAxisd(M_PI, Eigen::Vector3d::UnitZ()).toRotationMatrix() * R_facing *
                        Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitY()).toRotationMatrix());
  for (const CameraModel& cam : {plumbBobCamera(), equidistantCamera()}) {
    for (const auto& R : rotations) {
      for (const Eigen::Vector3d& t : {Eigen::Vector3d(0, 0, 2.0), Eigen::Vector3d(0.3, -0.1, 1.5)}) {
        Pose3 truth = Pose3::Identity();
        truth.linear() = R;
        truth.translation() = t;
        const auto cands = solveTagPoseCandidates(cam, projectWithOpenCv(cam, truth, 0.2), 0.2);
        ASSERT_FALSE(cands.empty());
        const PoseError e = poseError(cands[0].T_camera_tag, truth);
        EXPECT_LT(e.rotation_rad, 1e-6) << "R\n" << R << "\nt " << t.transpose();
        EXPECT_LT(e.translation_m, 1e-6) << "R\n" << R << "\nt " << t.transpose();
      }
    }
  }
}

// A cyclic shift of the corners is the same square turned by 90 deg about its
// normal: the corner order is what fixes the tag frame.
TEST(TagPose, CornerOrderFixesTheTagFrame) {
  const CameraModel cam = equidistantCamera();
  Pose3 truth = Pose3::Identity();
  Eigen::Matrix3d R_facing;
  R_facing << 1, 0, 0, 0, -1, 0, 0, 0, -1;
  truth.linear() = R_facing * Eigen::AngleAxisd(0.3, Eigen::Vector3d(1, 1, 0).normalized()).toRotationMatrix();
  truth.translation() = Eigen::Vector3d(-0.2, 0.1, 1.5);
  const TagCornersPx c = projectWithOpenCv(cam, truth, 0.2);
  const TagCornersPx shifted = {c[1], c[2], c[3], c[0]};  // new corner k = old corner k+1
  const auto cands = solveTagPoseCandidates(cam, shifted, 0.2);
  ASSERT_FALSE(cands.empty());
  // New corner 0 (-,-) is at old corner 1 (+,-): new frame = old frame turned by +90 deg about z.
  const Pose3 want = truth * Pose3(Eigen::AngleAxisd(M_PI / 2, Eigen::Vector3d::UnitZ()));
  EXPECT_LT(poseError(cands[0].T_camera_tag, want).rotation_rad, 1e-6);
  EXPECT_LT(poseError(cands[0].T_camera_tag, want).translation_m, 1e-6);
}

TEST(TagPose, DegenerateCornersGiveNoCandidate) {
  const CameraModel cam = plumbBobCamera();
  const TagCornersPx collinear = {Eigen::Vector2d(100, 100), Eigen::Vector2d(150, 100), Eigen::Vector2d(200, 100),
                                  Eigen::Vector2d(250, 100)};
  EXPECT_TRUE(solveTagPoseCandidates(cam, collinear, 0.2).empty());
  const TagCornersPx repeated = {Eigen::Vector2d(100, 100), Eigen::Vector2d(100, 100), Eigen::Vector2d(150, 150),
                                 Eigen::Vector2d(100, 150)};
  EXPECT_TRUE(solveTagPoseCandidates(cam, repeated, 0.2).empty());
  const TagCornersPx three_collinear = {Eigen::Vector2d(100, 100), Eigen::Vector2d(150, 100),
                                        Eigen::Vector2d(200, 100), Eigen::Vector2d(150, 160)};
  EXPECT_TRUE(solveTagPoseCandidates(cam, three_collinear, 0.2).empty());
  const TagCornersPx bowtie = {Eigen::Vector2d(100, 100), Eigen::Vector2d(150, 150), Eigen::Vector2d(150, 100),
                               Eigen::Vector2d(100, 150)};
  EXPECT_TRUE(solveTagPoseCandidates(cam, bowtie, 0.2).empty());
  TagCornersPx nan_corner = {Eigen::Vector2d(100, 150), Eigen::Vector2d(150, 150), Eigen::Vector2d(150, 100),
                             Eigen::Vector2d(100, 100)};
  EXPECT_FALSE(solveTagPoseCandidates(cam, nan_corner, 0.2).empty());
  nan_corner[2].x() = std::nan("");
  EXPECT_TRUE(solveTagPoseCandidates(cam, nan_corner, 0.2).empty());
  EXPECT_THROW(solveTagPoseCandidates(cam, collinear, 0.0), InputError);
  EXPECT_THROW(solveTagPoseCandidates(cam, collinear, std::nan("")), InputError);
}

TEST(TagPose, ReprojectionRmsOfAShiftedPose) {
  const CameraModel cam = plumbBobCamera();
  Pose3 truth = Pose3::Identity();
  truth.linear() << 1, 0, 0, 0, -1, 0, 0, 0, -1;
  truth.translation() = Eigen::Vector3d(0, 0, 2.0);
  TagCornersPx c = projectWithOpenCv(cam, truth, 0.2);
  EXPECT_LT(tagReprojectionRms(cam, truth, c, 0.2), 1e-9);
  for (auto& p : c) p += Eigen::Vector2d(3.0, 4.0);  // every corner 5 px off
  EXPECT_NEAR(tagReprojectionRms(cam, truth, c, 0.2), 5.0, 1e-9);
  Pose3 behind = truth;
  behind.translation().z() = -2.0;
  EXPECT_TRUE(std::isinf(tagReprojectionRms(cam, behind, c, 0.2)));
}

}  // namespace
}  // namespace visualloc
