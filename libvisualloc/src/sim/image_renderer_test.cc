// Rendered images against the geometry: libapriltag, called directly (an
// independent detector), must find each drawn tag where the camera model
// projects its corners, within 0.5 px at close range, in this project's
// pixel convention (libapriltag's p[k] minus 0.5, doc/formats.md).
#include <cmath>
#include <cstdio>
#include <memory>

#include <apriltag/apriltag.h>
#include <apriltag/tag36h11.h>
#include <gtest/gtest.h>

#include "sim/image_renderer.h"
#include "visualloc/sim/simulator.h"
#include "visualloc/sim/visibility.h"

namespace visualloc {
namespace {

struct Detected {
  int id;
  TagCornersPx corners;  // our convention
};

// libapriltag on a grey image, corners shifted by -0.5 px into our convention.
std::vector<Detected> detectDirectly(const cv::Mat& grey) {
  apriltag_family_t* fam = tag36h11_create();
  apriltag_detector_t* td = apriltag_detector_create();
  apriltag_detector_add_family(td, fam);
  td->quad_decimate = 1.0f;
  td->nthreads = 1;
  image_u8_t im{grey.cols, grey.rows, static_cast<int32_t>(grey.step), const_cast<uint8_t*>(grey.data)};
  zarray_t* dets = apriltag_detector_detect(td, &im);
  std::vector<Detected> out;
  for (int i = 0; i < zarray_size(dets); ++i) {
    apriltag_detection_t* d;
    zarray_get(dets, i, &d);
    Detected r;
    r.id = d->id;
    for (int k = 0; k < 4; ++k) r.corners[k] = Eigen::Vector2d(d->p[k][0] - 0.5, d->p[k][1] - 0.5);
    out.push_back(r);
  }
  apriltag_detections_destroy(dets);
  apriltag_detector_destroy(td);
  tag36h11_destroy(fam);
  return out;
}

double maxCornerError(const TagCornersPx& a, const TagCornersPx& b) {
  double e = 0;
  for (int k = 0; k < 4; ++k) e = std::max(e, (a[k] - b[k]).norm());
  return e;
}

// The left camera of the built-in rig: 640x480, plumb_bob distortion.
CameraModel leftCamera() {
  RobotSpec robot;
  CameraSpec c;
  c.name = "left";
  c.principal_offset_px = Eigen::Vector2d(1.3, -0.8);
  c.distortion = {-0.06, 0.012, 0.0004, -0.0003, 0.0};
  robot.cameras.push_back(c);
  return buildRig(robot).cameras[0].model;
}

// A tag facing the camera from `distance_m`, turned by `yaw_deg` about its
// vertical axis, offset (x, y) in the camera frame; camera at the origin of
// the map looking along map z (T_map_camera = identity).
MapTag tagInFront(int id, double distance_m, double yaw_deg, double x = 0.0, double y = 0.0) {
  MapTag t;
  t.id = id;
  t.size_m = 0.20;
  // Tag z towards the camera (-z of the camera), tag y up (-y of the camera).
  Eigen::Matrix3d R;
  R.col(0) = Eigen::Vector3d(1, 0, 0);
  R.col(1) = Eigen::Vector3d(0, -1, 0);
  R.col(2) = Eigen::Vector3d(0, 0, -1);
  t.T_map_tag.linear() = R * Eigen::AngleAxisd(yaw_deg * M_PI / 180.0, Eigen::Vector3d::UnitY()).toRotationMatrix();
  t.T_map_tag.translation() = Eigen::Vector3d(x, y, distance_m);
  return t;
}

RenderOptions quietOptions() {
  RenderOptions o;
  o.occlusion_probability = 0.0;
  return o;
}

TEST(ImageRenderer, IndependentDetectorFindsTagsAtTheirProjectedCornersWithDistortion) {
  const CameraModel cam = leftCamera();
  CameraImageRenderer renderer(cam, 3);
  sim_internal::Rng rng(11);
  int checked = 0;
  // Close range, various angles and places in the image (distortion grows outwards).
  const struct {
    double d, yaw, x, y;
  } cases[] = {{1.5, 0, 0, 0}, {2.0, 30, 0.5, 0.2}, {2.5, -45, -0.8, -0.3}, {3.0, 20, 1.2, 0.6},
               {1.8, -20, -0.6, 0.45}, {3.2, 50, 0.9, -0.6}};
  for (const auto& c : cases) {
    TagMap map;
    map.add(tagInFront(7 + checked, c.d, c.yaw, c.x, c.y));
    const MapTag& tag = map.tags()[0];
    const TagView view = viewTag(cam, Pose3::Identity(), tag, nullptr, quietOptions().visibility);
    ASSERT_EQ(view.visibility, TagVisibility::kVisible) << "case " << checked;
    const cv::Mat img = renderer.render(Pose3::Identity(), map, quietOptions(), rng);
    const auto dets = detectDirectly(img);
    ASSERT_EQ(dets.size(), 1u) << "case " << checked;
    EXPECT_EQ(dets[0].id, tag.id);
    const double err = maxCornerError(dets[0].corners, view.corners_px);
    EXPECT_LT(err, 0.5) << "case " << checked << " (distance " << c.d << " m, yaw " << c.yaw << " deg)";
    std::printf("distance %.1f m, yaw %+.0f deg: max corner error %.3f px\n", c.d, c.yaw, err);
    ++checked;
  }
}

// A 180 deg equidistant fisheye (800x800): tags 20..100 deg off the optical
// axis, the last ones beyond 90 deg (behind the camera's centre plane, in the
// image's corners), 2.5 m away (closer, the curved edges bend libapriltag's
// straight-line fit). Drawn through the same model, the independent detector
// finds them where the model projects their corners.
TEST(ImageRenderer, EquidistantFisheyeBeyondNinetyDegrees) {
  RobotSpec robot;
  CameraSpec spec;
  spec.name = "fisheye";
  spec.width_px = spec.height_px = 800;
  spec.model = DistortionModel::kEquidistant;
  spec.hfov_deg = 180.0;
  spec.distortion = {0.01, -0.003, 0.0005, 0.0};
  robot.cameras.push_back(spec);
  const CameraModel cam = buildRig(robot).cameras[0].model;
  CameraImageRenderer renderer(cam, 5);
  sim_internal::Rng rng(12);
  int found = 0;
  for (double theta_deg : {20.0, 45.0, 70.0, 85.0, 95.0, 100.0}) {
    const double th = theta_deg * M_PI / 180.0, az = M_PI / 4.0 + 0.1;
    const Eigen::Vector3d d(std::sin(th) * std::cos(az), std::sin(th) * std::sin(az), std::cos(th));
    MapTag t;
    t.id = 3;
    t.size_m = 0.20;
    const Eigen::Vector3d z = -d;
    const Eigen::Vector3d x = Eigen::Vector3d(0, 1, 0).cross(z).normalized();  // camera y is down
    Eigen::Matrix3d R;
    R.col(0) = x;
    R.col(1) = z.cross(x);
    R.col(2) = z;
    t.T_map_tag.linear() = R;
    t.T_map_tag.translation() = 2.5 * d;
    TagMap map;
    map.add(t);
    const TagView view = viewTag(cam, Pose3::Identity(), map.tags()[0], nullptr, quietOptions().visibility);
    ASSERT_EQ(view.visibility, TagVisibility::kVisible) << theta_deg << " deg off the axis";
    const cv::Mat img = renderer.render(Pose3::Identity(), map, quietOptions(), rng);
    const auto dets = detectDirectly(img);
    ASSERT_EQ(dets.size(), 1u) << theta_deg << " deg off the axis";
    const double err = maxCornerError(dets[0].corners, view.corners_px);
    EXPECT_LT(err, 0.75) << theta_deg << " deg off the axis";
    std::printf("fisheye, %.0f deg off the axis: max corner error %.3f px\n", theta_deg, err);
    ++found;
  }
  EXPECT_EQ(found, 6);
}

// The renderer itself, without a detector: the black border's edges sit
// where the pinhole projection puts them, read from the pixel coverage of
// the edge pixels (no noise, no lighting, no distortion: exact levels).
TEST(ImageRenderer, BorderEdgesFromPixelCoverageMatchTheProjection) {
  CameraIntrinsics k;
  k.width_px = 640;
  k.height_px = 480;
  k.fx = k.fy = 554.26;
  k.cx = 320.8;
  k.cy = 238.7;
  const CameraModel cam(k);
  CameraImageRenderer renderer(cam, 8);
  RenderOptions o = quietOptions();
  o.sensor_noise_grey = 0.0;
  o.lighting_variation = 0.0;
  for (double distance : {1.3, 2.2, 3.7}) {
    TagMap map;
    map.add(tagInFront(4, distance, 0.0, 0.013, -0.021));
    sim_internal::Rng rng(15);
    const cv::Mat img = renderer.render(Pose3::Identity(), map, o, rng);
    const double f = k.fx, half = 0.1, cell = 0.2 / 8.0;
    const double left = k.cx + f * (0.013 - half) / distance, right = k.cx + f * (0.013 + half) / distance;
    // A row through the middle of the top border row of cells (all black).
    const double top = k.cy + f * (-0.021 - half) / distance;
    const int row = static_cast<int>(std::lround(top + 0.5 * f * cell / distance));
    auto at = [&](int x) { return static_cast<double>(img.at<std::uint8_t>(row, x)); };
    const int xl = static_cast<int>(std::lround(left)), xr = static_cast<int>(std::lround(right));
    const double white = at(xl - 3), black = at(xl + 3);
    ASSERT_GT(white - black, 100.0);
    // Pixel x covers [x - 0.5, x + 0.5]; its black fraction gives the edge.
    const double left_measured = xl + 0.5 - (white - at(xl)) / (white - black);
    const double right_measured = xr - 0.5 + (white - at(xr)) / (white - black);
    const double tol = 0.5 / o.supersampling + 0.01;
    EXPECT_NEAR(left_measured, left, tol) << "distance " << distance;
    EXPECT_NEAR(right_measured, right, tol) << "distance " << distance;
  }
}

TEST(ImageRenderer, MotionBlurKeepsCornersCentredOnTheMidExposurePose) {
  const CameraModel cam = leftCamera();
  CameraImageRenderer renderer(cam, 4);
  sim_internal::Rng rng(12);
  TagMap map;
  map.add(tagInFront(3, 2.0, 15, 0.2, 0.1));
  RenderOptions o = quietOptions();
  // The camera turns 0.5 deg/... about its y axis during the exposure: ~5 px of motion.
  const double half_angle = 0.25 * M_PI / 180.0;
  o.T_map_camera_open = Pose3(Eigen::AngleAxisd(-half_angle, Eigen::Vector3d::UnitY()));
  o.T_map_camera_close = Pose3(Eigen::AngleAxisd(half_angle, Eigen::Vector3d::UnitY()));
  const cv::Mat img = renderer.render(Pose3::Identity(), map, o, rng);
  const auto dets = detectDirectly(img);
  ASSERT_EQ(dets.size(), 1u);
  const TagView view = viewTag(cam, Pose3::Identity(), map.tags()[0], nullptr, o.visibility);
  const double err = maxCornerError(dets[0].corners, view.corners_px);
  EXPECT_LT(err, 0.5);
  std::printf("blurred: max corner error %.3f px\n", err);
  // And the blur is really there: the sharp rendering differs.
  sim_internal::Rng rng2(12);
  const cv::Mat sharp = renderer.render(Pose3::Identity(), map, quietOptions(), rng2);
  EXPECT_GT(cv::norm(img, sharp, cv::NORM_INF), 40.0);
}

TEST(ImageRenderer, TagsBreakingTheVisibilityRulesAreNotDrawn) {
  const CameraModel cam = leftCamera();
  CameraImageRenderer renderer(cam, 5);
  sim_internal::Rng rng(13);
  const RenderOptions o = quietOptions();
  for (const MapTag& t : {tagInFront(1, 12.0, 0), tagInFront(2, 3.0, 80), tagInFront(3, -3.0, 0)}) {
    TagMap map;
    map.add(t);
    EXPECT_NE(viewTag(cam, Pose3::Identity(), t, nullptr, o.visibility).visibility, TagVisibility::kVisible);
    EXPECT_TRUE(detectDirectly(renderer.render(Pose3::Identity(), map, o, rng)).empty()) << "tag " << t.id;
  }
}

TEST(ImageRenderer, SpuriousPatternsAreDecodedWhereTheSightingsPutThem) {
  const CameraModel cam = leftCamera();
  sim_internal::Rng rng(14);
  RenderOptions o = quietOptions();
  Sighting s;
  s.family = "tag36h11";
  s.tag_id = 555;
  const double X[4] = {-1, 1, 1, -1}, Y[4] = {-1, -1, 1, 1};
  for (int k = 0; k < 4; ++k) s.corners_px[k] = Eigen::Vector2d(300 + 18 * X[k] + 2 * k, 200 - 18 * Y[k]);
  o.spurious.push_back(s);
  const auto dets = detectDirectly(renderCameraImage(cam, Pose3::Identity(), TagMap(), o, rng));
  ASSERT_EQ(dets.size(), 1u);
  EXPECT_EQ(dets[0].id, 555);
  EXPECT_LT(maxCornerError(dets[0].corners, s.corners_px), 0.5);
}

TEST(ImageRenderer, SameRandomStreamGivesTheSameImage) {
  const CameraModel cam = leftCamera();
  TagMap map;
  map.add(tagInFront(9, 2.5, 10));
  sim_internal::Rng a(99), b(99), c(100);
  CameraImageRenderer renderer(cam, 6);
  const cv::Mat ia = renderer.render(Pose3::Identity(), map, quietOptions(), a);
  const cv::Mat ib = renderer.render(Pose3::Identity(), map, quietOptions(), b);
  const cv::Mat ic = renderer.render(Pose3::Identity(), map, quietOptions(), c);
  EXPECT_EQ(cv::norm(ia, ib, cv::NORM_INF), 0.0);
  EXPECT_GT(cv::norm(ia, ic, cv::NORM_INF), 0.0);
}

}  // namespace
}  // namespace visualloc
