// `visualloc detect` and `visualloc bench` run as a user runs them: rows and
// JSON on a real photo, poses on a rendered scene with a known camera pose,
// and the exit codes of bad input.
#include <sys/wait.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <yaml-cpp/yaml.h>
#include <opencv2/imgcodecs.hpp>

#include "detection/synthetic_tag_image.h"
#include "visualloc/detection/tag_detector.h"

namespace visualloc {
namespace {

namespace fs = std::filesystem;

const std::string kImages = std::string(VISUALLOC_SHARED_DATA) + "/apriltag-test-images";
const std::string kPhoto = kImages + "/34139872896_defdb2f8d9_c.jpg";

std::string tmpDir() {
  const std::string d = std::string(VISUALLOC_TEST_TMP) + "/cli_detect";
  fs::create_directories(d);
  return d;
}

std::string readFile(const std::string& path) {
  std::ifstream in(path);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

struct CliRun {
  int exit_code = -1;
  std::string out, err;
};

// Runs `visualloc <args>` through the shell; args are quoted by the caller.
CliRun runCli(const std::string& args) {
  const std::string out = tmpDir() + "/stdout.txt", err = tmpDir() + "/stderr.txt";
  const std::string cmd = std::string("'") + VISUALLOC_CLI + "' " + args + " >'" + out + "' 2>'" + err + "'";
  const int status = std::system(cmd.c_str());
  CliRun r;
  r.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  r.out = readFile(out);
  r.err = readFile(err);
  return r;
}

std::vector<std::string> lines(const std::string& s) {
  std::vector<std::string> out;
  std::stringstream ss(s);
  std::string l;
  while (std::getline(ss, l))
    if (!l.empty()) out.push_back(l);
  return out;
}

std::vector<std::string> split(const std::string& s, char sep) {
  std::vector<std::string> out;
  std::stringstream ss(s);
  std::string f;
  while (std::getline(ss, f, sep)) out.push_back(f);
  return out;
}

ImageView viewOf(const cv::Mat& m) {
  return ImageView{m.cols, m.rows, m.channels(), static_cast<int>(m.step[0]), m.data};
}

// ------------------------------------------------------------ real photo

TEST(CliDetect, CsvRowsAreTheLibraryDetections) {
  if (!fs::exists(kPhoto)) GTEST_SKIP() << "real test images absent: " << kImages;
  const CliRun r = runCli("detect '" + kPhoto + "'");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto ls = lines(r.out);
  ASSERT_FALSE(ls.empty());
  EXPECT_EQ(ls[0], "path,family,tag_id,c0x,c0y,c1x,c1y,c2x,c2y,c3x,c3y");
  // The library with the CLI's defaults, on the same file.
  const cv::Mat bgr = cv::imread(kPhoto, cv::IMREAD_UNCHANGED);
  const auto dets = TagDetector().detect(viewOf(bgr));
  ASSERT_EQ(ls.size(), dets.size() + 1);
  // As many tags as libapriltag's reference file lists for this photo.
  const auto ref_lines = lines(readFile(kImages + "/34139872896_defdb2f8d9_c.txt"));
  EXPECT_EQ(dets.size(), ref_lines.size());
  for (std::size_t i = 0; i < dets.size(); ++i) {
    const auto f = split(ls[i + 1], ',');
    ASSERT_EQ(f.size(), 11u) << ls[i + 1];
    EXPECT_EQ(f[0], kPhoto);
    EXPECT_EQ(f[1], "tag36h11");
    EXPECT_EQ(std::stoi(f[2]), dets[i].id);
    for (int k = 0; k < 4; ++k) {
      EXPECT_NEAR(std::stod(f[3 + 2 * k]), dets[i].corners_px[k].x(), 6e-5);
      EXPECT_NEAR(std::stod(f[4 + 2 * k]), dets[i].corners_px[k].y(), 6e-5);
    }
  }
}

TEST(CliDetect, JsonLineHasCornersAndMargins) {
  if (!fs::exists(kPhoto)) GTEST_SKIP() << "real test images absent: " << kImages;
  const CliRun csv = runCli("detect '" + kPhoto + "'");
  const CliRun r = runCli("detect --json '" + kPhoto + "' '" + kPhoto + "'");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto ls = lines(r.out);
  ASSERT_EQ(ls.size(), 2u) << "one line per image";
  const YAML::Node j = YAML::Load(ls[0]);  // JSON is YAML
  EXPECT_EQ(j["path"].as<std::string>(), kPhoto);
  EXPECT_EQ(j["width"].as<int>(), 799);
  EXPECT_EQ(j["height"].as<int>(), 533);
  const auto rows = lines(csv.out);
  ASSERT_EQ(j["tags"].size() + 1, rows.size());
  for (std::size_t i = 0; i < j["tags"].size(); ++i) {
    const YAML::Node t = j["tags"][i];
    const auto f = split(rows[i + 1], ',');
    EXPECT_EQ(t["family"].as<std::string>(), "tag36h11");
    EXPECT_EQ(t["id"].as<int>(), std::stoi(f[2]));
    ASSERT_EQ(t["corners"].size(), 4u);
    for (int k = 0; k < 4; ++k) {
      EXPECT_EQ(t["corners"][k][0].as<double>(), std::stod(f[3 + 2 * k]));
      EXPECT_EQ(t["corners"][k][1].as<double>(), std::stod(f[4 + 2 * k]));
    }
    EXPECT_GT(t["decision_margin"].as<double>(), 0.0);
    EXPECT_LE(t["hamming"].as<int>(), 1);
    EXPECT_FALSE(t["candidates"]) << "no candidates without a rig camera";
  }
  EXPECT_FALSE(j["T_map_camera"]);
}

// ------------------------------------------------- rendered scene, known pose

CameraModel sceneCamera() {  // EuRoC cam0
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

const char* kRigYaml = R"(base_frame: base_link
cameras:
  - name: front
    image_width: 752
    image_height: 480
    camera_matrix: [458.654, 0, 367.215, 0, 457.296, 248.375, 0, 0, 1]
    distortion_model: plumb_bob
    distortion_coefficients: [-0.28340811, 0.07395907, 0.00019359, 1.76187114e-05, 0]
    position: [0, 0, 0]
    orientation: [0, 0, 0, 1]
)";

// Two tags on a wall at x = 2 m facing -x; a tag 7 the map does not have.
const char* kMapYaml = R"(frame_id: map
default_family: tag36h11
default_size: 0.2
tags:
  - id: 3
    position: [2.0, 0.35, 1.1]
    orientation: [0.5, -0.5, -0.5, 0.5]
  - id: 4
    size: 0.16
    position: [2.0, -0.4, 1.35]
    orientation: [0.5, -0.5, -0.5, 0.5]
)";

Pose3 mapTag(const Eigen::Vector3d& p) {
  return makePose(std::array<double, 3>{p.x(), p.y(), p.z()}, std::array<double, 4>{0.5, -0.5, -0.5, 0.5});
}

// The camera 1.2 m high at x = 0.3, looking along +x, yawed by 5 deg.
Pose3 trueMapCamera() {
  Eigen::Matrix3d R_map_optical;
  R_map_optical.col(0) = Eigen::Vector3d(0, -1, 0);
  R_map_optical.col(1) = Eigen::Vector3d(0, 0, -1);
  R_map_optical.col(2) = Eigen::Vector3d(1, 0, 0);
  Pose3 T = Pose3::Identity();
  T.linear() = Eigen::AngleAxisd(0.087, Eigen::Vector3d::UnitZ()).toRotationMatrix() * R_map_optical;
  T.translation() = Eigen::Vector3d(0.3, 0.05, 1.2);
  return T;
}

struct Scene {
  std::string image, rig, map;
};

Scene writeScene() {
  Scene s{tmpDir() + "/scene.png", tmpDir() + "/rig.yaml", tmpDir() + "/map.yaml"};
  std::ofstream(s.rig) << kRigYaml;
  std::ofstream(s.map) << kMapYaml;
  const Pose3 T_camera_map = trueMapCamera().inverse();
  const std::vector<synthetic::SyntheticTag> tags = {
      {"tag36h11", 3, 0.2, T_camera_map * mapTag({2.0, 0.35, 1.1})},
      {"tag36h11", 4, 0.16, T_camera_map * mapTag({2.0, -0.4, 1.35})},
      {"tag36h11", 7, 0.2, T_camera_map * mapTag({2.0, 0.1, 0.6})},
  };
  EXPECT_TRUE(cv::imwrite(s.image, synthetic::renderTags(sceneCamera(), tags)));
  return s;
}

Pose3 poseOf(const YAML::Node& n) {
  const auto p = n["position"].as<std::vector<double>>();
  const auto q = n["orientation"].as<std::vector<double>>();
  return makePose(std::array<double, 3>{p[0], p[1], p[2]}, std::array<double, 4>{q[0], q[1], q[2], q[3]});
}

TEST(CliDetect, RigAndMapGiveCandidatesAndTheCameraPose) {
  const Scene s = writeScene();
  const CliRun r = runCli("detect --json --rig '" + s.rig + "' --camera front --map '" + s.map + "' '" + s.image + "'");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto ls = lines(r.out);
  ASSERT_EQ(ls.size(), 1u);
  const YAML::Node j = YAML::Load(ls[0]);
  ASSERT_EQ(j["tags"].size(), 3u);
  const Pose3 T_camera_map = trueMapCamera().inverse();
  for (const auto& t : j["tags"]) {
    const int id = t["id"].as<int>();
    if (id == 7) {
      EXPECT_FALSE(t["in_map"].as<bool>());
      EXPECT_TRUE(t["size_m"].IsNull());
      EXPECT_EQ(t["candidates"].size(), 0u) << "no size known for an unmapped tag";
      continue;
    }
    EXPECT_TRUE(t["in_map"].as<bool>());
    EXPECT_DOUBLE_EQ(t["size_m"].as<double>(), id == 4 ? 0.16 : 0.2);
    ASSERT_GE(t["candidates"].size(), 1u);
    const Pose3 truth = T_camera_map * mapTag(id == 3 ? Eigen::Vector3d(2.0, 0.35, 1.1) : Eigen::Vector3d(2.0, -0.4, 1.35));
    const Pose3 best = poseOf(t["candidates"][0]);
    EXPECT_LT((best.translation() - truth.translation()).norm(), 0.02) << "tag " << id;
    EXPECT_LT(rotationAngleBetween(best.linear(), truth.linear()), 3.0 * M_PI / 180) << "tag " << id;
    EXPECT_LT(t["candidates"][0]["reprojection_rms_px"].as<double>(), 0.5);
  }
  const YAML::Node cam = j["T_map_camera"];
  ASSERT_TRUE(cam && cam.IsMap()) << ls[0];
  EXPECT_EQ(cam["tags_used"].as<int>(), 2);
  const Pose3 got = poseOf(cam);
  EXPECT_LT((got.translation() - trueMapCamera().translation()).norm(), 0.01);
  EXPECT_LT(rotationAngleBetween(got.linear(), trueMapCamera().linear()), 0.5 * M_PI / 180);
  EXPECT_LT(cam["rms_px"].as<double>(), 0.5);
}

TEST(CliDetect, TagSizeWithoutMapGivesCandidatesForEveryTag) {
  const Scene s = writeScene();
  const CliRun r = runCli("detect --json --rig '" + s.rig + "' --camera front --tag-size 0.2 '" + s.image + "'");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const YAML::Node j = YAML::Load(lines(r.out).at(0));
  for (const auto& t : j["tags"]) EXPECT_GE(t["candidates"].size(), 1u);
  EXPECT_FALSE(j["T_map_camera"]) << "no map, no camera pose";
}

// --------------------------------------------------------------- bad input

TEST(CliDetect, BadInputExitsNonZeroAndSaysWhy) {
  const Scene s = writeScene();
  const std::string missing = tmpDir() + "/no_such_image.png";
  CliRun r = runCli("detect '" + missing + "' '" + s.image + "'");
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.err.find(missing), std::string::npos) << r.err;
  EXPECT_EQ(lines(r.out).size(), 4u) << "the readable image is still processed (header + 3 tags)";

  const std::string not_image = tmpDir() + "/not_an_image.png";
  std::ofstream(not_image) << "hello";
  r = runCli("detect '" + not_image + "'");
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.err.find(not_image), std::string::npos) << r.err;

  const std::string deep = tmpDir() + "/sixteen_bit.png";
  ASSERT_TRUE(cv::imwrite(deep, cv::Mat(64, 64, CV_16UC1, cv::Scalar(1000))));
  r = runCli("detect '" + deep + "'");
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.err.find("16-bit"), std::string::npos) << r.err;

  const std::string rgba = tmpDir() + "/rgba.png";
  ASSERT_TRUE(cv::imwrite(rgba, cv::Mat(64, 64, CV_8UC4, cv::Scalar(1, 2, 3, 255))));
  r = runCli("detect '" + rgba + "'");  // the alpha is dropped (a screenshot): read, no tag in it
  EXPECT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(lines(r.out).size(), 1u) << "header only: " << r.out;

  const std::string small = tmpDir() + "/small.png";
  ASSERT_TRUE(cv::imwrite(small, cv::Mat(64, 64, CV_8UC1, cv::Scalar(128))));
  r = runCli("detect --rig '" + s.rig + "' --camera front --tag-size 0.2 '" + small + "'");
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.err.find("752x480"), std::string::npos) << "image size vs camera size: " << r.err;

  // Usage errors: exit 2 with the reason.
  EXPECT_EQ(runCli("detect").exit_code, 2);
  r = runCli("detect --family tag99h1 '" + s.image + "'");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("tag99h1"), std::string::npos) << r.err;
  EXPECT_EQ(runCli("detect --decimate 0.5 '" + s.image + "'").exit_code, 2);
  EXPECT_EQ(runCli("detect --rig '" + s.rig + "' '" + s.image + "'").exit_code, 2);
  EXPECT_EQ(runCli("detect --map '" + s.map + "' '" + s.image + "'").exit_code, 2);
  EXPECT_EQ(runCli("detect --rig '" + s.rig + "' --camera front '" + s.image + "'").exit_code, 2)
      << "candidates need --map or --tag-size";
  r = runCli("detect --rig '" + s.rig + "' --camera back --tag-size 0.2 '" + s.image + "'");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("front"), std::string::npos) << "lists the rig's cameras: " << r.err;
  // A broken map file: the reader's error (file named), exit 1.
  const std::string bad_map = tmpDir() + "/bad_map.yaml";
  std::ofstream(bad_map) << "frame_id: map\ntags:\n  - id: 1\n    colour: red\n";
  r = runCli("detect --rig '" + s.rig + "' --camera front --map '" + bad_map + "' '" + s.image + "'");
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.err.find("bad_map.yaml"), std::string::npos) << r.err;
}

// ------------------------------------------------------------------- bench

TEST(CliBench, DetectPrintsATableAndAJsonLastLine) {
  const Scene s = writeScene();
  const CliRun r = runCli("bench detect --repeat 1 '" + s.image + "'");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto ls = lines(r.out);
  ASSERT_GE(ls.size(), 3u);
  const YAML::Node j = YAML::Load(ls.back());
  EXPECT_EQ(j["frames"].as<int>(), 1);
  EXPECT_GT(j["ratio_d1"].as<double>(), 0.0);
  EXPECT_GT(j["ratio_d2"].as<double>(), 0.0);
  EXPECT_GT(j["ratio"].as<double>(), 0.0);
  EXPECT_GT(j["apriltag_ms_d1"].as<double>(), 0.0);
}

TEST(CliBench, LocalizeOfANonDatasetAndBadUsageFail) {
  // An empty folder is no dataset: the error names the file it lacks.
  const std::string empty = tmpDir() + "/not_a_dataset";
  std::filesystem::remove_all(empty);
  std::filesystem::create_directories(empty);
  CliRun r = runCli("bench localize '" + empty + "'");
  EXPECT_NE(r.exit_code, 0);
  EXPECT_NE(r.err.find("map.yaml"), std::string::npos) << r.err;
  EXPECT_EQ(runCli("bench").exit_code, 2);
  EXPECT_EQ(runCli("bench frobnicate").exit_code, 2);
  EXPECT_EQ(runCli("bench detect").exit_code, 2);
  EXPECT_EQ(runCli("bench detect --repeat 0 x.png").exit_code, 2);
  EXPECT_NE(runCli("bench detect '" + tmpDir() + "/no_such_image.png'").exit_code, 0);
}

}  // namespace
}  // namespace visualloc
