// TagDetector against libapriltag's own reference detections on real photos,
// and against ground truth on rendered images (corner order, pixel convention,
// pose recovery through each camera model).
#include "visualloc/detection/tag_detector.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>

#include <gtest/gtest.h>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "detection/synthetic_tag_image.h"
#include "visualloc/core/error.h"
#include "visualloc/pose/tag_pose.h"

namespace visualloc {
namespace {

namespace fs = std::filesystem;
using synthetic::SyntheticTag;

const std::string kTestImages = std::string(VISUALLOC_SHARED_DATA) + "/apriltag-test-images";

ImageView viewOf(const cv::Mat& m) {
  ImageView v;
  v.width = m.cols;
  v.height = m.rows;
  v.channels = m.channels();
  v.stride_bytes = static_cast<int>(m.step[0]);
  v.data = m.data;
  return v;
}

CameraModel pinholeCamera() {
  CameraIntrinsics k;
  k.width_px = 640;
  k.height_px = 480;
  k.fx = k.fy = 500.0;
  k.cx = 319.5;
  k.cy = 239.5;
  return CameraModel(k);
}

CameraModel plumbBobCamera() {  // EuRoC cam0: strong barrel distortion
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

CameraModel equidistantCamera() {  // 640x480 wide angle (about 100 deg across), tagslam coefficients
  CameraIntrinsics k;
  k.width_px = 640;
  k.height_px = 480;
  k.fx = 400.0;
  k.fy = 400.3;
  k.cx = 322.1;
  k.cy = 236.4;
  k.model = DistortionModel::kEquidistant;
  k.coefficients = {-0.0177484, -0.00281825, 0.00696388, -0.0030704};
  return CameraModel(k);
}

// A tag facing the camera (tag x = optical x, tag y = -optical y), at t [m].
Pose3 frontal(const Eigen::Vector3d& t) {
  Pose3 T = Pose3::Identity();
  T.linear() << 1, 0, 0, 0, -1, 0, 0, 0, -1;
  T.translation() = t;
  return T;
}

// ---------------------------------------------------------------- real data

struct ReferenceDetection {
  int id;
  TagCornersPx corners;  // libapriltag's convention (pixel centres at +0.5)
};

std::vector<ReferenceDetection> readReference(const std::string& path) {
  std::ifstream in(path);
  std::vector<ReferenceDetection> out;
  std::string line;
  while (std::getline(in, line)) {
    if (line.empty()) continue;
    ReferenceDetection d;
    double v[8];
    if (std::sscanf(line.c_str(), "%d, (%lf %lf), (%lf %lf), (%lf %lf), (%lf %lf)", &d.id, &v[0], &v[1], &v[2],
                    &v[3], &v[4], &v[5], &v[6], &v[7]) != 9) {
      ADD_FAILURE() << path << ": unreadable line '" << line << "'";
      continue;
    }
    for (int k = 0; k < 4; ++k) d.corners[k] = Eigen::Vector2d(v[2 * k], v[2 * k + 1]);
    out.push_back(d);
  }
  return out;
}

Eigen::Vector2d meanOf(const TagCornersPx& c) { return (c[0] + c[1] + c[2] + c[3]) / 4.0; }

// The settings libapriltag's reference files were made with (their README):
// quad_decimate 1, refine_edges false, the rest at libapriltag's defaults
// (which correct up to 2 bits).
DetectorOptions referenceOptions() {
  DetectorOptions o;
  o.families = {"tag36h11"};
  o.decimate = 1.0f;
  o.refine_edges = false;
  o.blur_sigma = 0.0f;
  o.sharpening = 0.25;
  o.max_hamming = 2;
  return o;
}

// The reference files were made by libapriltag 3.4 (upstream, 2024), whose
// own test accepts 0.1 px per coordinate. libapriltag 3.3 (Debian 12) differs
// from 3.4 in how quad clusters collect their points (3.4 stopped adding
// duplicate points), which moves the line fits of a few tags: measured with
// 3.3, the median coordinate differs by 1e-4 px and three tags of 47 by
// 0.10-0.14 px. So: 0.1 px with >= 3.4, 0.15 px with older releases, and in
// both cases 90 % of the coordinates within 0.01 px (the bulk is identical).
#if VISUALLOC_APRILTAG_VERSION_MAJOR > 3 || (VISUALLOC_APRILTAG_VERSION_MAJOR == 3 && VISUALLOC_APRILTAG_VERSION_MINOR >= 4)
constexpr double kReferenceTolerancePx = 0.1;
#else
constexpr double kReferenceTolerancePx = 0.15;
#endif

TEST(TagDetectorRealData, MatchesLibapriltagReferenceCorners) {
  if (!fs::is_directory(kTestImages)) GTEST_SKIP() << "real test images absent: " << kTestImages;
  const TagDetector detector(referenceOptions());
  int images = 0, tags = 0;
  double max_err = 0.0;
  std::vector<double> errors;
  for (const auto& entry : fs::directory_iterator(kTestImages)) {
    if (entry.path().extension() != ".jpg") continue;
    const std::string jpg = entry.path().string();
    const std::string txt = entry.path().parent_path() / (entry.path().stem().string() + ".txt");
    SCOPED_TRACE(jpg);
    const auto ref = readReference(txt);
    ASSERT_FALSE(ref.empty()) << txt;
    const cv::Mat grey = cv::imread(jpg, cv::IMREAD_GRAYSCALE);
    ASSERT_FALSE(grey.empty());
    const auto dets = detector.detect(viewOf(grey));
    ASSERT_EQ(dets.size(), ref.size()) << "detection count";
    ++images;
    for (const auto& r : ref) {
      // Reference corners in our convention: libapriltag's minus 0.5.
      TagCornersPx want = r.corners;
      for (auto& c : want) c -= Eigen::Vector2d(0.5, 0.5);
      const TagDetection* best = nullptr;
      for (const auto& d : dets)
        if (!best || (d.center_px - meanOf(want)).norm() < (best->center_px - meanOf(want)).norm()) best = &d;
      ASSERT_NE(best, nullptr);
      EXPECT_EQ(best->family, "tag36h11");
      EXPECT_EQ(best->id, r.id);
      for (int k = 0; k < 4; ++k) {
        const Eigen::Vector2d e = best->corners_px[k] - want[k];
        max_err = std::max({max_err, std::abs(e.x()), std::abs(e.y())});
        errors.push_back(std::abs(e.x()));
        errors.push_back(std::abs(e.y()));
        EXPECT_LT(std::abs(e.x()), kReferenceTolerancePx) << "corner " << k << " at " << want[k].transpose();
        EXPECT_LT(std::abs(e.y()), kReferenceTolerancePx) << "corner " << k << " at " << want[k].transpose();
      }
      ++tags;
    }
  }
  EXPECT_EQ(images, 3);
  ASSERT_FALSE(errors.empty());
  std::sort(errors.begin(), errors.end());
  const double median = errors[errors.size() / 2], p90 = errors[errors.size() * 9 / 10];
  EXPECT_LT(p90, 0.01);
  std::printf("[ figures  ] %d images, %d tags, |corner - reference| per coordinate: median %.5f, "
              "90%% %.5f, max %.4f px\n", images, tags, median, p90, max_err);
}

TEST(TagDetectorRealData, BgrGivesTheSameResultAsGrey) {
  if (!fs::is_directory(kTestImages)) GTEST_SKIP() << "real test images absent: " << kTestImages;
  const cv::Mat bgr = cv::imread(kTestImages + "/34085369442_304b6bafd9_c.jpg", cv::IMREAD_COLOR);
  ASSERT_FALSE(bgr.empty());
  ASSERT_EQ(bgr.channels(), 3);
  cv::Mat grey;
  cv::cvtColor(bgr, grey, cv::COLOR_BGR2GRAY);
  const TagDetector detector(referenceOptions());
  const auto a = detector.detect(viewOf(bgr));
  const auto b = detector.detect(viewOf(grey));
  ASSERT_EQ(a.size(), b.size());
  ASSERT_GT(a.size(), 10u);
  for (std::size_t i = 0; i < a.size(); ++i) {
    EXPECT_EQ(a[i].id, b[i].id);
    for (int k = 0; k < 4; ++k) EXPECT_EQ(a[i].corners_px[k], b[i].corners_px[k]);
  }
}

// Guided detection: each tag found again in a region around it (15 px
// margin), with the same corners (measured: median 2e-5 px, max 0.09 px).
TEST(TagDetectorRealData, MatchesInRegionsOfInterest) {
  if (!fs::is_directory(kTestImages)) GTEST_SKIP() << "real test images absent: " << kTestImages;
  const TagDetector detector;
  int checked = 0;
  double max_err = 0.0;
  for (const auto& entry : fs::directory_iterator(kTestImages)) {
    if (entry.path().extension() != ".jpg") continue;
    const cv::Mat grey = cv::imread(entry.path().string(), cv::IMREAD_GRAYSCALE);
    ASSERT_FALSE(grey.empty());
    for (const auto& full : detector.detect(viewOf(grey))) {
      Eigen::Vector2d lo = full.corners_px[0], hi = full.corners_px[0];
      for (const auto& c : full.corners_px) {
        lo = lo.cwiseMin(c);
        hi = hi.cwiseMax(c);
      }
      const int m = 15;
      const auto dets = detector.detect(viewOf(grey), static_cast<int>(lo.x()) - m, static_cast<int>(lo.y()) - m,
                                        static_cast<int>(hi.x() - lo.x()) + 2 * m,
                                        static_cast<int>(hi.y() - lo.y()) + 2 * m);
      const TagDetection* same = nullptr;
      for (const auto& d : dets)
        if (d.id == full.id && (d.center_px - full.center_px).norm() < 1.0) same = &d;
      ASSERT_NE(same, nullptr) << entry.path() << " tag at " << full.center_px.transpose();
      for (int k = 0; k < 4; ++k) {
        max_err = std::max(max_err, (same->corners_px[k] - full.corners_px[k]).norm());
        EXPECT_LT((same->corners_px[k] - full.corners_px[k]).norm(), 0.1);
      }
      ++checked;
    }
  }
  EXPECT_GT(checked, 40);
  std::printf("[ figures  ] %d tags re-detected in regions of interest: max corner change %.4f px\n", checked,
              max_err);
}

// ---------------------------------------------------------- synthetic images

// A frontal tag through a pinhole camera: the projected corners are known
// exactly, and the image's "bottom-left" is the tag's (-s/2, -s/2).
TEST(TagDetectorSynthetic, CornerOrderAndPixelConvention) {
  const CameraModel cam = pinholeCamera();
  // Slightly rotated about the optical axis, so that no edge lies on a pixel row.
  Pose3 T = frontal(Eigen::Vector3d(0.05, -0.03, 1.0));
  T.linear() = T.linear() * Eigen::AngleAxisd(0.2, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  const double size = 0.2;
  const cv::Mat img = synthetic::renderTags(cam, {SyntheticTag{"tag36h11", 42, size, T}});
  const TagDetector detector;  // defaults: tag36h11, refine_edges
  const auto dets = detector.detect(viewOf(img));
  ASSERT_EQ(dets.size(), 1u);
  EXPECT_EQ(dets[0].id, 42);
  EXPECT_EQ(dets[0].family, "tag36h11");
  EXPECT_EQ(dets[0].hamming, 0);
  double max_err = 0.0;
  for (int k = 0; k < 4; ++k) {
    Eigen::Vector2d want;
    ASSERT_TRUE(cam.project(T * tagCornerInTag(k, size), &want));
    max_err = std::max(max_err, (dets[0].corners_px[k] - want).norm());
    EXPECT_LT((dets[0].corners_px[k] - want).norm(), 0.1) << "corner " << k;
  }
  // Image y points down: corner 0 (bottom-left) has the larger y and smaller x
  // than corner 2 (top-right); going 0->1->2->3 is clockwise in the image.
  const auto& c = dets[0].corners_px;
  EXPECT_GT(c[0].y(), c[3].y());
  EXPECT_LT(c[0].x(), c[1].x());
  EXPECT_GT(c[1].y(), c[2].y());
  EXPECT_GT(c[2].x(), c[3].x());
  const Eigen::Vector2d e1 = c[1] - c[0], e2 = c[2] - c[1];
  EXPECT_LT(e1.x() * e2.y() - e1.y() * e2.x(), 0.0) << "clockwise on screen = counter-clockwise seen in the tag frame";
  Eigen::Vector2d centre;
  ASSERT_TRUE(cam.project(T.translation(), &centre));
  EXPECT_LT((dets[0].center_px - centre).norm(), 0.1);
  std::printf("[ figures  ] synthetic frontal tag: max corner error %.4f px\n", max_err);
}

TEST(TagDetectorSynthetic, BgrGivesTheSameResultAsGrey) {
  const CameraModel cam = pinholeCamera();
  const cv::Mat grey_render = synthetic::renderTags(
      cam, {SyntheticTag{"tag36h11", 5, 0.2, frontal(Eigen::Vector3d(-0.1, 0.05, 1.2))}}, {60, 2.0, 3, 0.0, 1});
  // A tinted colour image; the detector must see exactly what cvtColor gives.
  std::vector<cv::Mat> ch = {grey_render * 0.8, grey_render, grey_render * 0.9 + 20};
  cv::Mat bgr, grey;
  cv::merge(ch, bgr);
  cv::cvtColor(bgr, grey, cv::COLOR_BGR2GRAY);
  const TagDetector detector;
  const auto a = detector.detect(viewOf(bgr));
  const auto b = detector.detect(viewOf(grey));
  ASSERT_EQ(a.size(), 1u);
  ASSERT_EQ(b.size(), 1u);
  for (int k = 0; k < 4; ++k) EXPECT_EQ(a[0].corners_px[k], b[0].corners_px[k]);
}

TEST(TagDetector, ImageSizeAndFormatErrors) {
  const TagDetector detector;
  cv::Mat ok(8, 8, CV_8UC1, cv::Scalar(128));
  EXPECT_NO_THROW(detector.detect(viewOf(ok)));
  EXPECT_TRUE(detector.detect(viewOf(ok)).empty());
  EXPECT_THROW(detector.detect(ImageView{}), InputError);
  cv::Mat small(7, 100, CV_8UC1, cv::Scalar(128));
  EXPECT_THROW(detector.detect(viewOf(small)), InputError);
  cv::Mat narrow(100, 7, CV_8UC1, cv::Scalar(128));
  EXPECT_THROW(detector.detect(viewOf(narrow)), InputError);
  cv::Mat two(50, 50, CV_8UC2, cv::Scalar(1, 2));
  EXPECT_THROW(detector.detect(viewOf(two)), InputError);
  cv::Mat four(50, 50, CV_8UC4, cv::Scalar(1, 2, 3, 4));
  EXPECT_THROW(detector.detect(viewOf(four)), InputError);
  ImageView short_stride = viewOf(ok);
  short_stride.stride_bytes = 4;
  EXPECT_THROW(detector.detect(short_stride), InputError);
  ImageView null_data = viewOf(ok);
  null_data.data = nullptr;
  EXPECT_THROW(detector.detect(null_data), InputError);
  try {
    detector.detect(viewOf(small));
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("8x8"), std::string::npos) << e.what();
  }
}

TEST(TagDetector, OptionsAreValidated) {
  auto with = [](auto change) {
    DetectorOptions o;
    change(o);
    return o;
  };
  EXPECT_THROW(TagDetector(with([](DetectorOptions& o) { o.families = {}; })), InputError);
  EXPECT_THROW(TagDetector(with([](DetectorOptions& o) { o.families = {"tag36h10"}; })), InputError);
  EXPECT_THROW(TagDetector(with([](DetectorOptions& o) { o.families = {"tag36h11", "tag36h11"}; })), InputError);
  EXPECT_THROW(TagDetector(with([](DetectorOptions& o) { o.decimate = 0.5f; })), InputError);
  EXPECT_THROW(TagDetector(with([](DetectorOptions& o) { o.decimate = NAN; })), InputError);
  EXPECT_THROW(TagDetector(with([](DetectorOptions& o) { o.threads = 0; })), InputError);
  EXPECT_THROW(TagDetector(with([](DetectorOptions& o) { o.sharpening = -1; })), InputError);
  EXPECT_THROW(TagDetector(with([](DetectorOptions& o) { o.min_decision_margin = -1; })), InputError);
  EXPECT_THROW(TagDetector(with([](DetectorOptions& o) { o.max_hamming = 3; })), InputError);
  EXPECT_THROW(TagDetector(with([](DetectorOptions& o) { o.max_hamming = -1; })), InputError);
  EXPECT_NO_THROW(TagDetector(with([](DetectorOptions& o) { o.families = supportedTagFamilies(); })));
  EXPECT_EQ(supportedTagFamilies().size(), 4u);
}

TEST(TagDetectorSynthetic, SeveralFamiliesAtOnce) {
  const CameraModel cam = pinholeCamera();
  const std::vector<SyntheticTag> tags = {
      {"tag36h11", 17, 0.15, frontal(Eigen::Vector3d(-0.25, -0.15, 1.5))},
      {"tag25h9", 7, 0.15, frontal(Eigen::Vector3d(0.25, -0.15, 1.5))},
      {"tag16h5", 3, 0.15, frontal(Eigen::Vector3d(-0.25, 0.17, 1.5))},
      {"tagStandard41h12", 123, 0.15, frontal(Eigen::Vector3d(0.25, 0.17, 1.5))},
  };
  const cv::Mat img = synthetic::renderTags(cam, tags);
  DetectorOptions o;
  o.families = {"tag36h11", "tag25h9", "tag16h5", "tagStandard41h12"};
  o.max_hamming = 0;
  const TagDetector detector(o);
  const auto dets = detector.detect(viewOf(img));
  for (const auto& t : tags) {
    Eigen::Vector2d centre;
    ASSERT_TRUE(cam.project(t.T_camera_tag.translation(), &centre));
    int found = 0;
    for (const auto& d : dets)
      if (d.family == t.family && d.id == t.id && (d.center_px - centre).norm() < 0.5) ++found;
    EXPECT_EQ(found, 1) << t.family << " " << t.id;
  }
  EXPECT_EQ(dets.size(), tags.size());
  // Sorted by family in the order of the options.
  for (std::size_t i = 0; i < dets.size(); ++i) EXPECT_EQ(dets[i].family, o.families[i]);
}

TEST(TagDetectorSynthetic, WeakDecodesAreDropped) {
  const CameraModel cam = pinholeCamera();
  const double size = 0.2, z = 1.0;
  const Pose3 T = frontal(Eigen::Vector3d(0, 0, z));
  cv::Mat img = synthetic::renderTags(cam, {SyntheticTag{"tag36h11", 0, size, T}});
  // Invert one data cell (bitmap row 2, column 2: the first inside the black
  // border) so that the code has one bit wrong.
  int width_at_border = 0, total_width = 0;
  synthetic::familyGeometry("tag36h11", &width_at_border, &total_width);
  const double cell_m = size / width_at_border, half = 0.5 * total_width * cell_m;
  Eigen::Vector2d a, b;
  ASSERT_TRUE(cam.project(T * Eigen::Vector3d(-half + 2 * cell_m, half - 2 * cell_m, 0), &a));
  ASSERT_TRUE(cam.project(T * Eigen::Vector3d(-half + 3 * cell_m, half - 3 * cell_m, 0), &b));
  const cv::Rect cell(cv::Point(static_cast<int>(std::ceil(a.x())), static_cast<int>(std::ceil(a.y()))),
                      cv::Point(static_cast<int>(std::floor(b.x())), static_cast<int>(std::floor(b.y()))));
  cv::Mat region = img(cell);
  region = cv::Scalar(255) - region;

  DetectorOptions o;
  o.max_hamming = 1;
  const auto one_bit = TagDetector(o).detect(viewOf(img));
  ASSERT_EQ(one_bit.size(), 1u);
  EXPECT_EQ(one_bit[0].id, 0);
  EXPECT_EQ(one_bit[0].hamming, 1);
  o.max_hamming = 0;
  EXPECT_TRUE(TagDetector(o).detect(viewOf(img)).empty()) << "a 1-bit error must be dropped at max_hamming 0";

  o.max_hamming = 1;
  o.min_decision_margin = one_bit[0].decision_margin + 1.0;
  EXPECT_TRUE(TagDetector(o).detect(viewOf(img)).empty()) << "margin below min_decision_margin must be dropped";
  o.min_decision_margin = one_bit[0].decision_margin - 1.0;
  EXPECT_EQ(TagDetector(o).detect(viewOf(img)).size(), 1u);
}

TEST(TagDetectorSynthetic, RegionOfInterestReturnsFullImagePixels) {
  const CameraModel cam = pinholeCamera();
  const std::vector<SyntheticTag> tags = {{"tag36h11", 1, 0.2, frontal(Eigen::Vector3d(-0.3, 0.0, 1.5))},
                                          {"tag36h11", 2, 0.2, frontal(Eigen::Vector3d(0.3, 0.05, 1.5))}};
  const cv::Mat img = synthetic::renderTags(cam, tags);
  const TagDetector detector;
  const auto full = detector.detect(viewOf(img));
  ASSERT_EQ(full.size(), 2u);
  ASSERT_EQ(full[1].id, 2);
  // Tag 2 is around x = 420 px; the region holds it and not tag 1.
  const auto roi = detector.detect(viewOf(img), 340, 150, 200, 180);
  ASSERT_EQ(roi.size(), 1u);
  EXPECT_EQ(roi[0].id, 2);
  // The same corners as the full-image detection, up to the order in which
  // libapriltag collects a quad's edge points (it depends on where the region
  // starts; ties in its sort by slope are many in a rendered image: up to
  // 0.15 px measured here; on real photos, MatchesInRegionsOfInterest).
  for (int k = 0; k < 4; ++k) EXPECT_LT((roi[0].corners_px[k] - full[1].corners_px[k]).norm(), 0.2) << k;
  EXPECT_LT((roi[0].center_px - full[1].center_px).norm(), 0.2);
  // Also off the grid and with decimation.
  DetectorOptions d2;
  d2.decimate = 2.0f;
  const TagDetector decimating(d2);
  const auto full2 = decimating.detect(viewOf(img));
  const auto roi2 = decimating.detect(viewOf(img), 343, 151, 197, 179);
  ASSERT_EQ(full2.size(), 2u);
  ASSERT_EQ(roi2.size(), 1u);
  for (int k = 0; k < 4; ++k) EXPECT_LT((roi2[0].corners_px[k] - full2[1].corners_px[k]).norm(), 0.2) << k;
  // A region that starts at the image origin sees exactly what the full image does.
  const auto same_origin = detector.detect(viewOf(img), 0, 0, 600, 400);
  ASSERT_EQ(same_origin.size(), 2u);
  for (int k = 0; k < 4; ++k) EXPECT_EQ(same_origin[1].corners_px[k], full[1].corners_px[k]) << k;
  // A region reaching past the image is clipped to it.
  const auto clipped = detector.detect(viewOf(img), 340, -100, 1000, 1000);
  ASSERT_EQ(clipped.size(), 1u);
  EXPECT_LT((clipped[0].corners_px[0] - full[1].corners_px[0]).norm(), 0.2);
  // Nothing left after clipping, or a sliver: no detections, no error.
  EXPECT_TRUE(detector.detect(viewOf(img), 700, 0, 100, 100).empty());
  EXPECT_TRUE(detector.detect(viewOf(img), 636, 0, 100, 100).empty());
  EXPECT_THROW(detector.detect(viewOf(img), 0, 0, 0, 10), InputError);
  EXPECT_THROW(detector.detect(viewOf(img), 0, 0, 10, -1), InputError);
}

TEST(TagDetectorSynthetic, CallerImageIsNotModifiedByBlur) {
  const CameraModel cam = pinholeCamera();
  const cv::Mat img = synthetic::renderTags(cam, {SyntheticTag{"tag36h11", 9, 0.2, frontal(Eigen::Vector3d(0, 0, 1))}});
  const cv::Mat before = img.clone();
  DetectorOptions o;
  o.blur_sigma = 0.8f;  // libapriltag blurs its input in place at decimate 1
  EXPECT_EQ(TagDetector(o).detect(viewOf(img)).size(), 1u);
  EXPECT_EQ(cv::norm(img, before, cv::NORM_INF), 0.0);
}

// The acceptance test: render a tag with a known pose through each
// camera model, detect it, recover the pose: translation within 1 cm at 2 m,
// rotation within 1 deg.
//
// A known limit, measured here: libapriltag fits straight lines to the tag's
// edges, which a fisheye bends. For a 0.2 m tag at 2 m seen 25 deg off axis
// through the equidistant lens below (56 px across) that biases a corner by up
// to 0.3 px and the range by 1.0-1.6 cm (the pinhole render of the same pose:
// 0.03 px, 0.3 mm). That one case is held to 2 cm.
struct PoseCase {
  Eigen::Vector3d t;
  Eigen::Vector3d tilt_axis;
  double tilt_rad;
  double max_translation_m;
};

void checkPoseRecovery(const CameraModel& cam, const char* name, const std::vector<PoseCase>& cases) {
  const double size = 0.2;
  const TagDetector detector;
  for (const auto& c : cases) {
    Pose3 truth = frontal(c.t);
    truth.linear() = truth.linear() * Eigen::AngleAxisd(c.tilt_rad, c.tilt_axis.normalized()).toRotationMatrix();
    const cv::Mat img = synthetic::renderTags(cam, {SyntheticTag{"tag36h11", 3, size, truth}});
    const auto dets = detector.detect(viewOf(img));
    ASSERT_EQ(dets.size(), 1u) << name << " at " << c.t.transpose();
    const auto cands = solveTagPoseCandidates(cam, dets[0].corners_px, size);
    ASSERT_FALSE(cands.empty());
    const Pose3& got = cands[0].T_camera_tag;
    const double dt = (got.translation() - truth.translation()).norm();
    const double dr = rotationAngleBetween(got.linear(), truth.linear()) * 180.0 / M_PI;
    EXPECT_LT(dt, c.max_translation_m) << name << " at " << c.t.transpose();
    EXPECT_LT(dr, 1.0) << name << " at " << c.t.transpose();
    std::printf("[ figures  ] %s tag at %.2f m, %.0f deg off axis: translation error %.4f m, rotation error %.3f deg, "
                "rms %.3f px\n",
                name, truth.translation().norm(),
                std::acos(truth.translation().normalized().z()) * 180.0 / M_PI, dt, dr, cands[0].reprojection_rms_px);
  }
}

// About 2 m away: on the axis, and off it (where the distortion is strong), tilted.
const PoseCase kCentre{{0.0, 0.0, 2.0}, {0, 1, 0}, 0.5, 0.01};
const PoseCase kRight{{0.8, 0.3, 1.85}, {1, 1, 0}, 0.6, 0.01};
const PoseCase kLeft{{-0.9, -0.4, 1.75}, {1, -0.3, 0}, 0.7, 0.01};

TEST(TagDetectorSynthetic, PoseRecoveryPlumbBob) {
  checkPoseRecovery(plumbBobCamera(), "plumb_bob", {kCentre, kRight, kLeft});
}
TEST(TagDetectorSynthetic, PoseRecoveryEquidistant) {
  PoseCase right_bent_edges = kRight;
  right_bent_edges.max_translation_m = 0.02;  // see above
  checkPoseRecovery(equidistantCamera(), "equidistant", {kCentre, right_bent_edges, kLeft});
}

}  // namespace
}  // namespace visualloc
