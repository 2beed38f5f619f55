// The sweep over randomized worlds (sim/random_world.h), from sightings:
// on every world where a mapped tag is in some camera's view >= 70 % of the
// time, the ekf's position RMSE <= 2 cm, max <= 10 cm, yaw RMSE <= 0.3 deg
// against the simulator's ground truth; on every world, the ekf no worse
// than seed. 60 s drives (CI cost).
#include <algorithm>
#include <cstdio>
#include <cstdlib>

#include <gtest/gtest.h>

#include "localizer/world_sweep.h"

namespace visualloc {
namespace {

constexpr int kSeeds = 24;

void print(const WorldSweepRow& r) {
  std::printf("world %2llu %-26s %d cam tag %.2f m cover %3.0f %%  ekf %6.1f mm max %6.1f mm yaw %.3f deg | seed %7.1f mm max %7.1f mm yaw %.3f deg\n",
              static_cast<unsigned long long>(r.seed), r.models.c_str(), r.cameras, r.tag_size_m,
              100.0 * r.coverage, r.ekf_ok ? 1e3 * r.ekf.pos_rmse_m : -1.0, r.ekf_ok ? 1e3 * r.ekf.pos_max_m : -1.0,
              r.ekf_ok ? r.ekf.yaw_rmse_deg : -1.0, r.seed_ok ? 1e3 * r.seed_fusion.pos_rmse_m : -1.0,
              r.seed_ok ? 1e3 * r.seed_fusion.pos_max_m : -1.0, r.seed_ok ? r.seed_fusion.yaw_rmse_deg : -1.0);
}

TEST(WorldSweep, EkfMeetsTheBoundsOnEveryCoveredWorldAndIsNeverWorseThanSeed) {
  int covered = 0;
  for (std::uint64_t seed = 1; seed <= kSeeds; ++seed) {
    WorldSweepOptions o;
    if (getenv("SWEEP_DIAG")) o.adjust = [](Scenario* s) {
      const std::string d = getenv("SWEEP_DIAG");
      if (d.find('o') != std::string::npos) s->noise.odometry = OdometryNoiseSpec{};
      if (d.find('p') != std::string::npos) s->noise.pixel_noise_px = 0.01;
      auto& n = s->noise.odometry;
      if (d.find('d') != std::string::npos) n.yaw_drift_deg_per_m = std::clamp(n.yaw_drift_deg_per_m, -0.1, 0.1);
      if (d.find('r') != std::string::npos) n.yaw_noise_deg_per_sqrt_rad = std::min(n.yaw_noise_deg_per_sqrt_rad, 0.3);
      if (d.find('m') != std::string::npos) n.yaw_noise_deg_per_sqrt_m = std::min(n.yaw_noise_deg_per_sqrt_m, 0.05);
      if (d.find('t') != std::string::npos) n.distance_noise_m_per_sqrt_m = std::min(n.distance_noise_m_per_sqrt_m, 0.01);
    };
    const WorldSweepRow r = runRandomWorld(seed, o);
    print(r);
    if (getenv("SWEEP_DUMP") && std::atoi(getenv("SWEEP_DUMP")) == static_cast<int>(seed))
      for (std::size_t i = 0; i < r.ekf.errors.size(); i += 40)
        std::printf("  t %.1f err %.3f yaw %.2f\n", (r.ekf.errors[i].stamp_ns - r.ekf.errors[0].stamp_ns) * 1e-9,
                    r.ekf.errors[i].position_m, r.ekf.errors[i].yaw_rad * 57.3);
    if (r.coverage >= 0.7) {
      ++covered;
      ASSERT_TRUE(r.ekf_ok) << "world " << seed;
      EXPECT_LE(r.ekf.pos_rmse_m, 0.02) << "world " << seed;
      EXPECT_LE(r.ekf.pos_max_m, 0.10) << "world " << seed;
      EXPECT_LE(r.ekf.yaw_rmse_deg, 0.3) << "world " << seed;
    }
    if (r.seed_ok) {
      EXPECT_TRUE(r.ekf_ok) << "world " << seed;
      if (r.ekf_ok) EXPECT_LE(r.ekf.pos_rmse_m, std::max(1.05 * r.seed_fusion.pos_rmse_m, r.seed_fusion.pos_rmse_m + 0.002)) << "world " << seed;
    }
  }
  EXPECT_GE(covered, kSeeds / 2) << "most worlds should be covered, or the sweep tests little";
}

}  // namespace
}  // namespace visualloc
