// visualloc localize DIR [--config visualloc.yaml] [--fusion ekf|seed|odometry] --out estimates.csv [--detection guided|full|d2]
//   [--sightings-out sightings.csv] [--timing timing.csv] [--from-sightings] [--sightings F]
//   [--pixel-sigma PX] [--image-latency-ms MS] [--camera-skew-ms MS] [--output-delay-ms MS] [--no-initial-pose] [--force]
// Runs the online loop (what the node runs) over a dataset folder
// (doc/formats.md) with the options of --config (the node's parameter file,
// config/visualloc.yaml; flags given override it) and writes
// estimates.csv: the pose columns, then cov_xx,cov_xy,cov_xyaw,cov_yy,
// cov_yyaw,cov_yawyaw,tags_used.
#include <cstdio>

#include "cli_args.h"
#include "commands.h"
#include "json_writer.h"
#include "output_guard.h"
#include "visualloc/localizer/dataset_replay.h"
#include "visualloc/core/error.h"
#include "visualloc/localizer/localizer_options.h"
#include "visualloc/io/atomic_file.h"
#include "visualloc/io/csv_files.h"
#include "visualloc/io/dataset.h"

namespace visualloc::cli {
namespace {

double mean(const std::vector<double>& v) {
  double s = 0;
  for (double x : v) s += x;
  return v.empty() ? 0.0 : s / v.size();
}

}  // namespace

int runLocalize(int argc, char** argv) {
  Args args("visualloc localize DIR --out estimates.csv [options]",
            {{"config", true, false,
              "localizer options from this YAML file (the node's config/visualloc.yaml; strict: an unknown key is an "
              "error); the flags below override it", "FILE"},
             {"fusion", true, false, "ekf (default) | seed | odometry", "MODE"},
             {"out", true, false, "estimates.csv to write", "FILE"},
             {"sightings-out", true, false, "also write every detection as sightings.csv", "FILE"},
             {"timing", true, false, "per-image stage times (detect, measure, fuse) as CSV", "FILE"},
             {"from-sightings", false, false, "use sightings.csv even when the dataset has images"},
             {"sightings", true, false, "use this sightings file instead (e.g. another run's --sightings-out)", "FILE"},
             {"detection", true, false,
              "guided (default: full resolution around the predicted tags, whole frames on a schedule) | "
              "full (whole frames, decimate 1) | d2 (whole frames, decimate 2)", "MODE"},
             {"pixel-sigma", true, false, "corner noise of the measurement model, px (default 0.3)", "PX"},
             {"image-latency-ms", true, false, "how late images arrive after their stamp (default 40)", "MS"},
             {"camera-skew-ms", true, false,
              "each further camera's images arrive this much later again (default 15: out of order)", "MS"},
             {"output-delay-ms", true, false,
              "publish each estimate this long after its odometry stamp, with every image stamped up to it that "
              "arrived by then (output_delay_s; default: --config's, else 100; 0: at once)", "MS"},
             {"no-initial-pose", false, false, "ignore initial_pose.csv: start lost, as the node without an operator"},
             {"force", false, false, "replace existing output files (never the dataset's own files)"}},
            argc, argv);
  if (args.help()) {
    std::printf("%s", args.helpText().c_str());
    return 0;
  }
  if (args.positional().size() != 1) throw CliError("expects one dataset folder (see --help)");
  const std::string out_path = args.required("out");
  // Outputs are checked before the run (which may take minutes): never an
  // input, never each other, an existing one only with --force.
  const std::string dir = args.positional()[0];
  std::vector<std::string> inputs;
  for (const char* f : {"map.yaml", "rig.yaml", "odometry.csv", "groundtruth.csv", "sightings.csv", "frames.csv",
                        "initial_pose.csv", "world.yaml", "simulation.yaml"})
    inputs.push_back(dir + "/" + f);
  if (args.has("sightings")) inputs.push_back(args.get("sightings"));
  OutputGuard outputs(inputs, args.has("force"));
  outputs.check("--out", out_path);
  if (args.has("sightings-out")) outputs.check("--sightings-out", args.get("sightings-out"));
  if (args.has("timing")) outputs.check("--timing", args.get("timing"));

  LocalizerOptions options = args.has("config") ? loadLocalizerOptions(args.get("config")) : LocalizerOptions{};
  if (args.has("fusion") && !parseFusionMode(args.get("fusion"), &options.mode))
    throw CliError("--fusion must be ekf, seed or odometry, got '" + args.get("fusion") + "'");
  if (args.has("detection") && !parseDetectionMode(args.get("detection"), &options.detection))
    throw CliError("--detection must be guided, full or d2, got '" + args.get("detection") + "'");
  options.measurement.pixel_sigma_px = args.getDouble("pixel-sigma", options.measurement.pixel_sigma_px);
  if (!(options.measurement.pixel_sigma_px > 0)) throw CliError("--pixel-sigma must be > 0");
  options.online.wait_for_intrinsics = false;  // a dataset's rig has them (use_camera_info is the node's)
  options.online.output_delay_s = args.getDouble("output-delay-ms", 1e3 * options.online.output_delay_s) * 1e-3;
  ReplayOptions replay;
  replay.image_latency_ms = args.getDouble("image-latency-ms", replay.image_latency_ms);
  replay.camera_latency_skew_ms = args.getDouble("camera-skew-ms", replay.camera_latency_skew_ms);
  replay.use_images = !args.has("from-sightings");

  Dataset ds = loadDataset(dir);
  if (args.has("no-initial-pose")) ds.initial_pose.reset();
  if (args.has("sightings")) {
    ds.sightings = readSightingsCsv(args.get("sightings"));
    for (const auto& s : ds.sightings)
      if (ds.rig.indexOf(s.camera) < 0)
        throw InputError(args.get("sightings"), 0, "camera", "camera '" + s.camera + "' is not in the rig");
    replay.use_images = false;
  }
  if (ds.sightings.empty() && !ds.hasImages())
    throw InputError(args.has("sightings") ? args.get("sightings") : ds.dir + "/sightings.csv", 1, "",
                     "no sightings (a header alone) and no frames.csv: nothing to localize from");
  std::fprintf(stderr, "localize: %s, %zu odometry samples, %s, fusion %s\n", ds.dir.c_str(), ds.odometry.size(),
               replay.use_images && ds.hasImages()
                   ? (std::to_string(ds.frames.size()) + " images, detection " + detectionModeName(options.detection)).c_str()
                   : (std::to_string(ds.sightings.size()) + " sightings").c_str(),
               fusionModeName(options.mode));
  long images = 0;
  const long total = static_cast<long>(replay.use_images && ds.hasImages() ? ds.frames.size() : 0);
  std::string first_bad_image;
  replay.on_image = [&](const ImageReport& report) {
    if (report.bad_image && first_bad_image.empty())
      first_bad_image = ds.rig.cameras[static_cast<std::size_t>(report.camera_index)].name + " at " +
                        std::to_string(report.stamp_ns) + " ns: " + report.outcome_detail;  // (a bad image: why)
    ++images;
    if (total > 0 && images % 500 == 0) std::fprintf(stderr, "  %ld / %ld images\n", images, total);
  };
  const ReplayResult result = replayDataset(ds, options, replay);

  std::vector<std::vector<double>> extra;
  extra.reserve(result.estimates.size());
  for (std::size_t i = 0; i < result.estimates.size(); ++i) {
    const Cov3& P = result.covariances[i];
    extra.push_back({P(0, 0), P(0, 1), P(0, 2), P(1, 1), P(1, 2), P(2, 2), double(result.tags_used[i])});
  }
  writePosesCsv(out_path, result.estimates,
                {"cov_xx", "cov_xy", "cov_xyaw", "cov_yy", "cov_yyaw", "cov_yawyaw", "tags_used"}, extra);
  if (args.has("sightings-out")) writeSightingsCsv(args.get("sightings-out"), result.detected);
  if (args.has("timing")) {
    std::string csv = "image,tags,detect_ms,measure_ms,fuse_ms\n";
    for (std::size_t i = 0; i < result.detect_ms.size(); ++i)
      csv += std::to_string(i) + "," + std::to_string(result.tags_per_image[i]) + "," +
             std::to_string(result.detect_ms[i]) + "," + std::to_string(result.measure_ms[i]) + "," +
             std::to_string(result.fuse_ms[i]) + "\n";
    writeFileAtomically(args.get("timing"), csv);
  }

  const LocalizerStatus& s = result.status;
  std::printf("estimates: %zu poses -> %s\n", result.estimates.size(), out_path.c_str());
  std::printf("images: %ld (%ld with tags), tags seen %ld, rejected %ld\n", s.images, s.images_with_tags,
              s.tags_seen, s.tags_rejected);
  if (s.images_rejected > 0)
    std::printf("warning: %ld images rejected as unusable (first: %s)\n", s.images_rejected, first_bad_image.c_str());
  const OnlineStatus& online = result.online;
  if (online.images_withheld > 0 || online.resets > 0 || online.faults > 0)
    std::printf("online: %ld images not fused (odometry gaps, ahead of odometry, before a reset), %ld resets, "
                "%ld faults%s%s\n",
                online.images_withheld, online.resets, online.faults, online.fault.empty() ? "" : ": ",
                online.fault.c_str());
  if (s.images_after_output > 0)
    std::printf("warning: %ld images arrived after the estimates at their stamps were published (later than "
                "output_delay_s %.3f s): those estimates lack them\n",
                s.images_after_output, options.online.output_delay_s);
  std::printf("measurements: %ld applied, %ld rejected, %ld relocalizations, %ld too old\n",
              s.measurements_applied, s.measurements_rejected, s.relocalizations, s.dropped_too_old);
  std::printf("mean per image: detect %.3f ms, measure %.3f ms, fuse %.3f ms\n", mean(result.detect_ms),
              mean(result.measure_ms), mean(result.fuse_ms));
  std::string suspicious = "[";
  for (const auto& [tag, n] : s.suspicious_tags) {
    std::printf("warning: tag %s disagreed with the rest %d times: moved since the map was made?\n", tag.c_str(), n);
    suspicious += (suspicious.size() > 1 ? "," : "") + JsonObject::quote(tag);
  }
  suspicious += "]";
  if (!s.initialized) std::printf("warning: the localizer never initialized (no consistent multi-tag view)\n");
  JsonObject json;
  json.add("estimates", static_cast<long long>(result.estimates.size()))
      .add("fusion", fusionModeName(options.mode))
      .add("measurements_applied", static_cast<long long>(s.measurements_applied))
      .add("measurements_rejected", static_cast<long long>(s.measurements_rejected))
      .add("relocalizations", static_cast<long long>(s.relocalizations))
      .add("images_rejected", static_cast<long long>(s.images_rejected))
      .add("images_not_fused", static_cast<long long>(online.images_withheld))
      .add("resets", static_cast<long long>(online.resets))
      .add("faults", static_cast<long long>(online.faults))
      .add("detect_ms", mean(result.detect_ms))
      .add("measure_ms", mean(result.measure_ms))
      .add("fuse_ms", mean(result.fuse_ms))
      .raw("suspicious_tags", suspicious);
  std::printf("%s\n", json.str().c_str());
  return 0;
}

}  // namespace visualloc::cli
