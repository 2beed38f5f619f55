// visualloc survey DIR --out map.yaml [--anchor FILE] [--map existing.yaml]
//   [--refine] [--tag-size M] [--tag-size-of FAMILY:ID=M]... [--rig FILE]
//   [--report r.md] [--force] [options]
// Builds the tag map from the dataset's sightings (+ odometry when present)
// (survey/tag_survey.h). Progress goes to stderr; the results to stdout,
// whose last line is one JSON object. The map is written atomically with the
// map writer (io/yaml_files.h); the dataset's own files never are.
#include <cmath>
#include <cstdio>
#include <map>
#include <string>

#include "cli_args.h"
#include "commands.h"
#include "json_writer.h"
#include "output_guard.h"
#include "solver_args.h"
#include "visualloc/core/error.h"
#include "visualloc/core/tag_id.h"
#include "visualloc/io/atomic_file.h"
#include "visualloc/io/csv_files.h"
#include "visualloc/io/dataset.h"
#include "visualloc/io/yaml_files.h"
#include "visualloc/survey/tag_survey.h"

namespace visualloc::cli {
namespace {

constexpr double kDeg = 180.0 / M_PI;

// "tag36h11:5=0.16" or "5=0.16" (the default family) -> key "tag36h11:5", size.
std::pair<std::string, double> parseTagSize(const std::string& text) {
  const auto eq = text.find('=');
  if (eq == std::string::npos) throw CliError("--tag-size-of expects FAMILY:ID=M or ID=M, got '" + text + "'");
  std::string tag = text.substr(0, eq);
  if (tag.find(':') == std::string::npos) tag = "tag36h11:" + tag;
  TagId id;
  try {
    id = TagId::parse(tag);
  } catch (const InputError& e) {
    throw CliError("--tag-size-of: bad tag in '" + text + "': " + e.what());
  }
  char* end = nullptr;
  const std::string size = text.substr(eq + 1);
  const double s = std::strtod(size.c_str(), &end);
  if (size.empty() || *end != '\0' || !(s > 0.0) || !std::isfinite(s))
    throw CliError("--tag-size-of: the size in '" + text + "' must be a number > 0 (metres)");
  return {id.toString(), s};
}

void printResult(const SurveyResult& r) {
  std::printf("\n%-14s %-9s %28s %10s %10s %7s %7s\n", "tag", "status", "position [m]", "sigma[mm]", "sigma[deg]",
              "frames", "RMS px");
  for (const SurveyedTag& t : r.tags) {
    // "ambiguous": its other planar pose fits about as well (its sigma covers both; a warning says so).
    const char* status = t.flip_ambiguous ? "ambiguous"
                                          : (t.kept ? "kept" : (t.is_new ? "new" : (t.anchor ? "anchor" : "surveyed")));
    const Eigen::Vector3d p = t.T_map_tag.translation();
    char pos[64];
    std::snprintf(pos, sizeof(pos), "%.4f %.4f %.4f", p.x(), p.y(), p.z());
    std::printf("%-14s %-9s %28s %10.2f %10.3f %7d %7.3f\n", TagId{t.family, t.id}.toString().c_str(), status,
                pos, t.sigma_m * 1e3, t.sigma_rad * kDeg, t.frames, t.rms_px);
  }
  for (const UnplacedTag& u : r.unplaced)
    std::printf("NOT PLACED %s:%d: %s\n", u.family.c_str(), u.id, u.reason.c_str());
  for (const MovedTag& m : r.moved)
    std::printf("MOVED %s:%d by %.3f m (%.3f %.3f %.3f), %.2f deg (threshold %.4f m)\n", m.family.c_str(), m.id,
                m.displacement_m, m.displacement.x(), m.displacement.y(), m.displacement.z(), m.rotation_rad * kDeg,
                m.threshold_m);
  for (const SurveyCameraResiduals& c : r.cameras)
    std::printf("camera %-10s %6d sightings used, %5d rejected, RMS %.3f px\n", c.name.c_str(), c.sightings_used,
                c.sightings_rejected, c.rms_px);
  std::printf("frames: %d in the log, %d used; sightings: %d in the log, %d used, %zu rejected\n", r.frames_total,
              r.frames_used, r.sightings_total, r.sightings_used, r.rejected.size());
  std::printf("loop closures: %d; odometry increments: %d; planar prior: %s\n", r.loop_closures, r.odometry_links,
              r.planar_prior ? "on" : "off");
  if (r.relative)
    std::printf("NOTE: no anchor: the map is only relative (its frame is the first robot pose)\n");
  else
    std::printf("map frame fixed by %d anchor tags\n", r.anchors_used);
  for (const std::string& w : r.warnings) std::printf("WARNING: %s\n", w.c_str());
  std::printf("solve time: %.2f s (%d Ceres iterations, %s)\n", r.solve_time_s, r.iterations,
              r.converged ? "converged" : "NOT converged");
}

std::string resultJson(const SurveyResult& r, const std::string& out_path) {
  double max_sigma_m = 0.0, max_sigma_deg = 0.0;
  for (const SurveyedTag& t : r.tags) {
    max_sigma_m = std::max(max_sigma_m, t.sigma_m);
    max_sigma_deg = std::max(max_sigma_deg, t.sigma_rad * kDeg);
  }
  std::string moved = "[", unplaced = "[", ambiguous = "[";
  for (const SurveyedTag& t : r.tags)
    if (t.flip_ambiguous) ambiguous += (ambiguous.size() > 1 ? ",\"" : "\"") + TagId{t.family, t.id}.toString() + "\"";
  for (const MovedTag& m : r.moved) {
    JsonObject j;
    j.add("family", m.family).add("id", m.id).add("displacement_m", m.displacement_m).add("rotation_deg",
                                                                                          m.rotation_rad * kDeg);
    moved += (moved.size() > 1 ? "," : "") + j.str();
  }
  for (const UnplacedTag& u : r.unplaced) {
    JsonObject j;
    j.add("family", u.family).add("id", u.id).add("frames", u.frames);
    unplaced += (unplaced.size() > 1 ? "," : "") + j.str();
  }
  JsonObject cams;
  for (const SurveyCameraResiduals& c : r.cameras) {
    JsonObject j;
    j.add("rms_px", c.rms_px).add("sightings_used", c.sightings_used).add("sightings_rejected", c.sightings_rejected);
    cams.raw(c.name, j.str());
  }
  JsonObject json;
  json.add("tags_estimated", static_cast<int>(r.tags.size()))
      .add("max_sigma_mm", max_sigma_m * 1e3)
      .add("max_sigma_deg", max_sigma_deg)
      .raw("moved", moved + "]")
      .raw("unplaced", unplaced + "]")
      .raw("orientation_ambiguous", ambiguous + "]")
      .add("relative", r.relative)
      .add("anchors_used", r.anchors_used)
      .add("loop_closures", r.loop_closures)
      .add("rms_px", r.rms_px)
      .add("pixel_sigma_px", r.pixel_sigma_px)
      .raw("cameras", cams.str())
      .add("frames_used", r.frames_used)
      .add("sightings_total", r.sightings_total)
      .add("sightings_used", r.sightings_used)
      .add("odometry_links", r.odometry_links)
      .add("warnings", static_cast<int>(r.warnings.size()))
      .add("iterations", r.iterations)
      .add("converged", r.converged)
      .add("solve_time_s", r.solve_time_s)
      .add("out", out_path);
  return json.str();
}

}  // namespace

int runSurvey(int argc, char** argv) {
  const Args args(
      "visualloc survey DIR --out map.yaml [--anchor FILE] [--map existing.yaml] [--refine] [--tag-size M] "
      "[--tag-size-of FAMILY:ID=M]... [--report r.md] [--force] [options]",
      withSolverOptions({
          {"out", true, false, "the map.yaml to write (never an input)", "FILE"},
          {"anchor", true, false,
           "a map.yaml with the surveyed tags that fix the map frame; per tag optional sigma_m, sigma_deg", "FILE"},
          {"anchor-sigma-m", true, false, "anchors' position sigma when the file gives none (default 0.001)", "M"},
          {"anchor-sigma-deg", true, false, "anchors' orientation sigma when the file gives none (default 0.1)",
           "DEG"},
          {"map", true, false, "survey update: the existing map; moved tags are found and re-estimated", "FILE"},
          {"refine", false, false, "with --map: also write the surveyed poses of the unmoved tags"},
          {"map-sigma-m", true, false, "with --map: how well the existing map is known, m (default 0.005)", "M"},
          {"map-sigma-deg", true, false, "with --map: and its orientations, deg (default 0.5)", "DEG"},
          {"tag-size", true, false, "edge of the black square of every tag not sized otherwise, m", "M"},
          {"tag-size-of", true, true, "size of one tag: FAMILY:ID=M or ID=M (tag36h11)", "TAG=M"},
          {"rig", true, false, "the rig (default DIR/rig.yaml); its extrinsics are held", "FILE"},
          {"min-frames", true, false, "a tag is placed when seen (inliers) in this many frames (default 2)", "N"},
          {"report", true, false, "write a markdown report", "FILE"},
          {"force", false, false, "replace existing output files"},
      }),
      argc, argv);
  if (args.help()) {
    std::printf("%s", args.helpText().c_str());
    std::printf(
        "Reads DIR/sightings.csv, the rig (DIR/rig.yaml) and, when present, DIR/odometry.csv; never DIR/map.yaml.\n"
        "Estimates the pose of every tag seen, with its sigma. Without --anchor the map is only relative: its\n"
        "frame is the robot's first pose. With --map, tags that moved beyond 3 sigma are reported and\n"
        "re-estimated, new tags added, the others kept (README, \"Surveying the map\"). A tag whose two planar\n"
        "poses fit its sightings alike (far, seen nearly head-on from one side) is reported \"ambiguous\": a\n"
        "warning, its status in the report, orientation_ambiguous in the JSON; its sigma is widened to cover\n"
        "both poses. Drive past it again from another direction, or nearer. The last line is one JSON object.\n");
    return 0;
  }
  if (args.positional().size() != 1) throw CliError("expects one dataset folder (see --help)");
  const std::string dir = args.positional()[0];
  if (!directoryExists(dir)) throw CliError("dataset folder " + dir + " does not exist");
  const std::string rig_path = args.get("rig", dir + "/rig.yaml");
  const std::string sightings_path = dir + "/sightings.csv", odometry_path = dir + "/odometry.csv";
  if (!fileExists(sightings_path))
    throw CliError(dir + " has no sightings.csv" +
                   std::string(fileExists(dir + "/frames.csv")
                                   ? " (it has images: write one with 'visualloc localize DIR --sightings-out FILE')"
                                   : ""));
  if (args.has("refine") && !args.has("map")) throw CliError("--refine needs --map");
  std::vector<std::string> inputs = {dir + "/map.yaml", rig_path, sightings_path, odometry_path};
  if (args.has("anchor")) inputs.push_back(args.get("anchor"));
  if (args.has("map")) inputs.push_back(args.get("map"));
  OutputGuard outputs(inputs, args.has("force"));
  const std::string out_path = args.required("out");
  outputs.check("--out", out_path);
  if (args.has("report")) outputs.check("--report", args.get("report"));

  SurveyOptions opt;
  CalibrationOptions& s = opt.solver;
  applySolverOptions(args, &s);
  opt.min_frames = static_cast<int>(args.getInt("min-frames", opt.min_frames));
  if (opt.min_frames < 1) throw CliError("--min-frames must be >= 1");
  opt.default_tag_size_m = args.getDouble("tag-size", 0.0);
  if (args.has("tag-size") && !(opt.default_tag_size_m > 0.0)) throw CliError("--tag-size must be > 0 (metres)");
  for (const std::string& t : args.all("tag-size-of")) {
    const auto [key, size] = parseTagSize(t);
    const auto [it, inserted] = opt.tag_sizes_m.emplace(key, size);
    if (!inserted && it->second != size) throw CliError("--tag-size-of " + key + " given twice with different sizes");
  }
  opt.existing_sigma_m = args.getDouble("map-sigma-m", opt.existing_sigma_m);
  opt.existing_sigma_rad = args.getDouble("map-sigma-deg", opt.existing_sigma_rad * kDeg) / kDeg;
  if (!(opt.existing_sigma_m > 0) || !(opt.existing_sigma_rad > 0)) throw CliError("--map-sigma-* must be > 0");
  const double anchor_sigma_m = args.getDouble("anchor-sigma-m", 0.001);
  const double anchor_sigma_deg = args.getDouble("anchor-sigma-deg", 0.1);
  if (!(anchor_sigma_m > 0) || !(anchor_sigma_deg > 0)) throw CliError("--anchor-sigma-* must be > 0");

  const Rig rig = loadRig(rig_path);
  std::vector<SurveyAnchor> anchors;
  TagMap anchor_map;
  if (args.has("anchor")) anchors = loadSurveyAnchors(args.get("anchor"), anchor_sigma_m, anchor_sigma_deg, &anchor_map);
  if (args.has("map")) {
    opt.existing = loadTagMap(args.get("map"));
    opt.has_existing = true;
    opt.refine_existing = args.has("refine");
  }
  // Tags sized nowhere: --tag-size, else the existing map's, else the anchors' default size.
  if (!args.has("tag-size"))
    opt.default_tag_size_m = opt.has_existing ? opt.existing.default_size_m
                                              : (args.has("anchor") ? anchor_map.default_size_m : 0.0);
  const std::vector<Sighting> sightings = readSightingsCsv(sightings_path);
  std::vector<StampedPose> odometry;
  if (!args.has("no-odometry") && fileExists(odometry_path)) {
    odometry = readPosesCsv(odometry_path);
    checkOdometryContinuity(odometry_path, odometry);
  }
  std::printf("visualloc survey %s: %zu cameras, %zu sightings, %s, %zu anchors%s\n", dir.c_str(), rig.cameras.size(),
              sightings.size(),
              odometry.empty() ? "no odometry" : (std::to_string(odometry.size()) + " odometry samples").c_str(),
              anchors.size(), opt.has_existing ? ", updating an existing map" : "");
  std::fflush(stdout);

  SurveyResult r = surveyTags(rig, sightings, odometry, anchors, opt);
  if (args.has("anchor") && !opt.has_existing) r.map.frame_id = anchor_map.frame_id;
  printResult(r);
  writeFileAtomically(out_path, "# surveyed by visualloc survey from " + dir + "\n" + tagMapToYaml(r.map));
  std::printf("wrote %s\n", out_path.c_str());
  if (args.has("report")) {
    writeFileAtomically(args.get("report"), surveyReportMarkdown(r, "visualloc survey " + dir));
    std::printf("wrote %s\n", args.get("report").c_str());
  }
  std::printf("%s\n", resultJson(r, out_path).c_str());
  return 0;
}

}  // namespace visualloc::cli
