// visualloc evaluate: how far estimates are from the ground truth
// (eval/trajectory_metrics.h); the last line printed is one JSON object.
#include <cstdio>
#include <fstream>
#include <optional>

#include "cli_args.h"
#include "commands.h"
#include "json_writer.h"
#include "output_guard.h"
#include "visualloc/eval/trajectory_metrics.h"
#include "visualloc/eval/trajectory_plot.h"
#include "visualloc/io/csv_files.h"
#include "visualloc/io/yaml_files.h"
#include "visualloc/sim/world.h"

namespace visualloc::cli {
namespace {

std::string folderOf(const std::string& path) {
  const auto slash = path.rfind('/');
  return slash == std::string::npos ? "." : path.substr(0, slash);
}

void printMetrics(const char* what, const TrajectoryMetrics& m) {
  std::printf("%s: %zu matched (%zu not matched: skipped, outside the truth or at a jump)\n", what, m.n,
              m.n_unmatched);
  std::printf("  position RMSE  %8.3f m   (mean %.3f m)\n", m.pos_rmse_m, m.pos_mean_m);
  std::printf("  position max   %8.3f m   (at %.3f s)\n", m.pos_max_m, nsToSeconds(m.pos_max_stamp_ns));
  std::printf("  yaw RMSE       %8.3f deg (max %.2f deg)\n", m.yaw_rmse_deg, m.yaw_max_deg);
}

}  // namespace

int runEvaluate(int argc, char** argv) {
  const Args args(
      "visualloc evaluate --truth groundtruth.csv --estimates estimates.csv [--plot out.png] [--skip S] "
      "[--map map.yaml] [--odometry odometry.csv] [--jump-at STAMP_NS] [--force]",
      {
          {"truth", true, false, "ground truth T_map_base (stamp_ns,x,y,z,qx,qy,qz,qw)", "FILE"},
          {"estimates", true, false, "estimated T_map_base; extra columns after the pose are allowed", "FILE"},
          {"plot", true, false, "write a top-view plot (PNG)", "FILE"},
          {"skip", true, false, "ignore estimates in the first S seconds of the truth (default 0)", "S"},
          {"map", true, false, "map.yaml: draw the tags (and the walls of world.yaml beside it)", "FILE"},
          {"world", true, false, "world.yaml with walls and columns (default: next to --map)", "FILE"},
          {"odometry", true, false, "odometry.csv (T_odom_base): also evaluate odometry alone, aligned at start",
           "FILE"},
          {"jump-at", true, false, "stamp of a known jump (kidnap, bad start); default: detected", "STAMP_NS"},
          {"threshold", true, false, "convergence threshold in metres (default 0.10)", "M"},
          {"title", true, false, "plot title", "TEXT"},
          {"force", false, false, "replace an existing --plot file (never an input)"},
      },
      argc, argv);
  if (args.help()) {
    std::printf("%s", args.helpText().c_str());
    std::printf(
        "Each estimate is compared with the truth interpolated at its stamp (x-y distance, yaw difference).\n"
        "A jump (a step of the truth > 0.5 m, a first error > 1 m, or --jump-at) gives the time to converge:\n"
        "until the error stays under the threshold for 1 s. The last line is one JSON object.\n");
    return 0;
  }
  if (!args.positional().empty()) throw CliError("unexpected argument '" + args.positional().front() + "'");
  EvaluationOptions opt;
  opt.skip_s = args.getDouble("skip", 0.0);
  if (opt.skip_s < 0) throw CliError("--skip must be >= 0 seconds");
  opt.converge_threshold_m = args.getDouble("threshold", 0.10);
  if (!(opt.converge_threshold_m > 0)) throw CliError("--threshold must be > 0 metres");
  if (args.has("jump-at")) opt.jump_at_ns = args.getInt("jump-at", 0);

  const std::string truth_path = args.required("truth");
  if (args.has("plot")) {  // checked before any work: never an input, an existing file only with --force
    std::vector<std::string> inputs = {truth_path, args.required("estimates")};
    for (const char* f : {"map", "world", "odometry"})
      if (args.has(f)) inputs.push_back(args.get(f));
    if (args.has("map")) inputs.push_back(folderOf(args.get("map")) + "/world.yaml");
    OutputGuard(inputs, args.has("force")).check("--plot", args.get("plot"));
  }
  const auto truth = readPosesCsv(truth_path);
  const auto estimates = readPosesCsv(args.required("estimates"));
  const TrajectoryMetrics m = evaluateTrajectory(truth, estimates, opt);
  printMetrics("estimates", m);
  if (m.jump_ns) {
    std::printf("  jump at %lld ns (%s): ", static_cast<long long>(*m.jump_ns), m.jump_source.c_str());
    if (m.converge_s)
      std::printf("back under %.2f m after %.2f s\n", opt.converge_threshold_m, *m.converge_s);
    else
      std::printf("did not come back under %.2f m\n", opt.converge_threshold_m);
  }

  std::optional<TrajectoryMetrics> odo_metrics;
  std::vector<StampedPose> odo_aligned;
  if (args.has("odometry")) {
    odo_aligned = alignOdometryAtStart(readPosesCsv(args.get("odometry")), truth);
    if (odo_aligned.empty()) throw CliError("--odometry does not overlap the truth in time");
    EvaluationOptions o = opt;
    o.jump_at_ns.reset();
    o.bad_start_error_m = 1e300;  // odometry starts on the truth by construction
    odo_metrics = evaluateTrajectory(truth, odo_aligned, o);
    printMetrics("odometry alone (aligned at the start)", *odo_metrics);
  }

  if (args.has("plot")) {
    std::optional<TagMap> map;
    std::optional<World> world;
    if (args.has("map")) map = loadTagMap(args.get("map"));
    std::string world_path = args.get("world");
    if (world_path.empty() && args.has("map") && std::ifstream(folderOf(args.get("map")) + "/world.yaml").good())
      world_path = folderOf(args.get("map")) + "/world.yaml";
    if (!world_path.empty()) world = loadWorldYaml(world_path);
    TrajectoryPlotInput in;
    in.title = args.get("title", "visualloc evaluate: " + args.get("estimates"));
    in.world = world ? &*world : nullptr;
    in.map = map ? &*map : nullptr;
    in.truth = truth;
    in.odometry = odo_aligned;
    in.estimates = estimates;
    in.metrics = &m;
    in.odometry_metrics = odo_metrics ? &*odo_metrics : nullptr;
    writeTrajectoryPlot(args.get("plot"), in);
    std::printf("plot: %s\n", args.get("plot").c_str());
  }

  JsonObject json;
  json.add("pos_rmse_m", m.pos_rmse_m)
      .add("pos_max_m", m.pos_max_m)
      .add("yaw_rmse_deg", m.yaw_rmse_deg)
      .add("n", static_cast<long long>(m.n));
  if (m.converge_s)
    json.add("converge_s", *m.converge_s);
  else
    json.raw("converge_s", "null");
  if (m.jump_ns) json.add("jump_at_ns", static_cast<long long>(*m.jump_ns)).add("jump_source", m.jump_source);
  if (odo_metrics) json.add("odom_pos_rmse_m", odo_metrics->pos_rmse_m).add("odom_pos_max_m", odo_metrics->pos_max_m);
  std::printf("%s\n", json.str().c_str());
  return 0;
}

}  // namespace visualloc::cli
