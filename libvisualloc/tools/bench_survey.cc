// `visualloc bench survey [--scenario NAME] [--laps N] [--seed S] [--threads N] [--no-anchors] [--localize]
//                         [--random-world N] [--survey-drive] [--verbose]`:
// the time a survey takes (issue 16: 10,000 sightings in < 10 s), and how
// close it lands. Simulates the scenario (default warehouse_loop, 6 laps of
// its route: ~10,400 sightings), surveys it from its sightings + odometry
// with 3 anchor tags taken from the simulator's truth (the 3 most seen tags
// at least 8 m apart; --no-anchors: none, the map then compared after a
// rigid alignment onto the truth), and prints the sightings, frames, wall
// and CPU seconds of surveyTags alone (the CPU time of the process, all
// Ceres threads: on a shared machine the wall time is not the figure), and
// the tags seen in >= 5 frames against their true poses: max / RMS position
// error [mm], max orientation error [deg], how many lie beyond 3 reported
// sigma. --random-world N: the randomized world N (its own drive: its route
// one way at its own 0.6-1.5 m/s); with --survey-drive the same world
// (hall, tags, rig, rates, noise as drawn) driven as a survey
// (sim/survey_drive.h: 0.5 m/s, each lap round the racks both ways;
// --laps then counts those two-way laps, default 2). --localize: the same
// drive then localized from its sightings (ekf) on the true map and on the
// surveyed map, position RMSE / max of each against the ground truth and
// their ratio (issue 16: within 1.3x). --verbose (stderr): a random world's
// description (rig, rates, noise), the survey's stages with Ceres's time split, each
// compared tag's error and sigma and what the drive showed it (sightings,
// their mean edge [px] and view angle [deg] from the true poses), the sightings set aside by reason and
// time. Last line: one JSON object.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <ctime>
#include <map>
#include <set>
#include <string>
#include <vector>

#include "cli_args.h"
#include "commands.h"
#include "json_writer.h"
#include "visualloc/core/tag_id.h"
#include "visualloc/core/transform.h"
#include "visualloc/localizer/dataset_replay.h"
#include "visualloc/eval/trajectory_metrics.h"
#include "visualloc/sim/random_world.h"
#include "visualloc/sim/scenario.h"
#include "visualloc/sim/simulator.h"
#include "visualloc/survey/map_comparison.h"
#include "visualloc/sim/survey_drive.h"
#include "visualloc/survey/tag_survey.h"

namespace visualloc::cli {

int runBenchSurvey(int argc, char** argv) {
  Args args("visualloc bench survey [--scenario NAME] [--laps N] [--seed S] [--threads N] [--no-anchors] [--localize] [--random-world N] [--survey-drive] [--verbose]",
            {{"scenario", true, false, "a built-in scenario or a scenario file (default warehouse_loop)", "NAME"},
             {"laps", true, false, "laps of its route (default 6: ~10,400 sightings on warehouse_loop)", "N"},
             {"seed", true, false, "simulation seed (default 1)", "S"},
             {"threads", true, false, "Ceres threads (default 2)", "N"},
             {"no-anchors", false, false, "survey without anchors (compared after a rigid alignment)", ""},
             {"random-world", true, false, "instead of --scenario: the randomized world N (sim/random_world.h)", "N"},
             {"survey-drive", false, false, "with --random-world: drive it as a survey (0.5 m/s, each lap both ways)", ""},
             {"verbose", false, false, "print the survey's progress (stages, Ceres times) to stderr", ""},
             {"localize", false, false, "also localize the drive on the true and on the surveyed map (ekf)", ""}},
            argc, argv);
  if (args.help()) {
    std::printf("%s", args.helpText().c_str());
    return 0;
  }
  if (!args.positional().empty()) throw CliError("unexpected argument '" + args.positional().front() + "'");
  const std::string name = args.has("scenario") ? args.required("scenario") : "warehouse_loop";
  const bool survey_drive = args.has("survey-drive");
  if (survey_drive && !args.has("random-world")) throw CliError("--survey-drive needs --random-world");
  const long long laps = args.getInt("laps", survey_drive ? 2 : 6), seed = args.getInt("seed", 1), threads = args.getInt("threads", 2);
  if (laps < 1 || laps > 100) throw CliError("--laps must be in 1..100");
  if (threads < 1 || threads > 64) throw CliError("--threads must be in 1..64");
  Scenario scenario = args.has("random-world")
                          ? randomWorldScenario(static_cast<std::uint64_t>(args.getInt("random-world", 1)))
                          : loadScenario(resolveScenarioPath(name));
  if (survey_drive) {
    SurveyDriveOptions sd;
    sd.laps = static_cast<int>(laps);
    scenario = surveyDriveOf(scenario, sd);
  } else {
    scenario.route.laps = static_cast<int>(laps);
  }
  SimulationOptions so;
  so.seed = static_cast<std::uint64_t>(seed);
  const SimulatedRun run = simulate(scenario, so);
  if (args.has("verbose") && args.has("random-world")) std::fprintf(stderr, "%s", describeWorld(scenario).c_str());
  // --verbose: what the drive shows of each tag (README "how to drive a
  // survey"): its sightings, their size (mean corner-quad edge [px]) and the
  // angle [deg] between the tag's normal and the ray from the camera (true
  // poses), as min / median / max.
  std::map<std::pair<std::string, int>, std::pair<std::vector<double>, std::vector<double>>> shown;
  if (args.has("verbose")) {
    std::size_t g = 0;
    for (const Sighting& s : run.sightings) {
      const MapTag* t = run.world_tags.find(s.family, s.tag_id);
      const int c = run.rig.indexOf(s.camera);
      if (!t || c < 0 || run.groundtruth.size() < 2) continue;
      while (g + 2 < run.groundtruth.size() && run.groundtruth[g + 1].stamp_ns <= s.stamp_ns) ++g;
      const StampedPose& a = run.groundtruth[g];
      const StampedPose& b = run.groundtruth[g + 1];
      const double u = std::clamp(static_cast<double>(s.stamp_ns - a.stamp_ns) / std::max<double>(1.0, static_cast<double>(b.stamp_ns - a.stamp_ns)), 0.0, 1.0);
      const Pose3 T_map_camera = interpolate(a.pose, b.pose, u) * run.rig.cameras[c].T_base_camera;
      const Eigen::Vector3d ray = (t->T_map_tag.translation() - T_map_camera.translation()).normalized();
      const Eigen::Vector3d normal = t->T_map_tag.linear().col(2);
      double e = 0.0;
      for (int k = 0; k < 4; ++k) e += (s.corners_px[(k + 1) % 4] - s.corners_px[k]).norm();
      auto& [edges, angles] = shown[{s.family, s.tag_id}];
      edges.push_back(0.25 * e);
      angles.push_back(std::acos(std::clamp(std::abs(ray.dot(normal)), 0.0, 1.0)) * 180.0 / M_PI);
    }
  }

  using Key = std::pair<std::string, int>;  // family, id
  std::map<Key, std::set<TimeNs>> frames_of;
  for (const Sighting& s : run.sightings) frames_of[{s.family, s.tag_id}].insert(s.stamp_ns);
  std::vector<SurveyAnchor> anchors;
  if (!args.has("no-anchors")) {
    std::vector<std::pair<int, Key>> by_count;
    for (const auto& [key, stamps] : frames_of)
      if (run.world_tags.find(key.first, key.second)) by_count.push_back({-static_cast<int>(stamps.size()), key});
    std::sort(by_count.begin(), by_count.end());
    for (const auto& [neg, key] : by_count) {
      const MapTag* t = run.world_tags.find(key.first, key.second);
      bool far = true;
      for (const SurveyAnchor& a : anchors)
        far = far && (a.T_map_tag.translation() - t->T_map_tag.translation()).norm() > 8.0;
      if (!far) continue;
      SurveyAnchor a;
      a.family = t->family;
      a.id = t->id;
      a.size_m = t->size_m;
      a.T_map_tag = t->T_map_tag;
      anchors.push_back(a);
      if (anchors.size() == 3) break;
    }
  }
  SurveyOptions o;
  o.default_tag_size_m = run.map.default_size_m;
  for (const MapTag& t : run.world_tags.tags()) o.tag_sizes_m[TagId{t.family, t.id}.toString()] = t.size_m;
  o.solver.num_threads = static_cast<int>(threads);
  if (args.has("verbose"))
    o.solver.progress = [](const CalibrationProgress& p) {
      std::fprintf(stderr, "[%7.2f s] %s: %s\n", p.elapsed_s, p.stage.c_str(), p.message.c_str());
    };
  const std::clock_t cpu0 = std::clock();
  const auto wall0 = std::chrono::steady_clock::now();
  const SurveyResult r = surveyTags(run.rig, run.sightings, run.odometry, anchors, o);
  const double cpu_s = static_cast<double>(std::clock() - cpu0) / CLOCKS_PER_SEC;
  const double wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count();

  if (args.has("verbose")) {  // the sightings set aside, by reason and by 20 s of the drive
    std::map<std::string, std::map<long long, int>> by_reason;
    const TimeNs t0 = run.sightings.empty() ? 0 : run.sightings.front().stamp_ns;
    for (const auto& x : r.rejected)  // the reason up to its first ':' (outliers name their RMS after it)
      ++by_reason[x.reason.substr(0, x.reason.find(':'))][(x.stamp_ns - t0) / 20000000000LL * 20];
    for (const auto& [reason, bins] : by_reason) {
      std::fprintf(stderr, "set aside: %s:", reason.c_str());
      for (const auto& [t, n] : bins) std::fprintf(stderr, " %llds:%d", t, n);
      std::fprintf(stderr, "\n");
    }
  }
  // Against the truth: directly with anchors, else after a rigid fit of the
  // compared tags' corners onto their true corners.
  std::vector<std::pair<const MapTag*, const SurveyedTag*>> pairs;
  for (const MapTag& truth : run.world_tags.tags()) {
    const auto f = frames_of.find({truth.family, truth.id});
    if (f == frames_of.end() || f->second.size() < 5) continue;
    const auto s = std::find_if(r.tags.begin(), r.tags.end(), [&](const SurveyedTag& t) { return t.id == truth.id && t.family == truth.family; });
    if (s != r.tags.end()) pairs.push_back({&truth, &*s});
  }
  Pose3 T_truth_survey = Pose3::Identity();
  if (anchors.empty() && !pairs.empty()) {
    std::vector<Eigen::Vector3d> a, b;
    for (const auto& [truth, s] : pairs)
      for (const Eigen::Vector3d& c : tagCornersInTag(truth->size_m)) {
        a.push_back(truth->T_map_tag * c);
        b.push_back(s->T_map_tag_surveyed * c);
      }
    T_truth_survey = fitRigidTransform(a, b);
  }
  double max_m = 0.0, sum2 = 0.0, max_rad = 0.0;
  int beyond = 0;
  for (const auto& [truth, s] : pairs) {
    const Pose3 T = T_truth_survey * s->T_map_tag_surveyed;
    const double dp = (T.translation() - truth->T_map_tag.translation()).norm();
    const double dr = rotationAngleBetween(T.linear(), truth->T_map_tag.linear());
    max_m = std::max(max_m, dp);
    max_rad = std::max(max_rad, dr);
    sum2 += dp * dp;
    beyond += !s->has_covariance || dp > 3.0 * s->sigma_m || dr > 3.0 * s->sigma_rad;
    if (args.has("verbose")) {
      const Eigen::Vector3d e = T.translation() - truth->T_map_tag.translation();
      std::fprintf(stderr, "tag %s:%d at (%.1f, %.1f, %.1f): error %.1f mm (%.1f %.1f %.1f), %.3f deg; sigma %.1f mm, %.3f deg; %zu frames\n",
                   truth->family.c_str(), truth->id, truth->T_map_tag.translation().x(), truth->T_map_tag.translation().y(),
                   truth->T_map_tag.translation().z(), 1e3 * dp, 1e3 * e.x(), 1e3 * e.y(), 1e3 * e.z(),
                   dr * 180.0 / M_PI, 1e3 * s->sigma_m, s->sigma_rad * 180.0 / M_PI,
                   frames_of[{truth->family, truth->id}].size());
      auto spread = [](std::vector<double> v) {
        if (v.empty()) return std::string("-");
        std::sort(v.begin(), v.end());
        char buf[64];
        std::snprintf(buf, sizeof buf, "%.0f / %.0f / %.0f", v.front(), v[v.size() / 2], v.back());
        return std::string(buf);
      };
      const auto& [edges, angles] = shown[{truth->family, truth->id}];
      std::fprintf(stderr, "  shown: %zu sightings, edge %s px, view angle %s deg\n", edges.size(), spread(edges).c_str(),
                   spread(angles).c_str());
    }
  }
  const double rms_m = pairs.empty() ? 0.0 : std::sqrt(sum2 / pairs.size());
  const int missing = static_cast<int>(std::count_if(frames_of.begin(), frames_of.end(), [&](const auto& f) {
                        return f.second.size() >= 5 && run.world_tags.find(f.first.first, f.first.second);
                      })) - static_cast<int>(pairs.size());
  const std::string label = args.has("random-world") ? "random world " + std::to_string(args.getInt("random-world", 1)) +
                                                           (survey_drive ? " (survey drive)" : "")
                                                     : name;
  std::printf("%s, %lld laps, seed %lld: %d sightings in %d frames, %zu anchors, %lld Ceres threads\n", label.c_str(),
              laps, seed, r.sightings_total, r.frames_total, anchors.size(), threads);
  for (const std::string& w : r.warnings) std::printf("WARNING: %s\n", w.c_str());
  std::printf("survey: %.2f s CPU, %.2f s wall, %d Ceres iterations\n", cpu_s, wall_s, r.iterations);
  std::printf("tags seen in >= 5 frames: %zu compared (%d not placed), max %.1f mm, RMS %.1f mm, max %.3f deg, "
              "%d beyond 3 sigma\n",
              pairs.size(), missing, 1e3 * max_m, 1e3 * rms_m, max_rad * 180.0 / M_PI, beyond);
  JsonObject json;
  json.add("scenario", label).add("laps", laps).add("seed", seed).add("sightings", r.sightings_total)
      .add("sightings_used", r.sightings_used).add("frames", r.frames_total)
      .add("anchors", static_cast<int>(anchors.size())).add("threads", threads).add("cpu_s", cpu_s)
      .add("wall_s", wall_s).add("iterations", r.iterations).add("tags_compared", static_cast<int>(pairs.size()))
      .add("tags_missing", missing).add("max_pos_error_m", max_m).add("rms_pos_error_m", rms_m)
      .add("max_rot_error_deg", max_rad * 180.0 / M_PI).add("beyond_3_sigma", beyond);
  if (args.has("localize")) {
    // The surveyed map in the truth's frame (without anchors: through the fit).
    TagMap surveyed = r.map;
    for (std::size_t i = 0; i < surveyed.size(); ++i) surveyed.setPose(i, T_truth_survey * surveyed.tags()[i].T_map_tag);
    Dataset d = datasetOf(run);
    std::vector<ReplayVariant> variants(2);
    variants[0].map = &run.world_tags;
    variants[1].map = &surveyed;
    ReplayOptions replay;
    replay.use_images = false;
    const std::vector<ReplayResult> res = replayDataset(d, variants, replay);
    const TrajectoryMetrics on_truth = evaluateTrajectory(run.groundtruth, res[0].estimates);
    const TrajectoryMetrics on_survey = evaluateTrajectory(run.groundtruth, res[1].estimates);
    const double ratio = on_survey.pos_rmse_m / on_truth.pos_rmse_m;
    std::printf("localizer (ekf, from sightings): true map RMSE %.1f mm (max %.1f), surveyed map RMSE %.1f mm "
                "(max %.1f): %.2fx\n",
                1e3 * on_truth.pos_rmse_m, 1e3 * on_truth.pos_max_m, 1e3 * on_survey.pos_rmse_m,
                1e3 * on_survey.pos_max_m, ratio);
    json.add("localize_true_map_rmse_m", on_truth.pos_rmse_m).add("localize_surveyed_map_rmse_m", on_survey.pos_rmse_m)
        .add("localize_ratio", ratio);
  }
  std::printf("%s\n", json.str().c_str());
  return 0;
}

}  // namespace visualloc::cli
