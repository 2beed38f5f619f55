// Test support (tests only): the README's "Any rig" figures of a sweep of
// randomized worlds (eval/world_sweep.h), bound to doc/figures.yaml
// (testing/figures.h), and the one-line print of a world's row. Shared by
// world_sweep_test.cc (from sightings) and world_sweep_images_test.cc (from
// rendered images).
#pragma once

#include <cstdio>
#include <string>
#include <vector>

#include "eval/world_sweep.h"
#include "testing/figures.h"

namespace visualloc::testing {

// Per group (prefix.GROUP.*): the counts exactly, the worst errors within
// 1.3x, the slowest first fix within 2x (Band). Groups: "all" and, with
// by_group, each rig group (rigGroup).
inline void checkSweepFigures(const std::string& prefix, const std::vector<WorldSweepRow>& rows, bool by_group) {
  for (const auto& [group, g] : summarizeSweep(rows)) {
    if (!by_group && group != "all") continue;
    const std::string k = prefix + "." + group + ".";
    checkFigure(k + "worlds", g.worlds, Band::kCount);
    checkFigure(k + "covered", g.covered, Band::kCount);
    checkFigure(k + "within_bounds", g.within_bounds, Band::kCount);
    checkFigure(k + "ekf_worse_than_seed", g.ekf_worse_than_seed, Band::kCount);
    checkFigure(k + "worst_pos_rmse_m", g.worst_pos_rmse_m, Band::kError);
    checkFigure(k + "worst_pos_max_m", g.worst_pos_max_m, Band::kError);
    checkFigure(k + "worst_yaw_rmse_deg", g.worst_yaw_rmse_deg, Band::kError);
    checkFigure(k + "slowest_first_fix_s", g.slowest_first_fix_s, Band::kRecovery);
  }
}

inline void printSweepRow(const WorldSweepRow& r) {
  std::printf(
      "world %2llu %-26s %d cam tag %.2f m cover %3.0f %%  fix %.1f s  ekf %6.1f mm max %6.1f mm yaw %.3f deg | seed "
      "%7.1f mm max %7.1f mm yaw %.3f deg\n",
      static_cast<unsigned long long>(r.seed), r.models.c_str(), r.cameras, r.tag_size_m, 100.0 * r.coverage,
      r.ekf_first_fix_s, r.ekf_ok ? 1e3 * r.ekf.pos_rmse_m : -1.0, r.ekf_ok ? 1e3 * r.ekf.pos_max_m : -1.0,
      r.ekf_ok ? r.ekf.yaw_rmse_deg : -1.0, r.seed_ok ? 1e3 * r.seed_fusion.pos_rmse_m : -1.0,
      r.seed_ok ? 1e3 * r.seed_fusion.pos_max_m : -1.0, r.seed_ok ? r.seed_fusion.yaw_rmse_deg : -1.0);
  std::fflush(stdout);
}

}  // namespace visualloc::testing
