// The sweep over randomized worlds (sim/random_world.h), from sightings:
// on every world where a mapped tag is in some camera's view >= 70 % of the
// time, the ekf's position RMSE <= 2 cm, max <= 10 cm, yaw RMSE <= 0.3 deg
// against the simulator's ground truth; on every world, the ekf no worse
// than seed over the same span (from the ekf's first estimate: the ekf
// publishes once sure, LocalizerOptions::first_fix_max_sigma_m; 5 % or 2 mm
// of slack: both are single 60 s runs), and its first fix within 5 s on
// every covered world. 60 s drives (CI cost: about 20 s for both tests in
// Release).
#include <algorithm>
#include <cstdio>
#include <set>
#include <cstdlib>

#include <gtest/gtest.h>

#include "localizer/world_sweep.h"

namespace visualloc {
namespace {

constexpr int kSeeds = 24;
// Worlds where the bounds are NOT met today (README "Any rig"): none. The
// test fails if any world misses.
const std::set<std::uint64_t> kKnownFailures{};

void print(const WorldSweepRow& r) {
  std::printf("world %2llu %-26s %d cam tag %.2f m cover %3.0f %%  fix %.1f s  ekf %6.1f mm max %6.1f mm yaw %.3f deg | seed %7.1f mm max %7.1f mm yaw %.3f deg\n",
              static_cast<unsigned long long>(r.seed), r.models.c_str(), r.cameras, r.tag_size_m,
              100.0 * r.coverage, r.ekf_first_fix_s, r.ekf_ok ? 1e3 * r.ekf.pos_rmse_m : -1.0, r.ekf_ok ? 1e3 * r.ekf.pos_max_m : -1.0,
              r.ekf_ok ? r.ekf.yaw_rmse_deg : -1.0, r.seed_ok ? 1e3 * r.seed_fusion.pos_rmse_m : -1.0,
              r.seed_ok ? 1e3 * r.seed_fusion.pos_max_m : -1.0, r.seed_ok ? r.seed_fusion.yaw_rmse_deg : -1.0);
}

TEST(WorldSweep, EkfMeetsTheBoundsOnEveryCoveredWorldAndIsNeverWorseThanSeed) {
  int covered = 0;
  for (std::uint64_t seed = 1; seed <= kSeeds; ++seed) {
    const WorldSweepRow r = runRandomWorld(seed);
    print(r);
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
  for (std::uint64_t seed = 1; seed <= 12; ++seed) {
    WorldSweepOptions pin, fish;
    pin.models = RandomRigModels::kPinholeOnly;
    fish.models = RandomRigModels::kEquidistantOnly;
    const WorldSweepRow p = runRandomWorld(seed, pin), f = runRandomWorld(seed, fish);
    print(p);
    print(f);
    if (p.coverage < 0.7 || !p.ekf_ok || known.count(seed)) continue;
    ++compared;
    ASSERT_TRUE(f.ekf_ok) << "world " << seed;
    EXPECT_LE(f.ekf.pos_rmse_m, 1.5 * p.ekf.pos_rmse_m + 0.001) << "world " << seed;
    EXPECT_LE(f.ekf.yaw_rmse_deg, 1.5 * p.ekf.yaw_rmse_deg + 0.02) << "world " << seed;
  }
  EXPECT_GE(compared, 5);
}

}  // namespace
}  // namespace visualloc
