// The sweep of randomized worlds (sim/random_world.h) from RENDERED IMAGES:
// each 20 s drive rendered as `visualloc simulate --images` writes it, read
// back as `visualloc localize` reads it, localized with guided detection
// (libapriltag) by the ekf and by seed (eval/world_sweep.h, images_dir), and
// scored against the simulator's ground truth. Issue #13's bounds on every
// covered world (a mapped tag in some camera's view in >= 70 % of the 0.5 s
// intervals): ekf pos RMSE <= 2 cm, max <= 10 cm, yaw RMSE <= 0.3 deg; on
// every world the ekf no worse than seed over the same span (5 % or 2 mm of
// slack, as from sightings).
//
// Rendering and detecting cost about 1-2.5 min of CPU a world, so:
// - scripts/benchmark (producer sweep_images; VISUALLOC_FIGURES_OUT set), or
//   VISUALLOC_SWEEP_IMAGES_ALL=1, runs worlds 1-6 (kAllWorlds): every
//   figure of doc/sweeps.md's "from rendered images" table, each world's
//   row and the summary;
// - a normal run (CI) runs worlds kCiWorlds only, and checks their rows (the
//   README's table) against doc/figures.yaml (testing/figures.h bands: errors within
//   1.3x, first fix within 2x, coverage within 0.02, camera counts exactly)
//   and the bounds above (about 1.5 min of CPU).
// The images go to VISUALLOC_TEST_TMP/world_sweep_images/world_N and are
// removed after each world (100-200 MB each).
#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "eval/world_sweep.h"
#include "eval/world_sweep_figures.h"
#include "testing/figures.h"

namespace visualloc {
namespace {

constexpr std::uint64_t kAllWorlds = 6;  // worlds 1..6
// The worlds CI runs (about 1 min of CPU each): the two covered ones with
// fisheye cameras, world 3 (equidistant + pinhole + plumb_bob) and world 6
// (three equidistant cameras).
const std::vector<std::uint64_t> kCiWorlds{3, 6};
constexpr double kDurationS = 20.0;

bool runAllWorlds() {
  const char* all = std::getenv("VISUALLOC_SWEEP_IMAGES_ALL");
  return testing::measuringFigures() || (all && *all && std::string(all) != "0");
}

// A world's row of the README table (prefix sweep_images.world_N.*).
void checkWorldFigures(const WorldSweepRow& r) {
  using testing::Band;
  using testing::checkFigure;
  const std::string k = "sweep_images.world_" + std::to_string(r.seed) + ".";
  int pinhole = 0, plumb_bob = 0, equidistant = 0;
  for (std::size_t a = 0, b = 0; a <= r.models.size(); a = b + 1) {
    b = r.models.find('+', a);
    if (b == std::string::npos) b = r.models.size();
    const std::string m = r.models.substr(a, b - a);
    pinhole += m == "pinhole";
    plumb_bob += m == "plumb_bob";
    equidistant += m == "equidistant";
  }
  checkFigure(k + "cameras", r.cameras, Band::kCount);
  // Models present in the rig (rigModelsLabel lists each model once).
  checkFigure(k + "has_pinhole", pinhole, Band::kCount);
  checkFigure(k + "has_plumb_bob", plumb_bob, Band::kCount);
  checkFigure(k + "has_equidistant", equidistant, Band::kCount);
  checkFigure(k + "tag_size_m", r.tag_size_m, Band::kError);
  checkFigure(k + "coverage", r.coverage, Band::kFraction);
  checkFigure(k + "ekf_ok", r.ekf_ok, Band::kCount);
  if (!r.ekf_ok) return;
  checkFigure(k + "pos_rmse_m", r.ekf.pos_rmse_m, Band::kError);
  checkFigure(k + "pos_max_m", r.ekf.pos_max_m, Band::kError);
  checkFigure(k + "yaw_rmse_deg", r.ekf.yaw_rmse_deg, Band::kError);
  checkFigure(k + "first_fix_s", r.ekf_first_fix_s, Band::kRecovery);
  if (r.seed_same_span_ok) checkFigure(k + "seed_pos_rmse_m", r.seed_same_span.pos_rmse_m, Band::kError);
}

TEST(WorldSweepImages, EkfMeetsTheBoundsOnCoveredWorldsFromRenderedImagesAndIsNeverWorseThanSeed) {
  const bool all = runAllWorlds();
  std::vector<std::uint64_t> seeds = kCiWorlds;
  if (all) {
    seeds.clear();
    for (std::uint64_t s = 1; s <= kAllWorlds; ++s) seeds.push_back(s);
  }
  const std::string dir = std::string(VISUALLOC_TEST_TMP) + "/world_sweep_images";
  WorldSweepOptions o;
  o.duration_s = kDurationS;
  o.images_dir = dir;
  std::vector<WorldSweepRow> rows;
  for (const std::uint64_t seed : seeds) {
    const WorldSweepRow r = runRandomWorld(seed, o);
    std::filesystem::remove_all(dir + "/world_" + std::to_string(seed));
    testing::printSweepRow(r);
    rows.push_back(r);
    if (r.coverage >= 0.7) {
      ASSERT_TRUE(r.ekf_ok) << "world " << seed;
      EXPECT_LE(r.ekf.pos_rmse_m, 0.02) << "world " << seed;
      EXPECT_LE(r.ekf.pos_max_m, 0.10) << "world " << seed;
      EXPECT_LE(r.ekf.yaw_rmse_deg, 0.3) << "world " << seed;
    }
    if (r.seed_ok) {
      EXPECT_TRUE(r.ekf_ok) << "world " << seed;
      ASSERT_TRUE(r.seed_same_span_ok) << "world " << seed;
      const double seed_rmse = r.seed_same_span.pos_rmse_m;
      if (r.ekf_ok) EXPECT_LE(r.ekf.pos_rmse_m, std::max(1.05 * seed_rmse, seed_rmse + 0.002)) << "world " << seed;
    }
    checkWorldFigures(r);
  }
  if (!all) return;
  int covered = 0;
  for (const WorldSweepRow& r : rows) covered += r.coverage >= 0.7;
  EXPECT_GE(covered, 4) << "most worlds should be covered, or the sweep tests little";
  testing::checkSweepFigures("sweep_images", rows, false);
}

}  // namespace
}  // namespace visualloc
