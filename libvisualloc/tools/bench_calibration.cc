// `visualloc bench calibration [--seeds N] [--first S] [--tag-noise PX] [--bootstrap N]`:
// the randomized worlds (sim/random_world.h) with corner noise correlated
// within a tag, calibrated from 5 cm / 5 deg off with no camera fixed
// (eval/calibration_sweep.h), against the simulator's truth. One row
// per world: its rig, per camera the largest |error| / sigma over the six
// DOF with the honest and with the formal standard deviation; then how many
// worlds have every observable camera within 3 sigma. Last line: one JSON
// object.
#include <algorithm>
#include <cstdio>
#include <string>

#include "cli_args.h"
#include "commands.h"
#include "json_writer.h"
#include "visualloc/eval/calibration_sweep.h"

namespace visualloc::cli {

int runBenchCalibration(int argc, char** argv) {
  Args args("visualloc bench calibration [--seeds N] [--first S] [--tag-noise PX] [--bootstrap N]",
            {{"seeds", true, false, "number of worlds (default 40)", "N"},
             {"first", true, false, "first world (default 1)", "S"},
             {"tag-noise", true, false, "common corner shift per tag per image, px std (default 0.2)", "PX"},
             {"bootstrap", true, false, "bootstrap replicates of each calibration (default 30)", "N"}},
            argc, argv);
  if (args.help()) {
    std::printf("%s", args.helpText().c_str());
    return 0;
  }
  if (!args.positional().empty()) throw CliError("unexpected argument '" + args.positional().front() + "'");
  const long long seeds = args.getInt("seeds", 40), first = args.getInt("first", 1);
  if (seeds < 1 || seeds > 10000) throw CliError("--seeds must be in 1..10000");
  if (first < 0) throw CliError("--first must be >= 0");
  CalibrationSweepOptions o;
  o.corner_noise_per_tag_px = args.getDouble("tag-noise", o.corner_noise_per_tag_px);
  if (!(o.corner_noise_per_tag_px >= 0.0 && o.corner_noise_per_tag_px <= 5.0))
    throw CliError("--tag-noise must be in 0..5 px");
  o.bootstrap_replicates = static_cast<int>(args.getInt("bootstrap", o.bootstrap_replicates));
  if (o.bootstrap_replicates < 0) throw CliError("--bootstrap must be >= 0");

  std::printf("%5s %-26s %4s %8s | %-44s | %-44s\n", "world", "rig", "cams", "time s",
              "max |err|/sigma per camera, honest", "formal");
  // A world none of whose cameras the data observe (all reported weak) is
  // counted apart: it has nothing to cover.
  int worlds = 0, stopped = 0, all_weak = 0, within = 0, formal_within = 0, cameras = 0, cameras_within = 0;
  double worst = 0.0;
  for (long long s = first; s < first + seeds; ++s) {
    const CalibrationSweepRow r = runCalibrationWorld(static_cast<std::uint64_t>(s), o);
    ++worlds;
    if (r.stopped) {
      ++stopped;
      std::printf("%5lld %-26s %4d %8.1f | stopped: %s\n", s, r.rig.c_str(), r.cameras, r.seconds, r.message.c_str());
      std::fflush(stdout);
      continue;
    }
    bool any_observable = false;
    for (const CalibrationSweepCamera& c : r.results) any_observable = any_observable || c.observable;
    if (!any_observable) ++all_weak;
    within += any_observable && r.within;
    formal_within += any_observable && r.formal_within;
    std::string honest, formal;
    for (const CalibrationSweepCamera& c : r.results) {
      char buf[64];
      if (!c.observable) {
        honest += " weak";
        formal += " weak";
        continue;
      }
      ++cameras;
      cameras_within += c.max_ratio <= o.sigmas;
      worst = std::max(worst, c.max_ratio);
      std::snprintf(buf, sizeof(buf), " %.2f", c.max_ratio);
      honest += buf;
      std::snprintf(buf, sizeof(buf), " %.2f", c.max_formal_ratio);
      formal += buf;
    }
    std::printf("%5lld %-26s %4d %8.1f |%-45s |%-45s %s\n", s, r.rig.c_str(), r.cameras, r.seconds, honest.c_str(),
                formal.c_str(), r.within ? "" : "<-- outside");
    std::fflush(stdout);
  }
  const int solved = worlds - stopped - all_weak;
  std::printf("\n%d worlds (tag noise %.2f px, %d bootstrap replicates): %d stopped with an error, %d with every "
              "camera reported weak; of the %d others, every observable camera within 3 sigma in %d (%.0f %%) with "
              "the honest sigma, %d (%.0f %%) with the formal one; cameras within: %d of %d; worst %.2f sigma\n",
              worlds, o.corner_noise_per_tag_px, o.bootstrap_replicates, stopped, all_weak, solved, within,
              solved ? 100.0 * within / solved : 0.0, formal_within, solved ? 100.0 * formal_within / solved : 0.0,
              cameras_within, cameras, worst);
  JsonObject json;
  json.add("seeds", seeds)
      .add("first", first)
      .add("tag_noise_px", o.corner_noise_per_tag_px)
      .add("bootstrap", static_cast<long long>(o.bootstrap_replicates))
      .add("worlds", static_cast<long long>(worlds))
      .add("stopped", static_cast<long long>(stopped))
      .add("all_weak", static_cast<long long>(all_weak))
      .add("within_honest", static_cast<long long>(within))
      .add("within_formal", static_cast<long long>(formal_within))
      .add("cameras", static_cast<long long>(cameras))
      .add("cameras_within_honest", static_cast<long long>(cameras_within))
      .add("worst_sigma_ratio", worst);
  std::printf("%s\n", json.str().c_str());
  return 0;
}

}  // namespace visualloc::cli
