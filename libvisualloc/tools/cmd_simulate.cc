// visualloc simulate: writes a simulated warehouse dataset (doc/formats.md).
#include <chrono>
#include <cstdio>
#include <filesystem>

#include "cli_args.h"
#include "commands.h"
#include "output_guard.h"
#include "visualloc/sim/random_world.h"
#include "visualloc/sim/scenario.h"
#include "visualloc/sim/simulator.h"

namespace visualloc::cli {

int runSimulate(int argc, char** argv) {
  const Args args(
      "visualloc simulate (--scenario NAME|FILE.yaml | --random-world N) --out DIR [--seed N] [--images]\n"
      "                   [--duration S] [--force]",
      {
          {"scenario", true, false, "a built-in scenario name or a scenario file", "NAME|FILE"},
          {"random-world", true, false,
           "instead of --scenario: the randomized world N (rig of 1-4 pinhole / plumb_bob / equidistant cameras, "
           "tag size, heights, rates and odometry errors drawn from N; libvisualloc/scenarios/README.md)",
           "N"},
          {"out", true, false, "the dataset folder to write (created; must be empty unless --force)", "DIR"},
          {"seed", true, false, "random seed (default 1); the same seed gives the same dataset", "N"},
          {"images", false, false, "also render frames.csv + images/<camera>/<stamp_ns>.png", ""},
          {"duration", true, false, "seconds of simulated time (default: the whole route)", "S"},
          {"force", false, false, "write into a non-empty folder, replacing the dataset's files (others stay)", ""},
          {"threads", true, false, "image rendering threads (default: all cores)", "N"},
          {"list", false, false, "list the built-in scenarios and exit", ""},
      },
      argc, argv);
  if (args.help()) {
    std::printf("%s", args.helpText().c_str());
    std::printf("built-in scenarios:");
    for (const auto& n : builtinScenarioNames()) std::printf(" %s", n.c_str());
    std::printf("\n");
    return 0;
  }
  if (args.has("list")) {
    for (const auto& n : builtinScenarioNames()) std::printf("%s\n", n.c_str());
    return 0;
  }
  if (!args.positional().empty()) throw CliError("unexpected argument '" + args.positional().front() + "'");
  const std::string out = args.required("out");
  if (args.has("scenario") == args.has("random-world"))
    throw CliError("give either --scenario or --random-world (one of them)");
  const long long world_seed = args.getInt("random-world", 0);
  if (world_seed < 0) throw CliError("--random-world must be >= 0");
  const std::string scenario_path =
      args.has("scenario") ? resolveScenarioPath(args.required("scenario")) : "random_world:" + std::to_string(world_seed);
  // Checked before simulating (minutes with --images): the folder must be new
  // or empty unless --force, and never holds the scenario under a name the
  // dataset writes (the dataset is written beside it, then moved in).
  std::error_code ec;
  if (std::filesystem::exists(out, ec)) {
    if (!std::filesystem::is_directory(out, ec)) throw CliError("--out " + out + " exists and is not a folder");
    if (!args.has("force") && !std::filesystem::is_empty(out, ec))
      throw CliError("--out " + out + " is not empty (use --force to write the dataset into it)");
    std::vector<std::string> written;
    for (const char* f : {"map.yaml", "rig.yaml", "odometry.csv", "groundtruth.csv", "sightings.csv",
                          "initial_pose.csv", "world.yaml", "simulation.yaml", "frames.csv"})
      written.push_back(out + "/" + f);
    OutputGuard(written, true).check("--scenario", scenario_path);
  }
  const Scenario scenario = args.has("scenario") ? loadScenario(scenario_path)
                                                : randomWorldScenario(static_cast<std::uint64_t>(world_seed));
  SimulationOptions sim;
  const long long seed = args.getInt("seed", 1);
  if (seed < 0) throw CliError("--seed must be >= 0");
  sim.seed = static_cast<std::uint64_t>(seed);
  sim.duration_s = args.getDouble("duration", -1.0);
  if (args.has("duration") && !(sim.duration_s > 0.0)) throw CliError("--duration must be > 0 seconds");
  DatasetWriteOptions write;
  write.images = args.has("images");
  write.force = args.has("force");
  write.threads = static_cast<int>(args.getInt("threads", 0));
  if (write.threads < 0) throw CliError("--threads must be >= 0");

  const auto t0 = std::chrono::steady_clock::now();
  const SimulatedRun run = simulate(scenario, sim);
  const std::size_t images = writeSimulatedDataset(run, out, write);
  const double wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();

  const double duration_s =
      run.groundtruth.size() < 2 ? 0.0 : nsToSeconds(run.groundtruth.back().stamp_ns - run.groundtruth.front().stamp_ns);
  const Pose2 end_truth = toPose2(run.groundtruth.back().pose);
  const Pose2 start_truth = toPose2(run.groundtruth.front().pose);
  const Pose2 end_odo = compose(start_truth, toPose2(run.odometry.back().pose));  // aligned at the start
  std::printf("scenario %s (%s), seed %llu\n", scenario.name.c_str(), scenario.source_file.c_str(),
              static_cast<unsigned long long>(sim.seed));
  if (args.has("random-world")) std::printf("%s", describeWorld(scenario).c_str());
  std::printf("  %.1f s simulated, %.1f m driven, %zu tags, %zu camera frames, %zu sightings%s\n", duration_s,
              run.driven_m, run.map.size(), run.frames.size(), run.sightings.size(),
              run.kidnap_stamp_ns ? ", kidnapped" : "");
  std::printf("  odometry alone ends %.2f m from the truth (aligned at the start)\n",
              std::hypot(end_odo.x - end_truth.x, end_odo.y - end_truth.y));
  if (write.images) std::printf("  %zu images rendered\n", images);
  std::printf("wrote %s in %.1f s\n", out.c_str(), wall_s);
  return 0;
}

}  // namespace visualloc::cli
