// `visualloc bench sweep [--seeds N] [--first S] [--duration S] [--models any|pinhole|equidistant]`:
// the randomized worlds (sim/random_world.h) simulated and localized from
// their sightings (with --images DIR: rendered, then from their images) by the ekf and by seed (eval/world_sweep.h), against
// the simulator's ground truth. One row per world (its rig by camera model,
// tag size, coverage: the share of 0.5 s intervals with a mapped tag in some
// camera's view), then the summary by camera model that README's "Any rig"
// table shows: worlds, covered (>= 70 %), covered worlds within the bounds
// (ekf pos RMSE <= 2 cm, max <= 10 cm, yaw RMSE <= 0.3 deg), the worst
// covered ekf figures, the slowest first fix, and worlds where the ekf is
// worse than seed over the same span (from the ekf's first estimate). The
// "bound deg" column: the lower bound of the yaw RMSE over the ekf's span
// (eval/world_sweep.h, sweepLowerBound: what no estimator of these sightings
// and odometry beats on average). Last line: one JSON object.
#include <algorithm>
#include <cstdio>
#include <map>
#include <string>
#include <vector>

#include "cli_args.h"
#include "commands.h"
#include "eval/world_sweep.h"
#include "json_writer.h"

namespace visualloc::cli {

int runBenchSweep(int argc, char** argv) {
  Args args("visualloc bench sweep [--seeds N] [--first S] [--duration S] [--models any|pinhole|equidistant] [--images DIR]",
            {{"seeds", true, false, "number of worlds (default 24)", "N"},
             {"first", true, false, "first world (default 1)", "S"},
             {"duration", true, false, "seconds of each drive (default 60)", "S"},
             {"models", true, false,
              "camera models of the rigs: any (default, as drawn), pinhole or equidistant (every camera)", "M"},
             {"images", true, false,
              "render each drive into DIR/world_N and localize it from its images (minutes per world)", "DIR"},
             {"threads", true, false, "with --images: rendering threads (default: all cores)", "N"}},
            argc, argv);
  if (args.help()) {
    std::printf("%s", args.helpText().c_str());
    return 0;
  }
  if (!args.positional().empty()) throw CliError("unexpected argument '" + args.positional().front() + "'");
  const long long seeds = args.getInt("seeds", 24), first = args.getInt("first", 1);
  if (seeds < 1 || seeds > 10000) throw CliError("--seeds must be in 1..10000");
  if (first < 0) throw CliError("--first must be >= 0");
  WorldSweepOptions o;
  o.duration_s = args.getDouble("duration", 60.0);
  if (!(o.duration_s > 0.0)) throw CliError("--duration must be > 0 seconds");
  if (args.has("images")) o.images_dir = args.required("images");
  o.render_threads = static_cast<int>(args.getInt("threads", 0));
  if (o.render_threads < 0) throw CliError("--threads must be >= 0");
  const std::string models = args.has("models") ? args.required("models") : "any";
  if (models == "pinhole") {
    o.models = RandomRigModels::kPinholeOnly;
  } else if (models == "equidistant") {
    o.models = RandomRigModels::kEquidistantOnly;
  } else if (models != "any") {
    throw CliError("--models must be any, pinhole or equidistant, got '" + models + "'");
  }

  std::vector<WorldSweepRow> rows;
  std::printf("%5s %-30s %4s %6s %6s | %6s %9s %9s %6s %9s %9s | %9s %9s %9s\n", "world", "rig", "cams", "tag m", "cover",
              "fix s", "ekf mm", "max mm", "at s", "yaw deg", "bound deg", "seed mm", "yaw deg", "same span");
  for (long long s = first; s < first + seeds; ++s) {
    const WorldSweepRow r = runRandomWorld(static_cast<std::uint64_t>(s), o);
    const double max_at_s = r.ekf_ok && !r.ekf.errors.empty()
                                ? 1e-9 * static_cast<double>(r.ekf.pos_max_stamp_ns - r.ekf.errors.front().stamp_ns)
                                : -1.0;
    std::printf("%5lld %-30s %4d %6.2f %5.0f%% | %6.1f %9.1f %9.1f %6.1f %9.3f %9.3f | %9.1f %9.3f %9.1f\n", s,
                r.models.c_str(), r.cameras, r.tag_size_m, 100 * r.coverage, r.ekf_first_fix_s,
                r.ekf_ok ? 1e3 * r.ekf.pos_rmse_m : -1.0, r.ekf_ok ? 1e3 * r.ekf.pos_max_m : -1.0, max_at_s,
                r.ekf_ok ? r.ekf.yaw_rmse_deg : -1.0, r.bound_ok ? r.bound_yaw_rmse_deg : -1.0, r.seed_ok ? 1e3 * r.seed_fusion.pos_rmse_m : -1.0,
                r.seed_ok ? r.seed_fusion.yaw_rmse_deg : -1.0,
                r.seed_same_span_ok ? 1e3 * r.seed_same_span.pos_rmse_m : -1.0);
    rows.push_back(r);
  }
  // By rig group (one camera model, or "mixed") and "all": what README's
  // "Any rig" table shows (world_sweep_test binds it to doc/figures.yaml).
  const std::map<std::string, WorldSweepGroup> groups = summarizeSweep(rows);
  std::printf("\n%-30s %6s %8s %7s %14s %12s %12s %12s %12s\n", "camera models", "worlds", "covered", "within",
              "worst rmse mm", "worst max mm", "worst yaw deg", "worst fix s", "ekf > seed");
  JsonObject json;
  json.add("seeds", seeds).add("first", first).add("duration_s", o.duration_s).add("models", models)
      .add("input", std::string(o.images_dir.empty() ? "sightings" : "images"));
  for (const auto& [key, g] : groups) {
    std::printf("%-30s %6d %8d %7d %14.1f %12.1f %12.3f %12.1f %12d\n", key.c_str(), g.worlds, g.covered,
                g.within_bounds, 1e3 * g.worst_pos_rmse_m, 1e3 * g.worst_pos_max_m, g.worst_yaw_rmse_deg,
                g.slowest_first_fix_s, g.ekf_worse_than_seed);
    if (key == "all")
      json.add("worlds", static_cast<long long>(g.worlds))
          .add("covered", static_cast<long long>(g.covered))
          .add("within_bounds", static_cast<long long>(g.within_bounds))
          .add("worst_pos_rmse_m", g.worst_pos_rmse_m)
          .add("worst_pos_max_m", g.worst_pos_max_m)
          .add("worst_yaw_rmse_deg", g.worst_yaw_rmse_deg)
          .add("worst_first_fix_s", g.slowest_first_fix_s)
          .add("ekf_worse_than_seed", static_cast<long long>(g.ekf_worse_than_seed));
  }
  std::printf("%s\n", json.str().c_str());
  return 0;
}

}  // namespace visualloc::cli
