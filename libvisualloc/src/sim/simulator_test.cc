// The simulator end to end: determinism for a seed, the dataset folder as
// the io module reads it back, sightings consistent with the ground truth,
// the scripted events, and odometry that drifts by metres over three laps.
// (Rendered images against the ground truth: simulated_images_test.cc.)
#include <cmath>
#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>

#include <gtest/gtest.h>

#include "visualloc/core/error.h"
#include "visualloc/eval/trajectory_metrics.h"
#include "visualloc/io/dataset.h"
#include "visualloc/sim/simulator.h"
#include "visualloc/sim/visibility.h"

namespace visualloc {
namespace {

namespace fs = std::filesystem;

Scenario builtin(const std::string& name) { return loadScenario(resolveScenarioPath(name)); }

SimulatedRun run(const std::string& name, std::uint64_t seed, double duration_s) {
  SimulationOptions o;
  o.seed = seed;
  o.duration_s = duration_s;
  return simulate(builtin(name), o);
}

std::string tmpDir(const std::string& name) {
  const std::string d = std::string(VISUALLOC_TEST_TMP) + "/sim_" + name;
  fs::remove_all(d);
  fs::create_directories(fs::path(d).parent_path());
  return d;
}

std::string slurp(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

TEST(Simulator, SameSeedSameRunOtherSeedOtherNoise) {
  const SimulatedRun a = run("warehouse_loop", 3, 40.0), b = run("warehouse_loop", 3, 40.0);
  const SimulatedRun c = run("warehouse_loop", 4, 40.0);
  ASSERT_EQ(a.sightings.size(), b.sightings.size());
  for (std::size_t i = 0; i < a.sightings.size(); ++i)
    for (int k = 0; k < 4; ++k) ASSERT_EQ(a.sightings[i].corners_px[k], b.sightings[i].corners_px[k]);
  ASSERT_EQ(a.odometry.size(), b.odometry.size());
  EXPECT_TRUE(a.odometry.back().pose.isApprox(b.odometry.back().pose, 0.0));
  // The truth does not depend on the seed; the noise does.
  EXPECT_TRUE(a.groundtruth.back().pose.isApprox(c.groundtruth.back().pose, 0.0));
  EXPECT_FALSE(a.odometry.back().pose.isApprox(c.odometry.back().pose, 1e-9));
  EXPECT_NE(a.sightings.front().corners_px[0], c.sightings.front().corners_px[0]);
}

TEST(Simulator, CamerasAreNotSynchronizedAndRunAt15Hz) {
  const SimulatedRun r = run("warehouse_loop", 1, 10.0);
  std::vector<TimeNs> left, right;
  for (const auto& f : r.frames) (f.camera == 0 ? left : right).push_back(f.stamp_ns);
  ASSERT_GE(left.size(), 150u);
  EXPECT_NEAR(nsToSeconds(left[15] - left[0]), 1.0, 1e-6);
  EXPECT_NEAR(nsToSeconds(right[15] - right[0]), 1.0, 1e-6);
  EXPECT_NE(left[0], right[0]);
  EXPECT_NEAR(nsToSeconds(r.odometry[50].stamp_ns - r.odometry[0].stamp_ns), 1.0, 1e-9);
}

TEST(Simulator, WritesADatasetTheIoModuleReadsAndRefusesANonEmptyFolder) {
  const std::string dir = tmpDir("dataset");
  const SimulatedRun r = run("bad_start", 2, 5.0);
  writeSimulatedDataset(r, dir, {});
  const Dataset ds = loadDataset(dir);
  EXPECT_EQ(ds.map.size(), r.map.size());
  EXPECT_EQ(ds.rig.cameras.size(), 2u);
  EXPECT_EQ(ds.sightings.size(), r.sightings.size());
  EXPECT_EQ(ds.groundtruth.size(), r.groundtruth.size());
  ASSERT_TRUE(ds.initial_pose.has_value());
  // bad_start: the operator's pose is 3 m and 40 deg off the truth.
  const Pose2 given = toPose2(ds.initial_pose->pose), truth = toPose2(ds.groundtruth.front().pose);
  EXPECT_NEAR(std::hypot(given.x - truth.x, given.y - truth.y), 3.0, 1e-6);
  EXPECT_NEAR(wrapAngle(given.yaw - truth.yaw) * 180.0 / M_PI, 40.0, 1e-6);
  EXPECT_TRUE(fs::exists(dir + "/world.yaml"));
  EXPECT_THROW(writeSimulatedDataset(r, dir, {}), InputError);
  DatasetWriteOptions force;
  force.force = true;
  EXPECT_NO_THROW(writeSimulatedDataset(r, dir, force));
}

TEST(Simulator, OtherScenariosStartWhereTheTruthStarts) {
  for (const char* name : {"warehouse_loop", "kidnapped"}) {
    const SimulatedRun r = run(name, 1, 2.0);
    ASSERT_TRUE(r.initial_pose.has_value());
    EXPECT_TRUE(r.initial_pose->pose.isApprox(r.groundtruth.front().pose, 1e-12)) << name;
  }
}

TEST(Simulator, ImagesAreIdenticalForAnyThreadCount) {
  const SimulatedRun r = run("false_positives", 5, 1.5);
  const std::string a = tmpDir("threads1"), b = tmpDir("threads2");
  DatasetWriteOptions o;
  o.images = true;
  o.threads = 1;
  const std::size_t n = writeSimulatedDataset(r, a, o);
  o.threads = 2;
  writeSimulatedDataset(r, b, o);
  ASSERT_EQ(n, r.frames.size());
  for (const auto& f : {"frames.csv", "sightings.csv", "odometry.csv"}) EXPECT_EQ(slurp(a + "/" + f), slurp(b + "/" + f)) << f;
  // And --images changes nothing but the images.
  const std::string c = tmpDir("no_images");
  writeSimulatedDataset(r, c, {});
  EXPECT_EQ(slurp(a + "/sightings.csv"), slurp(c + "/sightings.csv"));
  for (const auto& rec : readFramesCsv(a + "/frames.csv"))
    ASSERT_EQ(slurp(a + "/" + rec.path), slurp(b + "/" + rec.path)) << rec.path;
}

TEST(Simulator, SightingsScatterAroundTheGroundTruthProjectionByThePixelNoise) {
  const SimulatedRun r = run("warehouse_loop", 6, 60.0);
  double sum2 = 0.0;
  std::size_t n = 0;
  for (const Sighting& s : r.sightings) {
    const RigCamera* cam = r.rig.find(s.camera);
    const MapTag* tag = r.map.find(s.family, s.tag_id);
    ASSERT_TRUE(cam && tag);
    const auto T_map_base = interpolatePoses(r.groundtruth, s.stamp_ns);
    ASSERT_TRUE(T_map_base.has_value());
    const Pose3 T_camera_tag = (*T_map_base * cam->T_base_camera).inverse() * tag->T_map_tag;
    for (int k = 0; k < 4; ++k) {
      Eigen::Vector2d px;
      ASSERT_TRUE(cam->model.project(T_camera_tag * tagCornerInTag(k, tag->size_m), &px));
      sum2 += (px - s.corners_px[k]).squaredNorm();
      n += 2;
    }
  }
  ASSERT_GT(n, 2000u);
  EXPECT_NEAR(std::sqrt(sum2 / n), r.scenario.noise.pixel_noise_px, 0.02);
}

TEST(Simulator, KidnapJumpsTheTruthButNotTheOdometry) {
  const SimulatedRun r = run("kidnapped", 1, -1.0);
  ASSERT_TRUE(r.kidnap_stamp_ns.has_value());
  double max_truth_step = 0.0, max_odo_step = 0.0;
  TimeNs at = 0;
  for (std::size_t i = 1; i < r.groundtruth.size(); ++i) {
    const double d = (r.groundtruth[i].pose.translation() - r.groundtruth[i - 1].pose.translation()).norm();
    if (d > max_truth_step) max_truth_step = d, at = r.groundtruth[i].stamp_ns;
    max_odo_step = std::max(max_odo_step, (r.odometry[i].pose.translation() - r.odometry[i - 1].pose.translation()).norm());
  }
  EXPECT_NEAR(max_truth_step, 5.0, 0.05);
  EXPECT_EQ(at, *r.kidnap_stamp_ns);
  EXPECT_NEAR(nsToSeconds(at - kStartStampNs), 100.0, 0.02);
  EXPECT_LT(max_odo_step, 1.5 * 0.02 * 1.1);  // odometry moves at most max speed x 20 ms
}

TEST(Simulator, FalsePositivesAndAMovedTag) {
  const SimulatedRun r = run("false_positives", 1, 60.0);
  std::size_t unmapped = 0, moved = 0;
  for (const Sighting& s : r.sightings) {
    if (!r.map.find(s.family, s.tag_id)) {
      ++unmapped;
      EXPECT_GE(s.tag_id, 500);
    }
    if (s.tag_id == 3) ++moved;
  }
  EXPECT_NEAR(static_cast<double>(unmapped) / r.frames.size(), 0.05, 0.02);
  const MapTag* mapped = r.map.find("tag36h11", 3);
  const MapTag* real = r.world_tags.find("tag36h11", 3);
  ASSERT_TRUE(mapped && real);
  EXPECT_NEAR((mapped->T_map_tag.translation() - real->T_map_tag.translation()).norm(), 1.0, 1e-12);
  EXPECT_GT(moved, 10u);  // it is seen, at its real place
}

TEST(Simulator, OdometryAloneDriftsByMetresOverThreeLaps) {
  const SimulatedRun r = run("warehouse_loop", 1, -1.0);
  EXPECT_GT(r.driven_m, 3 * 80.0);
  const auto odo = alignOdometryAtStart(r.odometry, r.groundtruth);
  const TrajectoryMetrics m = evaluateTrajectory(r.groundtruth, odo);
  std::printf("3 laps, %.0f m: odometry alone RMSE %.2f m, max %.2f m, yaw RMSE %.1f deg\n", r.driven_m,
              m.pos_rmse_m, m.pos_max_m, m.yaw_rmse_deg);
  EXPECT_GT(m.pos_max_m, 2.0);
  EXPECT_LT(m.pos_max_m, 30.0);  // an AGV's odometry, not a random walk
}

}  // namespace
}  // namespace visualloc
