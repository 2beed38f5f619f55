// Scenario files: every built-in one loads and runs as its name promises;
// the reader is strict and names the file, line and key of a mistake.
#include <algorithm>
#include <cmath>
#include <filesystem>
#include <set>

#include <gtest/gtest.h>

#include "visualloc/core/error.h"
#include "visualloc/sim/scenario.h"
#include "visualloc/sim/simulator.h"
#include "visualloc/sim/world.h"

namespace visualloc {
namespace {

const char* kBuiltins[] = {"warehouse_loop", "warehouse_uturn", "sparse", "false_positives", "kidnapped", "bad_start"};

TEST(Scenario, EveryBuiltinScenarioLoadsFromTheSourceTree) {
  const auto names = builtinScenarioNames();
  for (const char* n : kBuiltins) {
    EXPECT_NE(std::find(names.begin(), names.end(), n), names.end()) << n;
    const Scenario s = loadScenario(resolveScenarioPath(n));
    EXPECT_EQ(s.name, n);
    EXPECT_EQ(s.robot.cameras.size(), 2u) << n;
    EXPECT_GE(s.route.waypoints.size(), 2u) << n;
  }
}

TEST(Scenario, WarehouseMatchesTheBrief) {
  const Scenario s = loadScenario(resolveScenarioPath("warehouse_loop"));
  const TagMap map = placeTags(s.world, s.source_file);
  EXPECT_GE(map.size(), 36u);  // a few dozen
  EXPECT_LE(map.size(), 72u);
  Eigen::Vector2d lo(1e9, 1e9), hi(-1e9, -1e9);
  for (const auto& w : s.world.walls) lo = lo.cwiseMin(w.from.cwiseMin(w.to)), hi = hi.cwiseMax(w.from.cwiseMax(w.to));
  EXPECT_NEAR(hi.x() - lo.x(), 40.0, 5.0);
  EXPECT_NEAR(hi.y() - lo.y(), 20.0, 5.0);
  int on_columns = 0;
  for (const auto& t : map.tags()) {
    EXPECT_EQ(t.family, "tag36h11");
    EXPECT_DOUBLE_EQ(t.size_m, 0.20);
    EXPECT_GE(t.T_map_tag.translation().z(), 1.0);
    EXPECT_LE(t.T_map_tag.translation().z(), 2.0);
    EXPECT_NEAR(t.T_map_tag.linear().col(1).z(), 1.0, 1e-12);  // tag y up
    for (const auto& c : s.world.columns)
      if ((t.T_map_tag.translation().head<2>() - c.center).norm() < 0.5) ++on_columns;
  }
  EXPECT_GE(on_columns, 4);
  EXPECT_LE(s.route.max_speed_mps, 1.5);
  EXPECT_LE(s.route.max_yaw_rate_deg_s, 45.0);
  ASSERT_EQ(s.robot.cameras.size(), 2u);
  for (const auto& c : s.robot.cameras) {
    EXPECT_EQ(c.width_px, 640);
    EXPECT_EQ(c.height_px, 480);
    EXPECT_NEAR(c.hfov_deg, 60.0, 5.0);
    EXPECT_NEAR(std::fabs(c.yaw_deg), 30.0, 10.0);  // angled outwards
    EXPECT_NEAR(c.position_m.z(), 0.5, 0.15);
    EXPECT_GT(c.position_m.x(), 0.0);  // at the front
  }
  EXPECT_LT(s.robot.cameras[0].yaw_deg * s.robot.cameras[1].yaw_deg, 0.0);  // one left, one right
  EXPECT_DOUBLE_EQ(s.rates.camera_hz, 15.0);
  EXPECT_DOUBLE_EQ(s.rates.odometry_hz, 50.0);
  std::set<double> phases;
  for (const auto& c : s.robot.cameras) {
    const auto it = s.rates.camera_phase_ms.find(c.name);
    phases.insert(it == s.rates.camera_phase_ms.end() ? 0.0 : it->second);
  }
  EXPECT_EQ(phases.size(), 2u);  // not synchronized
}

TEST(Scenario, DerivedScenariosCarryTheirEvents) {
  EXPECT_TRUE(loadScenario(resolveScenarioPath("false_positives")).events.false_positives.has_value());
  EXPECT_TRUE(loadScenario(resolveScenarioPath("false_positives")).events.moved_tag.has_value());
  const Scenario k = loadScenario(resolveScenarioPath("kidnapped"));
  ASSERT_TRUE(k.events.kidnap.has_value());
  EXPECT_DOUBLE_EQ(k.events.kidnap->distance_m, 5.0);
  const Scenario b = loadScenario(resolveScenarioPath("bad_start"));
  EXPECT_NEAR(b.initial_pose.error_xy_m.norm(), 3.0, 1e-9);
  EXPECT_DOUBLE_EQ(b.initial_pose.error_yaw_deg, 40.0);
  // Inherited untouched keys come from the parent.
  EXPECT_EQ(b.robot.cameras[0].name, "left");
  const Scenario sparse = loadScenario(resolveScenarioPath("sparse"));
  const Scenario loop = loadScenario(resolveScenarioPath("warehouse_loop"));
  EXPECT_LT(placeTags(sparse.world).size(), placeTags(loop.world).size() / 2);
  EXPECT_EQ(sparse.world.walls.size(), loop.world.walls.size());
}

void expectError(const std::string& yaml, int line, const std::string& key) {
  try {
    parseScenario(yaml, "test.yaml", VISUALLOC_REPO_ROOT "/libvisualloc/scenarios");
    ADD_FAILURE() << "no error for:\n" << yaml;
  } catch (const InputError& e) {
    EXPECT_EQ(e.file(), "test.yaml") << e.what();
    EXPECT_EQ(e.line(), line) << e.what();
    EXPECT_EQ(e.key(), key) << e.what();
  }
}

TEST(Scenario, StrictReaderNamesFileLineAndKey) {
  expectError("extends: warehouse_loop\nroute:\n  laps: 2\n  lapz: 3\n", 4, "route.lapz");
  expectError("extends: warehouse_loop\nrobot:\n  cameras:\n    - name: a\n      hfov: 60\n", 5,
              "robot.cameras[0].hfov");
  expectError("extends: warehouse_loop\nroute:\n  max_speed: 2.0\n", 3, "route.max_speed");
  expectError("extends: warehouse_loop\nnoise:\n  pixel_noise_px: abc\n", 3, "noise.pixel_noise_px");
  expectError("extends: warehouse_loop\nworlds: {}\n", 2, "worlds");
  expectError("extends: warehouse_loop\nevents:\n  kidnap:\n    distance: 5\n", 3, "events.kidnap");
  // Errors found after reading (line unknown) still name the file and key.
  expectError("extends: warehouse_loop\nrates:\n  camera_phase_ms:\n    - {camera: middle, phase_ms: 3}\n", 0,
              "rates.camera_phase_ms");
  expectError("extends: no_such_scenario\n", 1, "extends");
}

TEST(Scenario, TagIdsMustExistInTheirFamily) {
  const Scenario s = parseScenario("extends: warehouse_loop\nworld:\n  tags:\n    first_id: 560\n", "ids.yaml",
                                   VISUALLOC_REPO_ROOT "/libvisualloc/scenarios");
  try {
    simulate(s, {});
    FAIL() << "tag36h11 has 587 ids";
  } catch (const InputError& e) {
    EXPECT_EQ(e.key(), "world.tags.first_id") << e.what();
  }
  const Scenario f = parseScenario("extends: warehouse_loop\nworld:\n  tags:\n    family: tag99h1\n", "f.yaml",
                                   VISUALLOC_REPO_ROOT "/libvisualloc/scenarios");
  EXPECT_THROW(simulate(f, {}), InputError);
}

TEST(Scenario, NamesAndPathsResolve) {
  const std::string by_name = resolveScenarioPath("sparse");
  EXPECT_EQ(resolveScenarioPath("sparse.yaml"), by_name);  // not in the current folder: the built-in
  EXPECT_EQ(resolveScenarioPath(by_name), by_name);
  EXPECT_THROW(resolveScenarioPath("/no/such/dir/sparse.yaml"), InputError);
}

TEST(Scenario, UnknownNameListsTheBuiltins) {
  try {
    resolveScenarioPath("warehouse_lop");
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("warehouse_loop"), std::string::npos) << e.what();
  }
}

TEST(Scenario, WorldYamlRoundTrips) {
  const Scenario s = loadScenario(resolveScenarioPath("warehouse_loop"));
  const std::string dir = VISUALLOC_TEST_TMP;
  std::filesystem::create_directories(dir);
  saveWorldYaml(World(s.world), dir + "/world_roundtrip.yaml");
  const World w = loadWorldYaml(dir + "/world_roundtrip.yaml");
  ASSERT_EQ(w.walls().size(), s.world.walls.size());
  ASSERT_EQ(w.columns().size(), s.world.columns.size());
  for (std::size_t i = 0; i < w.walls().size(); ++i) {
    EXPECT_EQ(w.walls()[i].name, s.world.walls[i].name);
    EXPECT_EQ(w.walls()[i].to, s.world.walls[i].to);
  }
}

}  // namespace
}  // namespace visualloc
