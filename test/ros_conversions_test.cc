// The node's conversion helpers against independent references: Eigen for
// poses, the ROS covariance layout written out by hand, OpenCV's cvtColor for
// image encodings, the core's own CSV reader for the sightings log.
#include <atomic>
#include <chrono>
#include <condition_variable>
#include <cstdio>
#include <filesystem>
#include <mutex>
#include <thread>

#include <gtest/gtest.h>
#include <opencv2/imgproc.hpp>
#include <sensor_msgs/image_encodings.h>

#include "image_conversion.h"
#include "latest_worker.h"
#include "msg_conversion.h"
#include "sightings_log.h"
#include "time_conversion.h"
#include "visualloc/io/csv_files.h"

namespace visualloc_ros {
namespace {

namespace enc = sensor_msgs::image_encodings;

TEST(MsgConversion, QuaternionFieldsAreNamedXyzw) {
  // 90 degrees about z: (x, y, z, w) = (0, 0, sin 45, cos 45).
  const visualloc::Pose3 T = visualloc::makePose(Eigen::Vector3d(1, 2, 3),
                                                 Eigen::Quaterniond(Eigen::AngleAxisd(M_PI / 2, Eigen::Vector3d::UnitZ())));
  const geometry_msgs::Pose p = toRosPose(T);
  EXPECT_NEAR(p.orientation.x, 0.0, 1e-12);
  EXPECT_NEAR(p.orientation.y, 0.0, 1e-12);
  EXPECT_NEAR(p.orientation.z, std::sqrt(0.5), 1e-12);
  EXPECT_NEAR(p.orientation.w, std::sqrt(0.5), 1e-12);
  EXPECT_DOUBLE_EQ(p.position.x, 1.0);
  EXPECT_DOUBLE_EQ(p.position.z, 3.0);
}

TEST(MsgConversion, PoseRoundTripAndRejection) {
  const visualloc::Pose3 T = visualloc::makePose(
      Eigen::Vector3d(-4.5, 0.25, 1.0), Eigen::Quaterniond(0.3, -0.2, 0.9, 0.1).normalized());
  visualloc::Pose3 back;
  ASSERT_TRUE(fromRosPose(toRosPose(T), &back));
  EXPECT_TRUE(back.isApprox(T, 1e-12));
  ASSERT_TRUE(fromRosTransform(toRosTransform(T), &back));
  EXPECT_TRUE(back.isApprox(T, 1e-12));

  geometry_msgs::Pose bad = toRosPose(T);
  bad.position.y = std::nan("");
  EXPECT_FALSE(fromRosPose(bad, &back));
  geometry_msgs::Pose zero_q;
  zero_q.orientation.w = 0.0;
  EXPECT_FALSE(fromRosPose(zero_q, &back));
  geometry_msgs::Pose unnormalized;
  unnormalized.orientation.w = 2.0;  // accepted, normalized
  ASSERT_TRUE(fromRosPose(unnormalized, &back));
  EXPECT_TRUE(back.rotation().isApprox(Eigen::Matrix3d::Identity()));
}

TEST(MsgConversion, CovarianceInRosOrder) {
  visualloc::Cov3 c;
  c << 0.04, 0.01, 0.002,  //
      0.01, 0.09, 0.003,   //
      0.002, 0.003, 0.0025;
  const boost::array<double, 36> r = toRosCovariance(c, 1e-6);
  // Row-major 6x6 over (x, y, z, rot_x, rot_y, rot_z): yaw is index 5.
  EXPECT_DOUBLE_EQ(r[0 * 6 + 0], 0.04);
  EXPECT_DOUBLE_EQ(r[0 * 6 + 1], 0.01);
  EXPECT_DOUBLE_EQ(r[1 * 6 + 1], 0.09);
  EXPECT_DOUBLE_EQ(r[0 * 6 + 5], 0.002);
  EXPECT_DOUBLE_EQ(r[5 * 6 + 0], 0.002);
  EXPECT_DOUBLE_EQ(r[1 * 6 + 5], 0.003);
  EXPECT_DOUBLE_EQ(r[5 * 6 + 5], 0.0025);
  for (int k : {2, 3, 4}) EXPECT_DOUBLE_EQ(r[k * 6 + k], 1e-6) << "unobserved dof " << k;
  EXPECT_DOUBLE_EQ(r[2 * 6 + 0], 0.0);
  EXPECT_TRUE(planarFromRosCovariance(r).isApprox(c));
}

TEST(MsgConversion, TimeRoundTrip) {
  const visualloc::TimeNs t = 1234567890123456789LL;
  EXPECT_EQ(toTimeNs(toRosTime(t)), t);
  EXPECT_EQ(toRosTime(t).sec, 1234567890u);
  EXPECT_EQ(toRosTime(t).nsec, 123456789u);
  EXPECT_TRUE(toRosTime(-5).isZero());
}

TEST(MsgConversion, CameraInfoRoundTrip) {
  visualloc::CameraIntrinsics k;
  k.width_px = 640;
  k.height_px = 480;
  k.fx = 500.5;
  k.fy = 501.5;
  k.cx = 319.25;
  k.cy = 241.75;
  k.model = visualloc::DistortionModel::kPlumbBob;
  k.coefficients = {-0.28, 0.07, 0.001, -0.0005, 0.0};
  const sensor_msgs::CameraInfo info = toRosCameraInfo(k);
  EXPECT_EQ(info.distortion_model, "plumb_bob");
  EXPECT_DOUBLE_EQ(info.K[0], 500.5);
  EXPECT_DOUBLE_EQ(info.K[2], 319.25);
  EXPECT_DOUBLE_EQ(info.K[4], 501.5);
  EXPECT_DOUBLE_EQ(info.K[5], 241.75);
  EXPECT_DOUBLE_EQ(info.P[0], 500.5);
  EXPECT_DOUBLE_EQ(info.P[6], 241.75);
  visualloc::CameraIntrinsics back;
  std::string error;
  ASSERT_TRUE(fromRosCameraInfo(info, &back, &error)) << error;
  EXPECT_EQ(back.width_px, 640);
  EXPECT_EQ(back.model, visualloc::DistortionModel::kPlumbBob);
  EXPECT_EQ(back.coefficients, k.coefficients);

  sensor_msgs::CameraInfo fisheye = info;
  fisheye.distortion_model = "equidistant";
  fisheye.D = {0.1, 0.01, -0.002, 0.0003};
  ASSERT_TRUE(fromRosCameraInfo(fisheye, &back, &error)) << error;
  EXPECT_EQ(back.model, visualloc::DistortionModel::kEquidistant);

  sensor_msgs::CameraInfo rational = info;
  rational.distortion_model = "rational_polynomial";
  rational.D = {0.1, 0.01, 0, 0, 0, 0.2, 0, 0};
  EXPECT_FALSE(fromRosCameraInfo(rational, &back, &error));
  EXPECT_NE(error.find("rational_polynomial"), std::string::npos) << error;
  sensor_msgs::CameraInfo binned = info;
  binned.binning_x = 2;
  EXPECT_FALSE(fromRosCameraInfo(binned, &back, &error));
  sensor_msgs::CameraInfo empty;
  EXPECT_FALSE(fromRosCameraInfo(empty, &back, &error));
}

sensor_msgs::Image makeImage(const cv::Mat& m, const std::string& encoding) {
  sensor_msgs::Image msg;
  msg.width = m.cols;
  msg.height = m.rows;
  msg.encoding = encoding;
  msg.step = static_cast<uint32_t>(m.cols * m.elemSize());
  msg.data.resize(msg.step * m.rows);
  for (int r = 0; r < m.rows; ++r) std::memcpy(&msg.data[r * msg.step], m.ptr(r), msg.step);
  return msg;
}

cv::Mat testPattern() {
  cv::Mat bgr(48, 64, CV_8UC3);
  for (int r = 0; r < bgr.rows; ++r) {
    for (int c = 0; c < bgr.cols; ++c) bgr.at<cv::Vec3b>(r, c) = cv::Vec3b(4 * c, 5 * r, (3 * r + 2 * c) % 256);
  }
  return bgr;
}

TEST(ImageConversion, ColourEncodingsMatchOpenCv) {
  const cv::Mat bgr = testPattern();
  cv::Mat expected;
  cv::cvtColor(bgr, expected, cv::COLOR_BGR2GRAY);
  cv::Mat grey;
  std::string error;
  ASSERT_TRUE(toGreyImage(makeImage(bgr, enc::BGR8), &grey, &error)) << error;
  EXPECT_EQ(cv::norm(grey, expected, cv::NORM_INF), 0.0);
  cv::Mat rgb;
  cv::cvtColor(bgr, rgb, cv::COLOR_BGR2RGB);
  ASSERT_TRUE(toGreyImage(makeImage(rgb, enc::RGB8), &grey, &error)) << error;
  EXPECT_EQ(cv::norm(grey, expected, cv::NORM_INF), 0.0) << "rgb8 must not be read as bgr8";
  cv::Mat bgra;
  cv::cvtColor(bgr, bgra, cv::COLOR_BGR2BGRA);
  ASSERT_TRUE(toGreyImage(makeImage(bgra, enc::BGRA8), &grey, &error)) << error;
  EXPECT_EQ(cv::norm(grey, expected, cv::NORM_INF), 0.0);
}

TEST(ImageConversion, Mono8IsSharedAndMono16Scaled) {
  cv::Mat mono;
  cv::cvtColor(testPattern(), mono, cv::COLOR_BGR2GRAY);
  const sensor_msgs::Image m8 = makeImage(mono, enc::MONO8);
  cv::Mat grey;
  std::string error;
  ASSERT_TRUE(toGreyImage(m8, &grey, &error)) << error;
  EXPECT_EQ(grey.data, m8.data.data()) << "mono8 should not be copied";

  cv::Mat m12;  // 12 significant bits, as many industrial cameras
  mono.convertTo(m12, CV_16UC1, 16.0);
  double max8 = 0.0;
  cv::minMaxLoc(mono, nullptr, &max8);
  ASSERT_TRUE(toGreyImage(makeImage(m12, enc::MONO16), &grey, &error)) << error;
  cv::Mat expected;
  m12.convertTo(expected, CV_8UC1, 255.0 / (16.0 * max8));
  EXPECT_LE(cv::norm(grey, expected, cv::NORM_INF), 1.0);
  double max_out = 0.0;
  cv::minMaxLoc(grey, nullptr, &max_out);
  EXPECT_EQ(max_out, 255.0) << "the image's maximum maps to 255";

  sensor_msgs::Image be = makeImage(m12, enc::MONO16);  // same values, big-endian bytes
  be.is_bigendian = true;
  for (std::size_t i = 0; i + 1 < be.data.size(); i += 2) std::swap(be.data[i], be.data[i + 1]);
  cv::Mat grey_be;
  ASSERT_TRUE(toGreyImage(be, &grey_be, &error)) << error;
  EXPECT_EQ(cv::norm(grey_be, grey, cv::NORM_INF), 0.0);
}

TEST(ImageConversion, MalformedImagesAreRefusedWithAReason) {
  cv::Mat grey;
  std::string error;
  sensor_msgs::Image zero;
  zero.encoding = enc::MONO8;
  EXPECT_FALSE(toGreyImage(zero, &grey, &error));
  EXPECT_NE(error.find("zero-size"), std::string::npos) << error;

  sensor_msgs::Image truncated = makeImage(cv::Mat(48, 64, CV_8UC1, cv::Scalar(7)), enc::MONO8);
  truncated.data.resize(100);
  EXPECT_FALSE(toGreyImage(truncated, &grey, &error));
  EXPECT_NE(error.find("truncated"), std::string::npos) << error;

  sensor_msgs::Image short_step = makeImage(testPattern(), enc::BGR8);
  short_step.step = 64;  // less than width * 3
  EXPECT_FALSE(toGreyImage(short_step, &grey, &error));
  EXPECT_NE(error.find("step"), std::string::npos) << error;

  sensor_msgs::Image unknown = makeImage(cv::Mat(48, 64, CV_8UC1, cv::Scalar(7)), "no_such_encoding");
  EXPECT_FALSE(toGreyImage(unknown, &grey, &error));
  EXPECT_NE(error.find("no_such_encoding"), std::string::npos) << error;

  // A Bayer image goes through cv_bridge and comes out grey.
  sensor_msgs::Image bayer = makeImage(cv::Mat(48, 64, CV_8UC1, cv::Scalar(100)), enc::BAYER_RGGB8);
  ASSERT_TRUE(toGreyImage(bayer, &grey, &error)) << error;
  EXPECT_EQ(grey.type(), CV_8UC1);
  EXPECT_EQ(grey.cols, 64);
}

TEST(SightingsLog, WritesSortedRowsTheCoreCanRead) {
  const std::string dir = std::string(VISUALLOC_ROS_TEST_TMP);
  std::filesystem::create_directories(dir);
  const std::string path = dir + "/sightings.csv";
  std::filesystem::remove(path);
  std::filesystem::remove(dir + "/sightings_1.csv");
  SightingsLog log(/*hold_ns=*/1000);
  ASSERT_EQ(log.start(path), path);
  auto row = [](visualloc::TimeNs t, const std::string& cam, int id) {
    visualloc::Sighting s;
    s.stamp_ns = t;
    s.camera = cam;
    s.tag_id = id;
    for (int k = 0; k < 4; ++k) s.corners_px[k] = Eigen::Vector2d(10.25 * k + id, 20.5 + k);
    return s;
  };
  log.add({row(5000, "right", 1), row(5000, "right", 2)});
  log.add({row(3000, "left", 3)});   // an older image finished later: reordered
  log.flush();                        // writes rows <= 5000 - 1000
  log.add({row(2500, "left", 4)});   // older than a row already written: dropped
  log.add({row(7000, "left", 5)});
  log.stop();
  EXPECT_EQ(log.rowsWritten(), 4);
  EXPECT_EQ(log.rowsDropped(), 1);

  const std::vector<visualloc::Sighting> back = visualloc::readSightingsCsv(path);
  ASSERT_EQ(back.size(), 4u);
  EXPECT_EQ(back[0].stamp_ns, 3000);
  EXPECT_EQ(back[0].tag_id, 3);
  EXPECT_EQ(back[1].stamp_ns, 5000);
  EXPECT_EQ(back[3].stamp_ns, 7000);
  EXPECT_EQ(back[3].camera, "left");
  EXPECT_NEAR(back[3].corners_px[2].x(), 10.25 * 2 + 5, 1e-6);

  // A second log never overwrites the first.
  const std::string second = log.start(path);
  EXPECT_EQ(second, dir + "/sightings_1.csv");
  log.stop();
  EXPECT_EQ(visualloc::readSightingsCsv(path).size(), 4u);
}

TEST(SightingsLog, OdometryLogStartsWithTheLastHoldBeforeStart) {
  // Images in flight when logging starts are logged with stamps before the
  // start: the odometry log must reach back over them (hold_ns), and only so
  // far; a time jump back forgets the samples from before it.
  const std::string dir = std::string(VISUALLOC_ROS_TEST_TMP) + "/odometry_prelude";
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  SightingsLog log(/*hold_ns=*/1000);
  const visualloc::Pose3 I = visualloc::Pose3::Identity();
  log.addOdometry(9000, I);   // before a time jump back: forgotten
  for (visualloc::TimeNs t = 100; t <= 3000; t += 100) log.addOdometry(t, I);  // not logging yet
  ASSERT_EQ(log.start(dir + "/sightings.csv"), dir + "/sightings.csv");
  log.addOdometry(3100, I);
  log.add({[] {
    visualloc::Sighting s;
    s.stamp_ns = 2500;  // an image in flight at the start
    s.camera = "left";
    return s;
  }()});
  log.stop();
  const std::vector<visualloc::StampedPose> odometry = visualloc::readPosesCsv(dir + "/odometry.csv");
  ASSERT_FALSE(odometry.empty());
  EXPECT_EQ(odometry.front().stamp_ns, 2000) << "the samples of the last hold_ns before start, no older";
  EXPECT_EQ(odometry.back().stamp_ns, 3100);
  EXPECT_EQ(odometry.size(), 12u);  // 2000..3000 and 3100
  const std::vector<visualloc::Sighting> rows = visualloc::readSightingsCsv(dir + "/sightings.csv");
  ASSERT_EQ(rows.size(), 1u);
  EXPECT_LE(odometry.front().stamp_ns, rows.front().stamp_ns) << "the odometry covers the in-flight image";
}

TEST(LatestWorker, KeepsOnlyTheNewestWaitingItem) {
  std::mutex m;
  std::condition_variable cv;
  bool release = false, started = false;
  std::vector<int> processed;
  {
    LatestWorker<int> worker([&](const int& v) {
      std::unique_lock<std::mutex> lock(m);
      processed.push_back(v);
      started = true;
      cv.notify_all();
      cv.wait(lock, [&] { return release || v != 1; });
    });
    EXPECT_FALSE(worker.submit(1));
    {
      std::unique_lock<std::mutex> lock(m);
      cv.wait(lock, [&] { return started; });  // item 1 is being processed
    }
    EXPECT_FALSE(worker.submit(2));  // waits
    EXPECT_TRUE(worker.submit(3));   // replaces 2
    EXPECT_TRUE(worker.submit(4));   // replaces 3
    {
      std::lock_guard<std::mutex> lock(m);
      release = true;
    }
    cv.notify_all();
    for (int i = 0; i < 200; ++i) {
      {
        std::lock_guard<std::mutex> lock(m);
        if (processed.size() == 2) break;
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(5));
    }
  }  // the destructor joins
  EXPECT_EQ(processed, (std::vector<int>{1, 4}));
}

}  // namespace
}  // namespace visualloc_ros

int main(int argc, char** argv) {
  testing::InitGoogleTest(&argc, argv);
  return RUN_ALL_TESTS();
}
