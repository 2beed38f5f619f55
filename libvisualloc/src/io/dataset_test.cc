// Dataset folders: a complete one written with the io writers loads back;
// each missing or inconsistent part is reported naming the file (and the
// line and column where there is one); the real tagslam-stereo folder loads
// as a hand-held dataset (no odometry).
#include "visualloc/io/dataset.h"

#include <sys/stat.h>
#include <unistd.h>

#include <cstdio>
#include <functional>
#include <string>

#include <gtest/gtest.h>

#include "visualloc/core/error.h"
#include "visualloc/io/atomic_file.h"
#include "visualloc/io/yaml_files.h"

namespace visualloc {
namespace {

const std::string kTmpRoot = VISUALLOC_TEST_TMP "/io_dataset";
const std::string kData = VISUALLOC_SHARED_DATA;

void makeDir(const std::string& d) { ::mkdir(d.c_str(), 0755); }

Rig twoCameraRig() {
  Rig rig;
  for (const char* name : {"left", "right"}) {
    CameraIntrinsics k;
    k.width_px = 640;
    k.height_px = 480;
    k.fx = k.fy = 500.0;
    k.cx = 320.0;
    k.cy = 240.0;
    k.model = DistortionModel::kPlumbBob;
    k.coefficients = {0.01, 0.0, 0.0, 0.0, 0.0};
    rig.cameras.push_back(RigCamera{name, CameraModel(k), Pose3::Identity()});
  }
  return rig;
}

TagMap oneTagMap() {
  TagMap map;
  MapTag t;
  t.id = 3;
  t.size_m = 0.2;
  t.T_map_tag.translation() = Eigen::Vector3d(2.0, 0.0, 1.0);
  map.add(t);
  return map;
}

std::vector<StampedPose> poses(int n, TimeNs t0) {
  std::vector<StampedPose> out(n);
  for (int i = 0; i < n; ++i) {
    out[i].stamp_ns = t0 + 100000000LL * i;
    out[i].pose.translation() = Eigen::Vector3d(0.1 * i, 0.0, 0.0);
  }
  return out;
}

Sighting sighting(TimeNs stamp, const std::string& camera) {
  Sighting s;
  s.stamp_ns = stamp;
  s.camera = camera;
  s.tag_id = 3;
  for (int k = 0; k < 4; ++k) s.corners_px[k] = Eigen::Vector2d(300.0 + 10 * (k % 2), 200.0 + 10 * (k / 2));
  return s;
}

// A fresh folder per test, holding map, rig, odometry and sightings.
class DatasetTest : public ::testing::Test {
 protected:
  void SetUp() override {
    makeDir(VISUALLOC_TEST_TMP);
    makeDir(kTmpRoot);
    dir_ = kTmpRoot + "/" + ::testing::UnitTest::GetInstance()->current_test_info()->name();
    makeDir(dir_);
    for (const char* f : {"map.yaml", "rig.yaml", "odometry.csv", "groundtruth.csv", "sightings.csv",
                          "frames.csv", "initial_pose.csv"})
      std::remove((dir_ + "/" + f).c_str());
    for (const char* f : {"images/left/1000.png", "images/right/1000.png"})  // from a previous run
      std::remove((dir_ + "/" + f).c_str());
    saveTagMap(oneTagMap(), dir_ + "/map.yaml");
    saveRig(twoCameraRig(), dir_ + "/rig.yaml");
    writePosesCsv(dir_ + "/odometry.csv", poses(20, 1000));
    writeSightingsCsv(dir_ + "/sightings.csv",
                      {sighting(1000, "left"), sighting(1000, "right"), sighting(1200, "left")});
  }
  std::string path(const std::string& name) const { return dir_ + "/" + name; }

  void expectError(const DatasetLoadOptions& options, const std::string& file, int line,
                   const std::string& key, const std::string& part) {
    try {
      loadDataset(dir_, options);
      ADD_FAILURE() << "no InputError thrown";
    } catch (const InputError& e) {
      const std::string what = e.what();
      EXPECT_EQ(e.file(), file) << what;
      EXPECT_EQ(e.line(), line) << what;
      EXPECT_EQ(e.key(), key) << what;
      EXPECT_EQ(what.rfind(file, 0), 0u) << what;
      EXPECT_NE(what.find(part), std::string::npos) << what;
    }
  }
  void expectError(const std::string& file, int line, const std::string& key, const std::string& part) {
    expectError(DatasetLoadOptions{}, file, line, key, part);
  }

  std::string dir_;
};

TEST_F(DatasetTest, LoadsACompleteFolder) {
  writePosesCsv(path("groundtruth.csv"), poses(5, 1000));
  writePosesCsv(path("initial_pose.csv"), poses(1, 1000));
  const Dataset ds = loadDataset(dir_);
  EXPECT_EQ(ds.dir, dir_);
  EXPECT_EQ(ds.map.size(), 1u);
  EXPECT_EQ(ds.rig.cameras.size(), 2u);
  EXPECT_EQ(ds.odometry.size(), 20u);
  EXPECT_EQ(ds.odometry[19].stamp_ns, 1000 + 19 * 100000000LL);
  EXPECT_EQ(ds.groundtruth.size(), 5u);
  ASSERT_EQ(ds.sightings.size(), 3u);
  EXPECT_EQ(ds.sightings[1].camera, "right");
  EXPECT_FALSE(ds.hasImages());
  ASSERT_TRUE(ds.initial_pose.has_value());
  EXPECT_EQ(ds.initial_pose->stamp_ns, 1000);
}

TEST_F(DatasetTest, OptionalPartsMayBeAbsent) {
  const Dataset ds = loadDataset(dir_);
  EXPECT_TRUE(ds.groundtruth.empty());
  EXPECT_FALSE(ds.initial_pose.has_value());
  DatasetLoadOptions no_sightings;
  no_sightings.load_sightings = false;
  EXPECT_TRUE(loadDataset(dir_, no_sightings).sightings.empty());
}

TEST_F(DatasetTest, MissingFolder) {
  const std::string missing = dir_ + "/nope";
  try {
    loadDataset(missing);
    ADD_FAILURE();
  } catch (const InputError& e) {
    EXPECT_EQ(e.file(), missing);
    EXPECT_NE(std::string(e.what()).find("folder not found"), std::string::npos) << e.what();
  }
}

TEST_F(DatasetTest, MissingMapOrRigIsNamed) {
  std::remove(path("map.yaml").c_str());
  expectError(path("map.yaml"), 0, "", "missing file");
  saveTagMap(oneTagMap(), path("map.yaml"));
  std::remove(path("rig.yaml").c_str());
  expectError(path("rig.yaml"), 0, "", "missing file");
}

TEST_F(DatasetTest, OdometryRequiredUnlessTheOptionSaysOtherwise) {
  std::remove(path("odometry.csv").c_str());
  expectError(path("odometry.csv"), 0, "", "missing file");
  DatasetLoadOptions calibrate;
  calibrate.require_odometry = false;
  const Dataset ds = loadDataset(dir_, calibrate);
  EXPECT_TRUE(ds.odometry.empty());
  EXPECT_EQ(ds.sightings.size(), 3u);
}

TEST_F(DatasetTest, NeedsSightingsOrFrames) {
  std::remove(path("sightings.csv").c_str());
  expectError(path("sightings.csv"), 0, "", "sightings.csv or frames.csv");
}

TEST_F(DatasetTest, BadFileInsideIsReportedByItsReader) {
  writeFileAtomically(path("map.yaml"), "frame_id: map\ndefault_family: tag36h11\ndefault_size: 0.2\ntags: []\nextra: 1\n");
  expectError(path("map.yaml"), 5, "extra", "unknown key");
}

TEST_F(DatasetTest, SightingCameraMustBeInTheRig) {
  writeSightingsCsv(path("sightings.csv"), {sighting(1000, "left"), sighting(1100, "rear")});
  expectError(path("sightings.csv"), 3, "camera", "camera 'rear' is not in rig.yaml");
}

TEST_F(DatasetTest, FramesNeedTheirImagesAndRigCameras) {
  std::remove(path("sightings.csv").c_str());
  makeDir(path("images"));
  makeDir(path("images/left"));
  writeFileAtomically(path("images/left/1000.png"), "not checked: only existence");
  writeFramesCsv(path("frames.csv"), {{1000, "left", "images/left/1000.png"},
                                       {1000, "right", "images/right/1000.png"}});
  expectError(path("frames.csv"), 3, "path", "image not found: " + path("images/right/1000.png"));

  makeDir(path("images/right"));
  writeFileAtomically(path("images/right/1000.png"), "x");
  const Dataset ds = loadDataset(dir_);
  ASSERT_TRUE(ds.hasImages());
  EXPECT_EQ(ds.frames.size(), 2u);
  EXPECT_TRUE(ds.sightings.empty());

  writeFramesCsv(path("frames.csv"), {{1000, "center", "images/left/1000.png"}});
  expectError(path("frames.csv"), 2, "camera", "camera 'center' is not in rig.yaml");
}

TEST_F(DatasetTest, InitialPoseMustHoldExactlyOneRow) {
  writePosesCsv(path("initial_pose.csv"), poses(2, 1000));
  expectError(path("initial_pose.csv"), 3, "", "exactly one pose");
  writePosesCsv(path("initial_pose.csv"), {});
  expectError(path("initial_pose.csv"), 1, "", "exactly one pose");
}

TEST(RealDataDataset, TagslamStereoLoadsAsAHandHeldDataset) {
  const std::string dir = kData + "/tagslam-stereo";
  if (!directoryExists(dir)) GTEST_SKIP() << "real data not present: " << dir;
  DatasetLoadOptions options;
  options.require_odometry = false;  // hand-held rig: no odometry.csv
  const Dataset ds = loadDataset(dir, options);
  EXPECT_EQ(ds.map.size(), 13u);
  EXPECT_EQ(ds.rig.cameras.size(), 2u);
  EXPECT_TRUE(ds.odometry.empty());
  EXPECT_EQ(ds.groundtruth.size(), 461u);
  EXPECT_EQ(ds.sightings.size(), 5712u);
  EXPECT_FALSE(ds.initial_pose.has_value());
  // With odometry required, the same folder is refused naming the file.
  try {
    loadDataset(dir);
    ADD_FAILURE();
  } catch (const InputError& e) {
    EXPECT_EQ(e.file(), dir + "/odometry.csv");
  }
}

TEST(RealDataDataset, EurocStereoGridLoadsAsACalibrationDataset) {
  const std::string dir = kData + "/euroc-stereo-grid";
  if (!directoryExists(dir)) GTEST_SKIP() << "real data not present: " << dir;
  DatasetLoadOptions options;
  options.require_odometry = false;
  const Dataset ds = loadDataset(dir, options);
  EXPECT_EQ(ds.map.size(), 36u);
  EXPECT_EQ(ds.sightings.size(), 1948u);
  EXPECT_TRUE(ds.groundtruth.empty());
}

}  // namespace
}  // namespace visualloc
