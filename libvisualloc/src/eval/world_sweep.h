// Internal: one randomized world (sim/random_world.h) simulated and localized
// from its sightings by the ekf and by seed, against the simulator's ground
// truth: what the sweep test (world_sweep_test.cc) asserts and `visualloc
// bench sweep` prints.
#pragma once

#include <cstdint>
#include <functional>
#include <map>
#include <string>
#include <vector>

#include "visualloc/eval/trajectory_metrics.h"
#include "visualloc/localizer/localizer.h"
#include "visualloc/sim/random_world.h"

namespace visualloc {

struct WorldSweepOptions {
  double duration_s = 60.0;      // of the drive (one lap takes 80-150 s)
  std::uint64_t noise_seed = 1;  // the run's noise (SimulationOptions::seed)
  RandomRigModels models = RandomRigModels::kAny;
  // Changes the drawn world before it is simulated (null: none).
  std::function<void(Scenario*)> adjust;
  LocalizerOptions localizer;  // mode is set per run (ekf, seed)
  // The ekf's odometry random-walk terms (a_tt, a_rr, a_rt) raised to the
  // world's own where those are larger, as after `visualloc calibrate`
  // measured them; false: the defaults whatever the robot.
  bool odometry_noise_from_world = true;
  // EkfOptions::lone_tags_while_unsure for the ekf (on, the product's
  // default: without it the first fix waits for two tags, up to 26 s on the
  // covered worlds, and the ekf is worse than seed on 3 of them).
  bool lone_tags_while_unsure = true;
  // Non-empty: the drive is rendered (visualloc simulate --images) into
  // images_dir/world_SEED (replaced if there) and localized from its images
  // (guided detection, libapriltag) instead of from its sightings; seed
  // from the same images. Minutes per world; `visualloc bench sweep --images`.
  std::string images_dir;
  int render_threads = 0;  // 0: all cores
};

struct WorldSweepRow {
  std::uint64_t seed = 0;
  std::string models;  // rigModelsLabel: "plumb_bob", "equidistant+pinhole", ...
  int cameras = 0;
  double tag_size_m = 0.0;
  double driven_m = 0.0;
  // Tag coverage: the share of the drive's 0.5 s intervals in which some
  // camera sees at least one mapped tag (a sighting, by the simulator's
  // visibility rules). The bounds apply from 0.7.
  double coverage = 0.0;
  bool ekf_ok = false, seed_ok = false;  // initialized and evaluated
  TrajectoryMetrics ekf, seed_fusion;
  // The ekf publishes once it is sure (LocalizerOptions::first_fix_max_sigma_m):
  // seconds from the start of the drive to its first estimate, and the share
  // of the drive's odometry stamps from then on that have one (-1: none).
  double ekf_first_fix_s = -1.0;
  // seed over the same span as the ekf (from the ekf's first estimate on), so
  // that "ekf worse than seed" compares like with like.
  bool seed_same_span_ok = false;
  TrajectoryMetrics seed_same_span;
  // The lower bound (sweepLowerBound) over the ekf's evaluated stamps: the
  // yaw and position RMSE no estimator of these sightings and odometry can
  // beat on average (one run may be below it: it is an expectation; ok
  // false where the ekf never initialized).
  bool bound_ok = false;
  double bound_yaw_rmse_deg = 0.0, bound_pos_rmse_m = 0.0;
};

// A posterior Cramer-Rao bound of a simulated run (world_sweep_bound.cc): the
// expected RMS over the stamps `at` (sorted) of the yaw [deg] and position
// [m] error of any unbiased estimator given its sightings (corner noise of
// the scenario) and odometry (the world's random walk), with the odometry's
// systematic errors and the map taken as known, so a lower bound.
struct SweepLowerBound {
  bool ok = false;  // false: fewer than 2 truth poses or no stamp
  double yaw_rmse_deg = 0.0, pos_rmse_m = 0.0;
};
struct SimulatedRun;
SweepLowerBound sweepLowerBound(const SimulatedRun& run, const std::vector<TimeNs>& at);

// The bounds on a covered world: ekf pos RMSE <= 2 cm, max <= 10 cm,
// yaw RMSE <= 0.3 deg (false where the ekf never initialized).
bool withinSweepBounds(const WorldSweepRow& row);

// The ekf worse than seed on this world: seed initialized and the ekf not, or
// the ekf's pos RMSE above seed's over the same span (from the ekf's first
// estimate on).
bool ekfWorseThanSeed(const WorldSweepRow& row);

// A rig's group in the README's "Any rig" table: its camera model when all
// its cameras share one ("pinhole", "plumb_bob", "equidistant"), else "mixed".
std::string rigGroup(const std::string& models_label);

// What the README's "Any rig" table shows of a set of worlds.
struct WorldSweepGroup {
  int worlds = 0;
  int covered = 0;           // coverage >= 0.7
  int within_bounds = 0;     // covered and withinSweepBounds
  int ekf_worse_than_seed = 0;
  // Over the covered worlds where the ekf initialized (0 where none):
  double worst_pos_rmse_m = 0.0, worst_pos_max_m = 0.0, worst_yaw_rmse_deg = 0.0;
  double slowest_first_fix_s = 0.0;
};

// The rows grouped by rigGroup, and all of them under "all".
std::map<std::string, WorldSweepGroup> summarizeSweep(const std::vector<WorldSweepRow>& rows);

// Throws InputError only when the world cannot be simulated (a bug: every
// draw is valid). A localizer that never initializes gives ok = false.
WorldSweepRow runRandomWorld(std::uint64_t seed, const WorldSweepOptions& options = {});

}  // namespace visualloc
