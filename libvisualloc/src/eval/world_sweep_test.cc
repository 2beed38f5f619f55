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
#include "eval/world_sweep_figures.h"
#include "testing/figures.h"

namespace visualloc {
namespace {

constexpr int kSeeds = 24;
// Worlds where the bounds are NOT met today (README "Any rig"): none. The
// test fails if any world misses.
const std::set<std::uint64_t> kKnownFailures{};

using testing::checkSweepFigures;
const auto print = testing::printSweepRow;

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
// the fisheye rig localizes within 1.5x of the pinhole rig (+1 mm, +0.02 deg
// for the noise of a 60 s run), where the pinhole rig's world is covered.
// A miss of the yaw bound is allowed only where no estimator could meet it:
// where the lower bound of the fisheye rig's own sightings and odometry
// (sweepLowerBound, a posterior Cramer-Rao bound) is above it, and then the
// ekf must be within 1.3x of that lower bound. Today: world 7 (the fisheye
// rig sees tags in 1 of its 3 cameras: 0.12 m tags fall under the 12 px the
// detector needs at 176 and 129 deg of field; yaw RMSE 0.117 deg, its lower
// bound 0.111 deg, against 1.5 x 0.058 + 0.02 = 0.107 deg). Nothing else is
// excused: a fisheye rig over the bound where its sightings allow better is
// a fault of the filter and fails here.
TEST(WorldSweep, FisheyeOnlyRigWithinOneAndAHalfTimesThePinholeOnlyRig) {
  // The worlds allowed to miss the yaw bound, each only if its lower bound
  // shows the bound out of reach (README "Any rig").
  const std::set<std::uint64_t> kBeyondReach{7};
  int compared = 0, excused = 0;
  std::vector<WorldSweepRow> pinhole_rows, fisheye_rows;
  for (std::uint64_t seed = 1; seed <= 12; ++seed) {
    WorldSweepOptions pin, fish;
    pin.models = RandomRigModels::kPinholeOnly;
    fish.models = RandomRigModels::kEquidistantOnly;
    const WorldSweepRow p = runRandomWorld(seed, pin), f = runRandomWorld(seed, fish);
    print(p);
    print(f);
    std::printf("world %2llu lower bound of the yaw RMSE: pinhole %.3f deg, fisheye %.3f deg\n",
                static_cast<unsigned long long>(seed), p.bound_yaw_rmse_deg, f.bound_yaw_rmse_deg);
    pinhole_rows.push_back(p);
    fisheye_rows.push_back(f);
    if (p.coverage < 0.7 || !p.ekf_ok) continue;
    ++compared;
    ASSERT_TRUE(f.ekf_ok) << "world " << seed;
    EXPECT_LE(f.ekf.pos_rmse_m, 1.5 * p.ekf.pos_rmse_m + 0.001) << "world " << seed;
    const double yaw_bound = 1.5 * p.ekf.yaw_rmse_deg + 0.02;
    if (f.ekf.yaw_rmse_deg <= yaw_bound) continue;
    ++excused;
    EXPECT_TRUE(kBeyondReach.count(seed)) << "world " << seed << ": the fisheye rig misses the relative yaw bound";
    ASSERT_TRUE(f.bound_ok) << "world " << seed;
    EXPECT_GT(f.bound_yaw_rmse_deg, yaw_bound)
        << "world " << seed << ": the fisheye rig's yaw RMSE " << f.ekf.yaw_rmse_deg << " deg misses 1.5x the pinhole rig's ("
        << yaw_bound << " deg) where its sightings allow " << f.bound_yaw_rmse_deg << " deg: a fault of the filter";
    EXPECT_LE(f.ekf.yaw_rmse_deg, 1.3 * f.bound_yaw_rmse_deg) << "world " << seed;
  }
  std::printf("compared %d worlds, %d excused by the lower bound\n", compared, excused);
  EXPECT_GE(compared, 5);
  checkSweepFigures("sweep_pinhole", pinhole_rows, false);
  checkSweepFigures("sweep_fisheye", fisheye_rows, false);
}

}  // namespace
}  // namespace visualloc
