#include "solver_args.h"

#include <cstdio>

namespace visualloc::cli {

std::vector<OptionSpec> solverOptionSpecs() {
  return {
      {"loss", true, false, "robust loss: huber (default) | cauchy | none", "NAME"},
      {"loss-scale", true, false, "robust loss scale on a sighting's RMS corner error, px (default 1)", "PX"},
      {"outlier-px", true, false, "outlier threshold floor, px RMS per sighting (default 3)", "PX"},
      {"planar", true, false, "planar prior (base_link on the floor): auto (with odometry) | on | off", "MODE"},
      {"no-odometry", false, false, "ignore DIR/odometry.csv"},
      {"frame-tolerance-ns", true, false, "sightings this close in time form one frame (default 0)", "NS"},
      {"max-iterations", true, false, "Ceres iterations per solve (default 100)", "N"},
      {"threads", true, false, "Ceres threads (default 2)", "N"},
      {"quiet", false, false, "no progress on stderr"},
  };
}

std::vector<OptionSpec> withSolverOptions(std::vector<OptionSpec> specs) {
  for (OptionSpec& s : solverOptionSpecs()) specs.push_back(std::move(s));
  return specs;
}

void applySolverOptions(const Args& args, CalibrationOptions* opt) {
  if (!parseRobustLoss(args.get("loss", "huber"), &opt->loss))
    throw CliError("--loss must be huber, cauchy or none, got '" + args.get("loss") + "'");
  opt->loss_scale_px = args.getDouble("loss-scale", opt->loss_scale_px);
  opt->outlier_min_px = args.getDouble("outlier-px", opt->outlier_min_px);
  const std::string planar = args.get("planar", "auto");
  if (planar == "auto")
    opt->planar_prior = PlanarPrior::kAuto;
  else if (planar == "on")
    opt->planar_prior = PlanarPrior::kOn;
  else if (planar == "off")
    opt->planar_prior = PlanarPrior::kOff;
  else
    throw CliError("--planar must be auto, on or off, got '" + planar + "'");
  opt->frame_tolerance_ns = args.getInt("frame-tolerance-ns", 0);
  opt->max_iterations = static_cast<int>(args.getInt("max-iterations", opt->max_iterations));
  opt->num_threads = static_cast<int>(args.getInt("threads", opt->num_threads));
  if (opt->num_threads < 1) throw CliError("--threads must be >= 1");
  if (!args.has("quiet")) {
    opt->progress = [](const CalibrationProgress& p) {
      if (p.message.empty())
        std::fprintf(stderr, "[%7.2f s] %s: iteration %d, cost %.6g\n", p.elapsed_s, p.stage.c_str(), p.iteration,
                     p.cost);
      else
        std::fprintf(stderr, "[%7.2f s] %s: %s\n", p.elapsed_s, p.stage.c_str(), p.message.c_str());
    };
  }
}

}  // namespace visualloc::cli
