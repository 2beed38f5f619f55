#include "eval/world_sweep.h"

#include <algorithm>
#include <cmath>
#include <set>

#include "visualloc/core/error.h"
#include "visualloc/io/dataset.h"
#include "visualloc/localizer/dataset_replay.h"
#include "visualloc/sim/simulator.h"

namespace visualloc {

WorldSweepRow runRandomWorld(std::uint64_t seed, const WorldSweepOptions& options) {
  RandomWorldOptions world_options;
  world_options.models = options.models;
  Scenario scenario = randomWorldScenario(seed, world_options);
  if (options.adjust) options.adjust(&scenario);
  SimulationOptions sim;
  sim.seed = options.noise_seed;
  sim.duration_s = options.duration_s;
  const SimulatedRun run = simulate(scenario, sim);

  WorldSweepRow row;
  row.seed = seed;
  row.models = rigModelsLabel(scenario);
  row.cameras = static_cast<int>(scenario.robot.cameras.size());
  row.tag_size_m = scenario.world.tags.size_m;
  row.driven_m = run.driven_m;
  {
    const TimeNs t0 = run.groundtruth.front().stamp_ns, t1 = run.groundtruth.back().stamp_ns;
    const TimeNs bin = 500000000;
    const long bins = std::max<long>(1, static_cast<long>((t1 - t0) / bin));
    std::set<long> seen;
    for (const Sighting& s : run.sightings)
      if (run.map.find(s.family, s.tag_id)) seen.insert(static_cast<long>((s.stamp_ns - t0) / bin));
    row.coverage = std::min(1.0, static_cast<double>(seen.size()) / static_cast<double>(bins));
  }

  Dataset d = datasetOf(run);
  std::vector<ReplayVariant> variants(2);
  variants[0].options = variants[1].options = options.localizer;
  for (ReplayVariant& v : variants) v.options.ekf.lone_tags_while_unsure = options.lone_tags_while_unsure;
  if (options.odometry_noise_from_world) {
    // As configured by a user who calibrated the robot's odometry noise
    // (visualloc calibrate estimates it): the world's random-walk terms,
    // never below the defaults.
    const OdometryNoiseSpec& n = scenario.noise.odometry;
    constexpr double kDeg = M_PI / 180.0;
    for (ReplayVariant& v : variants) {
      EkfOptions& e = v.options.ekf;
      e.a_tt = std::max(e.a_tt, n.distance_noise_m_per_sqrt_m);
      e.a_rt = std::max(e.a_rt, n.yaw_noise_deg_per_sqrt_m * kDeg);
      e.a_rr = std::max(e.a_rr, n.yaw_noise_deg_per_sqrt_rad * kDeg);
      e.a_tr = std::max(e.a_tr, n.distance_noise_m_per_sqrt_rad);
    }
  }
  variants[0].options.mode = FusionMode::kEkf;
  variants[1].options.mode = FusionMode::kSeed;
  ReplayOptions replay;
  replay.use_images = false;
  if (!options.images_dir.empty()) {
    // From rendered images: the dataset as `visualloc simulate --images`
    // writes it, read back as `visualloc localize` reads it.
    const std::string dir = options.images_dir + "/world_" + std::to_string(seed);
    DatasetWriteOptions write;
    write.images = true;
    write.force = true;
    write.threads = options.render_threads;
    writeSimulatedDataset(run, dir, write);
    d = loadDataset(dir);
    replay.use_images = true;
  }
  const std::vector<ReplayResult> results = replayDataset(d, variants, replay);
  auto evaluate = [&](const ReplayResult& r, TrajectoryMetrics* m) {
    if (r.estimates.empty()) return false;
    try {
      *m = evaluateTrajectory(run.groundtruth, r.estimates);
    } catch (const InputError&) {
      return false;
    }
    return m->n > 0;
  };
  row.ekf_ok = evaluate(results[0], &row.ekf);
  row.seed_ok = evaluate(results[1], &row.seed_fusion);
  if (!results[0].estimates.empty()) {
    const TimeNs first_fix = results[0].estimates.front().stamp_ns;
    row.ekf_first_fix_s = nsToSeconds(first_fix - run.groundtruth.front().stamp_ns);
    ReplayResult seed_tail;
    for (const StampedPose& e : results[1].estimates)
      if (e.stamp_ns >= first_fix) seed_tail.estimates.push_back(e);
    row.seed_same_span_ok = evaluate(seed_tail, &row.seed_same_span);
  }
  if (row.ekf_ok) {
    std::vector<TimeNs> at;
    for (const PoseError& e : row.ekf.errors) at.push_back(e.stamp_ns);
    const SweepLowerBound b = sweepLowerBound(run, at);
    row.bound_ok = b.ok;
    row.bound_yaw_rmse_deg = b.yaw_rmse_deg;
    row.bound_pos_rmse_m = b.pos_rmse_m;
  }
  return row;
}

bool withinSweepBounds(const WorldSweepRow& r) {
  return r.ekf_ok && r.ekf.pos_rmse_m <= 0.02 && r.ekf.pos_max_m <= 0.10 && r.ekf.yaw_rmse_deg <= 0.3;
}

bool ekfWorseThanSeed(const WorldSweepRow& r) {
  return r.seed_ok && (!r.ekf_ok || (r.seed_same_span_ok && r.ekf.pos_rmse_m > r.seed_same_span.pos_rmse_m));
}

std::string rigGroup(const std::string& models_label) {
  return models_label.find('+') == std::string::npos ? models_label : "mixed";
}

std::map<std::string, WorldSweepGroup> summarizeSweep(const std::vector<WorldSweepRow>& rows) {
  std::map<std::string, WorldSweepGroup> groups;
  for (const WorldSweepRow& r : rows) {
    for (const std::string& key : {rigGroup(r.models), std::string("all")}) {
      WorldSweepGroup& g = groups[key];
      ++g.worlds;
      g.ekf_worse_than_seed += ekfWorseThanSeed(r);
      if (r.coverage < 0.7) continue;
      ++g.covered;
      if (!r.ekf_ok) continue;
      g.within_bounds += withinSweepBounds(r);
      g.worst_pos_rmse_m = std::max(g.worst_pos_rmse_m, r.ekf.pos_rmse_m);
      g.worst_pos_max_m = std::max(g.worst_pos_max_m, r.ekf.pos_max_m);
      g.worst_yaw_rmse_deg = std::max(g.worst_yaw_rmse_deg, r.ekf.yaw_rmse_deg);
      g.slowest_first_fix_s = std::max(g.slowest_first_fix_s, r.ekf_first_fix_s);
    }
  }
  return groups;
}

}  // namespace visualloc
