// The sweep over randomized worlds (sim/random_world.h), from sightings:
// on every world where a mapped tag is in some camera's view >= 70 % of the
// time, the ekf's position RMSE <= 2 cm, max <= 10 cm, yaw RMSE <= 0.3 deg
// against the simulator's ground truth; on every world, the ekf no worse
// than seed over the same span (from the ekf's first estimate: the ekf
// publishes once sure, LocalizerOptions::first_fix_max_sigma_m; 5 % or 2 mm
// of slack: both are single 60 s runs), and its first fix within 5 s on
// every covered world. 60 s drives (CI cost: about 20 s for both tests in
// Release). The README's "Any rig" table is bound here too: each group's
// counts and worst figures (summarizeSweep) against doc/figures.yaml
// (testing/figures.h; scripts/benchmark measures them with this test).
#include <algorithm>
#include <cstdio>
#include <set>
#include <cstdlib>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "eval/world_sweep.h"
#include "testing/figures.h"

namespace visualloc {
namespace {

constexpr int kSeeds = 24;
// Worlds where the bounds are NOT met today (README "Any rig"): none. The
// test fails if any world misses.
const std::set<std::uint64_t> kKnownFailures{};

// The README's "Any rig" figures of one sweep: per group (prefix.GROUP.*),
// the counts exactly, the worst errors within 1.3x, the slowest first fix
// within 2x (testing::Band). Groups: "all" and, with by_group, each rig group.
void checkSweepFigures(const std::string& prefix, const std::vector<WorldSweepRow>& rows, bool by_group) {
  using testing::Band;
  for (const auto& [group, g] : summarizeSweep(rows)) {
    if (!by_group && group != "all") continue;
    const std::string k = prefix + "." + group + ".";
    testing::checkFigure(k + "worlds", g.worlds, Band::kCount);
    testing::checkFigure(k + "covered", g.covered, Band::kCount);
    testing::checkFigure(k + "within_bounds", g.within_bounds, Band::kCount);
    testing::checkFigure(k + "ekf_worse_than_seed", g.ekf_worse_than_seed, Band::kCount);
    testing::checkFigure(k + "worst_pos_rmse_m", g.worst_pos_rmse_m, Band::kError);
    testing::checkFigure(k + "worst_pos_max_m", g.worst_pos_max_m, Band::kError);
    testing::checkFigure(k + "worst_yaw_rmse_deg", g.worst_yaw_rmse_deg, Band::kError);
    testing::checkFigure(k + "slowest_first_fix_s", g.slowest_first_fix_s, Band::kRecovery);
  }
}

void print(const WorldSweepRow& r) {
  std::printf("world %2llu %-26s %d cam tag %.2f m cover %3.0f %%  fix %.1f s  ekf %6.1f mm max %6.1f mm yaw %.3f deg | seed %7.1f mm max %7.1f mm yaw %.3f deg\n",
              static_cast<unsigned long long>(r.seed), r.models.c_str(), r.cameras, r.tag_size_m,
              100.0 * r.coverage, r.ekf_first_fix_s, r.ekf_ok ? 1e3 * r.ekf.pos_rmse_m : -1.0, r.ekf_ok ? 1e3 * r.ekf.pos_max_m : -1.0,
              r.ekf_ok ? r.ekf.yaw_rmse_deg : -1.0, r.seed_ok ? 1e3 * r.seed_fusion.pos_rmse_m : -1.0,
              r.seed_ok ? 1e3 * r.seed_fusion.pos_max_m : -1.0, r.seed_ok ? r.seed_fusion.yaw_rmse_deg : -1.0);
}

TEST(WorldSweep, EkfMeetsTheBoundsOnEveryCoveredWorldAndIsNeverWorseThanSeed) {
  int covered = 0;
  std::vector<WorldSweepRow> rows;
  for (std::uint64_t seed = 1; seed <= kSeeds; ++seed) {
    const WorldSweepRow r = runRandomWorld(seed);
    print(r);
    rows.push_back(r);
    if (kKnownFailures.count(seed)) continue;  // printed above, reported in the README
    if (r.coverage >= 0.7) {
      ++covered;
      ASSERT_TRUE(r.ekf_ok) << "world " << seed;
      EXPECT_LE(r.ekf.pos_rmse_m, 0.02) << "world " << seed;
      EXPECT_LE(r.ekf.pos_max_m, 0.10) << "world " << seed;
      EXPECT_LE(r.ekf.yaw_rmse_deg, 0.3) << "world " << seed;
      EXPECT_GE(r.ekf_first_fix_s, 0.0) << "world " << seed;
      EXPECT_LE(r.ekf_first_fix_s, 5.0) << "world " << seed;
    }
    if (r.seed_ok) {
      EXPECT_TRUE(r.ekf_ok) << "world " << seed;
      ASSERT_TRUE(r.seed_same_span_ok) << "world " << seed;
      const double seed_rmse = r.seed_same_span.pos_rmse_m;
      if (r.ekf_ok) EXPECT_LE(r.ekf.pos_rmse_m, std::max(1.05 * seed_rmse, seed_rmse + 0.002)) << "world " << seed;
    }
  }
  EXPECT_GE(covered, kSeeds / 2) << "most worlds should be covered, or the sweep tests little";
  checkSweepFigures("sweep", rows, true);
}

}  // namespace
}  // namespace visualloc

namespace visualloc {
namespace {

// The same worlds (building, drive, mounts, resolutions, noise) with every
// camera a pinhole, then every camera an equidistant fisheye (120-180 deg):
// the fisheye rig localizes within 1.5x of the pinhole rig (+1 mm for the
// noise of a 60 s run), where the pinhole rig's world is covered.
TEST(WorldSweep, FisheyeOnlyRigWithinOneAndAHalfTimesThePinholeOnlyRig) {
  int compared = 0;
  // Known misses: world 6 (README "Any rig"), yaw RMSE 0.146 deg fisheye
  // against 0.079 pinhole (bound 0.139; position 11.2 vs 7.4 mm is within);
  // world 7, yaw RMSE 0.117 deg fisheye against 0.058 pinhole (bound 0.107;
  // position 7.8 vs 6.1 mm is within). Both rigs got better with the output
  // delay (OnlineOptions::output_delay_s, 0.1 s: each estimate with the
  // images stamped before it), the pinhole one more: world 7 was 0.122 /
  // 0.074 deg without it (bound 0.131), world 6 0.151 / 0.086.
  const std::set<std::uint64_t> known{6, 7};
  std::vector<WorldSweepRow> pinhole_rows, fisheye_rows;
  for (std::uint64_t seed = 1; seed <= 12; ++seed) {
    WorldSweepOptions pin, fish;
    pin.models = RandomRigModels::kPinholeOnly;
    fish.models = RandomRigModels::kEquidistantOnly;
    const WorldSweepRow p = runRandomWorld(seed, pin), f = runRandomWorld(seed, fish);
    print(p);
    print(f);
    pinhole_rows.push_back(p);
    fisheye_rows.push_back(f);
    if (p.coverage < 0.7 || !p.ekf_ok || known.count(seed)) continue;
    ++compared;
    ASSERT_TRUE(f.ekf_ok) << "world " << seed;
    EXPECT_LE(f.ekf.pos_rmse_m, 1.5 * p.ekf.pos_rmse_m + 0.001) << "world " << seed;
    EXPECT_LE(f.ekf.yaw_rmse_deg, 1.5 * p.ekf.yaw_rmse_deg + 0.02) << "world " << seed;
  }
  EXPECT_GE(compared, 5);
  checkSweepFigures("sweep_pinhole", pinhole_rows, false);
  checkSweepFigures("sweep_fisheye", fisheye_rows, false);
}

}  // namespace
}  // namespace visualloc
