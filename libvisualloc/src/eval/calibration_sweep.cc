// The calibration on randomized worlds (visualloc/eval/calibration_sweep.h).
#include "visualloc/eval/calibration_sweep.h"

#include <algorithm>
#include <chrono>
#include <cmath>

#include "sim/random.h"
#include "visualloc/core/error.h"
#include "visualloc/sim/random_world.h"
#include "visualloc/sim/simulator.h"

namespace visualloc {

namespace {

constexpr std::uint64_t kStartStream = 77;  // deriveSeed stream of the start's directions

// T moved by dist_m in a random direction and turned by angle_rad about a
// random axis (the base frame's), both from `rng`.
Pose3 offStart(const Pose3& T, double dist_m, double angle_rad, sim_internal::Rng& rng) {
  const Eigen::Vector3d dir = sim_internal::gaussian3(rng).normalized();
  const Eigen::Vector3d axis = sim_internal::gaussian3(rng).normalized();
  Pose3 out = T;
  out.translation() += dist_m * dir;
  out.linear() = Eigen::AngleAxisd(angle_rad, axis).toRotationMatrix() * T.linear();
  return out;
}

}  // namespace

CalibrationSweepRow runCalibrationWorld(std::uint64_t seed, const CalibrationSweepOptions& options) {
  const auto start = std::chrono::steady_clock::now();
  CalibrationSweepRow row;
  row.seed = seed;
  Scenario world = randomWorldScenario(seed);
  world.noise.corner_noise_per_tag_px = options.corner_noise_per_tag_px;
  world.route.spin_above_deg = 60.0;
  world.route.laps = options.laps;
  row.rig = rigModelsLabel(world);
  SimulationOptions so;
  so.seed = seed;
  const SimulatedRun run = simulate(world, so);
  row.cameras = static_cast<int>(run.rig.cameras.size());

  Rig initial = run.rig;
  sim_internal::Rng rng(sim_internal::deriveSeed(seed, kStartStream));
  for (RigCamera& c : initial.cameras) c.T_base_camera = offStart(c.T_base_camera, 0.05, 5.0 * M_PI / 180.0, rng);
  CalibrationOptions opt;
  opt.bootstrap_replicates = options.bootstrap_replicates;
  CalibrationResult r;
  try {
    r = calibrateExtrinsics(run.map, initial, run.sightings, run.odometry, opt);
  } catch (const InputError& e) {
    row.stopped = true;
    row.message = e.what();
  }
  if (!row.stopped && !r.errors.empty()) {
    row.stopped = true;
    row.message = r.errors.front();
  }
  row.within = row.formal_within = !row.stopped;
  if (!row.stopped) {
    for (std::size_t c = 0; c < r.cameras.size(); ++c) {
      const CameraCalibration& cc = r.cameras[c];
      const Pose3& truth = run.rig.cameras[c].T_base_camera;
      CalibrationSweepCamera out;
      out.name = cc.name;
      out.observable = cc.observable && cc.has_stddev;
      out.error.head<3>() = cc.T_base_camera.translation() - truth.translation();
      const Eigen::AngleAxisd d(cc.T_base_camera.linear() * truth.linear().transpose());
      out.error.tail<3>() = d.angle() * d.axis();
      out.stddev = cc.stddev;
      out.formal_stddev = cc.formal_stddev;
      if (out.observable) {
        for (int i = 0; i < 6; ++i) {
          out.max_ratio = std::max(out.max_ratio, std::abs(out.error[i]) / cc.stddev[i]);
          out.max_formal_ratio = std::max(out.max_formal_ratio, std::abs(out.error[i]) / cc.formal_stddev[i]);
        }
        // NaN ratios (a zero sigma) count as outside
        row.within = row.within && out.max_ratio <= options.sigmas;
        row.formal_within = row.formal_within && out.max_formal_ratio <= options.sigmas;
      }
      row.results.push_back(out);
    }
  }
  row.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return row;
}

}  // namespace visualloc
